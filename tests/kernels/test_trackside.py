"""The track's kernels (derail.kernels.trackside) against Eq. 11 and the guard's law by hand,
and the samples of a track input read between and beyond their ends."""

import numpy as np
import pytest

from derail.kernels import layout as L
from derail.kernels.trackside import guard_force, lateral_rail_stiffness, sample_uniform


def test_lateral_rail_stiffness_is_eq_11():
    d, h0, k_y, ei_y = 2e-7, 0.1, 5e7, 1.6e6
    beta = (k_y / (4.0 * ei_y)) ** 0.25
    assert lateral_rail_stiffness(d, h0, k_y, ei_y) == pytest.approx(
        1.0 / (d * h0 ** 2 + beta / (2.0 * k_y)))
    assert lateral_rail_stiffness(0.0, h0, k_y, ei_y) == pytest.approx(2.0 * k_y / beta)


def test_the_guard_pushes_only_past_its_gap_and_never_pulls():
    assert guard_force(-0.005, 0.0, 0.01, 1e7, 1e4) == 0.0  # inside the gap
    assert guard_force(-0.012, 0.0, 0.01, 1e7, 1e4) == pytest.approx(1e7 * 0.002)
    assert guard_force(-0.0101, 10.0, 0.01, 1e7, 1e4) == 0.0  # leaving fast: no pull


def test_samples_between_and_beyond_their_ends():
    table = np.array([[0.0, 1.0, 4.0]])
    assert sample_uniform(table, 0, 0.0, 0.5, 0.75, L.EXTRAP_ZERO) == pytest.approx(2.5)
    assert sample_uniform(table, 0, 0.0, 0.5, 2.0, L.EXTRAP_ZERO) == 0.0
    assert sample_uniform(table, 0, 0.0, 0.5, 2.0, L.EXTRAP_HOLD) == 4.0
    assert sample_uniform(table, 0, 0.0, 0.5, -1.0, L.EXTRAP_HOLD) == 0.0
