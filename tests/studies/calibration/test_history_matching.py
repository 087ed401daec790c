"""History matching's parts against hand-checked values: the implausibility of a two-sided and
a one-sided target, the maximin design, the emulator on a function it can represent, and one
wave's region against the known region of a linear stand-in."""

import math

import numpy as np

from derail.studies.calibration import history_matching as hm
from derail.studies.uncertainty.sampling import hypercube


def test_implausibility_is_the_miss_over_the_combined_standard_deviation():
    t = hm.Target("limit", 0.080, 0.070, 0.090, 0.020 / 6)
    # |0.080 - 0.095| / sqrt(0.004^2 + (0.02/6)^2) = 0.015 / 0.0052068
    assert math.isclose(float(t.implausibility(0.095, 0.004)), 0.015 / math.hypot(
        0.004, 0.020 / 6), rel_tol=1e-12)
    assert t.accepts(0.0701) and not t.accepts(0.0909)
    up = hm.Target("scale", 1.0, -math.inf, 1.0, 0.01)
    assert up.one_sided and float(up.implausibility(0.5, 0.1)) == 0.0  # below the bound
    assert math.isclose(float(up.implausibility(1.06, 0.0)), 6.0)  # 0.06 / 0.01
    assert up.accepts(1.0) and not up.accepts(1.01)


def test_maximin_takes_the_far_corners_first():
    pts = np.array([[0.5, 0.5], [0.0, 0.0], [1.0, 1.0], [0.52, 0.5], [0.0, 1.0]])
    take = list(hm.maximin(pts, 3, seed=0))
    assert len(set(take)) == 3
    # from any first row, the next two are the points farthest from what is taken: never the
    # near-duplicate of the centre together with the centre
    assert not {0, 3} <= set(take)
    assert list(hm.maximin(pts, 9, seed=0)) == [0, 1, 2, 3, 4]  # fewer rows than asked


def test_emulator_learns_a_smooth_function_and_names_its_input():
    x = hypercube(4, 30, 1)
    y = 2.0 + np.sin(3.0 * x[:, 1])  # the output follows input 1 alone
    em = hm.Emulator(x, y, seed=0)
    xt = hypercube(4, 200, 2)
    m, s = em.predict(xt)
    err = m - (2.0 + np.sin(3.0 * xt[:, 1]))
    assert np.max(np.abs(err)) < 0.05 and np.all(s < 0.1)
    assert em.important(["a", "b", "c", "d"], 1)[0][0] == "b"
    loo = em.leave_one_out()
    assert loo.shape == (30,) and np.mean(np.abs(loo) < 3) > 0.9


def test_one_wave_keeps_the_true_region_and_drops_the_far_side():
    d = 6
    x, pool = hypercube(d, 24, 1), hypercube(d, 4000, 2)
    f = 60.0 + 40.0 * x[:, 0]  # the limit [mm], exact: 70-90 mm is 0.25 <= u0 <= 0.75
    t = hm.Target("limit", 80.0, 70.0, 90.0, 20.0 / 6)
    wave = hm.refocus(x, {"limit": f}, [t], pool, np.ones(len(pool), bool), seed=0)
    inside = (pool[:, 0] > 0.27) & (pool[:, 0] < 0.73)
    far = (pool[:, 0] < 0.1) | (pool[:, 0] > 0.9)
    assert wave.nroy[inside].all() and not wave.nroy[far].any()
