"""Landing (MODEL section 12): a wheel coming down from above the flange height lands on its
tread, its flange or the rail's top, and the step is refined before its contact is made
(``kernels.dynamics.landing_ahead``), so the impact does not depend on the step.

The drop: one wheelset, free only in bounce (its truck and the rest frozen), its primary
suspension reduced to its static force (1 N/m springs and stops, 1 N s/m dampers), so that
in the air it falls under a constant force, its weight and the static spring force, and the
only loss is the contact's damping. Raised 50 mm above its rest position and let go, its peak
wheel load and the height of its first rebound must not change by more than 2 % when both
steps are halved, and the rebound must stay below the drop (no energy gained at the bounce).
"""

import numpy as np
import pytest

from derail.kernels import layout as L
from derail.run.simulate import simulate

HEIGHT = 0.05


def _drop(dt: float, lateral: float = 0.0):
    free = np.zeros(L.N_DOF, dtype=bool)
    free[L.wheelset_dof(0, L.WS_Z)] = True
    sc = {"duration": 0.25, "solver": {"dt_tread": dt, "output_dt": dt},
          "vehicle": {"name": "shinkansen", "overrides": {
              "primary.vertical_stiffness": 1.0, "primary.vertical_damping": 1.0,
              "primary.vertical_stopper_stiffness": 1.0}}}
    init = np.zeros(L.N_STATE)
    init[L.wheelset_dof(0, L.WS_Z)] = HEIGHT
    init[L.wheelset_dof(0, L.WS_Y)] = lateral  # frozen there: the wheels keep this y_wr
    res = simulate(sc, initial=init, dof_mask=free)
    peak = res.indices()["max_wheel_load_N"][:2]
    w = int(np.argmax(peak))  # the wheel that lands (the flange side when displaced)
    lift = res.wheel["lift"][:, w]
    down = int(np.argmax(lift <= 0.0))
    up = down + int(np.argmax(lift[down:] > 0.0))
    assert up > down, "the wheelset does not rebound"
    return res, w, float(peak[w]), float(lift[up:].max())


@pytest.mark.parametrize("lateral", [0.0, 0.012], ids=["tread", "flange"])
def test_drop_converges_with_the_step(lateral):
    res, w, peak, rebound = _drop(1e-3, lateral)
    half, w2, peak2, rebound2 = _drop(5e-4, lateral)
    assert w2 == w
    par = res.parameters["par"]
    ywr = res.wheel["y_wr"][0, w]
    if lateral:  # on the flange, between the take-over and the tip
        assert par["y_jump"] < ywr < par["y_tip"]
        assert np.any(res.wheel["contact"][:, w] == L.CONTACT_FLANGE)
    else:
        assert ywr < par["y_jump"]
        assert np.any(res.wheel["contact"][:, w] == L.CONTACT_TREAD)
    ps = res.static_wheel_load[w]
    assert peak > 5 * ps  # an impact, not a settling
    assert peak2 == pytest.approx(peak, rel=0.02)
    assert rebound2 == pytest.approx(rebound, rel=0.02)
    assert 0.0 < rebound < HEIGHT and 0.0 < rebound2 < HEIGHT
    assert res.info["landing_steps"] > 0  # the fine step was taken for the landing


@pytest.mark.slow
def test_kobe_outcome_does_not_depend_on_the_step(records):
    """The paper's Kobe run (NS + UD, 200 km/h) with the default steps and with both halved:
    the same outcome, the same rocking, and (if it derails) the same wheel within 10 ms."""
    from derail.run.scenario import SCENARIO_DIR, load_scenario

    path = SCENARIO_DIR / "kobe_200kmh.toml"
    base = simulate(load_scenario(path))
    half = simulate(load_scenario(path, {"solver.dt_tread": 5e-4}))
    assert (half.derailed, half.derail_mode, half.derail_rocking) == (
        base.derailed, base.derail_mode, base.derail_rocking)
    assert half.info["rocking"] == base.info["rocking"]
    if base.derailed:
        assert half.derail_wheel == base.derail_wheel
        assert abs(half.derail_time - base.derail_time) <= 0.010
    assert max(half.info["side_lift_m"]) == pytest.approx(max(base.info["side_lift_m"]),
                                                          rel=0.05, abs=1e-3)
