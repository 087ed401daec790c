"""The vehicle's run loop kernels (derail.kernels.dynamics): the stopper of Eq. 33 by hand, a
body at rest in the track frame has the identity for its rotation, and the sub-steps of a step
in flange contact keep it inside RK-Gill's stability region."""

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


#: the leading wheels held on their flanges by a steady 80 kN on the car body, 200 km/h
FLANGE = {"duration": 0.4, "speed_kmh": 200.0, "external": {"body_y": 8.0e4},
          "solver": {"output_dt": 1e-3}}


@pytest.fixture(scope="module")
def flange_run():
    from derail.run.simulate import simulate

    return simulate(FLANGE)


def _substeps_per_refined_step(res):
    """Sub-steps per refined coarse step: a step of m sub-steps makes 4 m right-hand sides, each
    chunk of the loop one more (its last state's); the run is one chunk."""
    i = res.info
    return (i["rhs_calls"] - 1 - 4 * i["coarse_steps"]) / (4 * i["fine_steps"])


def test_the_stability_rule_keeps_the_flange_contact_stable(flange_run):
    """At the flange-contact state the run ends in, the sub-steps the rule chooses make the
    Jacobian's largest |eigenvalue| (central differences of the whole right-hand side, not the
    rule's local estimate) times the sub-step no larger than RK-Gill's stability limit, and the
    rule asks for no more than 1.5 times the sub-steps that limit needs at the rule's share."""
    from derail.kernels import dynamics as kv
    from derail.kernels import layout as L
    from derail.kernels.fastsim import GRID_SCRATCH
    from derail.run.assembly import build_model, evaluate, static_equilibrium
    from derail.studies.analyses.modes import jacobian

    res = flange_run
    assert (res.wheel["contact"][-1] >= L.CONTACT_TWO_POINT).any()
    model = static_equilibrium(build_model(FLANGE))
    t, y = float(res.time[-1]), res.state[-1].copy()
    work = evaluate(model, y, t)[1]
    before = work.copy()
    m = kv.stable_substeps(t, y, model.par, model.ps, model.geo, model.ctab, model.ttab, model.xtab,
                           model.minv, work, np.empty(L.N_WORK), np.empty(GRID_SCRATCH), 1e-3)
    np.testing.assert_array_equal(work, before)  # the rows are restored
    lam = np.max(np.abs(np.linalg.eigvals(jacobian(model, y, t)[0])))
    assert lam * 1e-3 / m <= L.RK_REAL_LIMIT
    assert m <= 1.5 * np.ceil(lam * 1e-3 / (L.STABLE_SHARE * L.RK_REAL_LIMIT))


def test_refined_steps_take_contact_steps_or_more_and_the_fixed_rule_its_fine_steps(
        flange_run):
    """The same flange contact by both rules: the stability rule's refined steps have at
    least ``contact_steps`` (2) sub-steps, the fixed rule's exactly ``fine_steps``; the flange
    climb at the end agrees to 0.02 mm."""
    from derail.run.simulate import simulate

    assert flange_run.info["fine_steps"] > 0
    assert _substeps_per_refined_step(flange_run) >= 2.0  # contact_steps
    fixed = simulate({**FLANGE, "solver": {"output_dt": 1e-3, "fine_step_rule": "fixed",
                                           "fine_steps": 5}})
    assert fixed.info["fine_steps"] > 0
    assert _substeps_per_refined_step(fixed) == 5.0
    np.testing.assert_allclose(fixed.wheel["y_wr"][-1], flange_run.wheel["y_wr"][-1],
                               atol=2e-5)
