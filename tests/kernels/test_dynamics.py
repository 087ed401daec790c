"""The vehicle's run loop kernels (derail.kernels.dynamics): the stopper of Eq. 33 by hand, and
a body at rest in the track frame has the identity for its rotation."""

import numpy as np
import pytest

from derail.kernels.dynamics import stopper_force


def test_the_stopper_of_eq_33_by_hand():
    assert stopper_force(0.01, 0.02, 1e6, 0.04, 1e8) == 0.0
    assert stopper_force(0.03, 0.02, 1e6, 0.04, 1e8) == pytest.approx(1e4)
    assert stopper_force(-0.05, 0.02, 1e6, 0.04, 1e8) == pytest.approx(-(3e4 + 1e6))
    assert stopper_force(0.05, 0.02, 0.0, 0.04, 0.0) == 0.0  # no stopper


def test_the_frames_of_a_vehicle_at_rest_are_unrotated():
    from derail.kernels import layout as L
    from derail.kernels.dynamics import body_frames
    from derail.run.assembly import build_model

    m = build_model({"duration": 0.1})
    frames = np.zeros((m.body_ref.shape[0], L.N_FRAME))
    body_frames(np.zeros(2 * L.N_DOF), m.body_ref, m.body_dof, frames)
    for b in range(frames.shape[0]):
        rot = frames[b, L.FR_R:L.FR_R + 9].reshape(3, 3)
        np.testing.assert_allclose(rot, np.eye(3), atol=1e-15)
