"""After the flange passes the rail (issue 41, docs/post-derailment.md): hand-checkable
physics of the contact beyond the tables, and a run that goes on past its derailment.

The whole car is set down beside its rails (every body shifted sideways past the rail heads'
edges and lowered onto the bed, at rest or sliding): each wheel's flange tip then stands on
the bed, so that the car's lateral momentum changes only by the bed's friction and the guides'
forces (the suspension's are internal)."""

import math

import numpy as np
import pytest

from derail.constants import GRAVITY
from derail.kernels import layout as L
from derail.run.assembly import build_model, static_equilibrium
from derail.run.scenario import load_scenario
from derail.run.simulate import simulate
from derail.track.off_rail import Guides

LATERAL = ([L.wheelset_dof(j, L.WS_Y) for j in range(L.N_WHEELSET)]
           + [L.truck_dof(k, L.TR_Y) for k in range(L.N_TRUCK)] + [L.body_dof_slot(L.CB_Y)])
VERTICAL = ([L.wheelset_dof(j, L.WS_Z) for j in range(L.N_WHEELSET)]
            + [L.truck_dof(k, L.TR_Z) for k in range(L.N_TRUCK)] + [L.body_dof_slot(L.CB_Z)])


#: the bed's friction in these tests: below b / h of the car (the flange tips 0.7 m either
#: side of the centre, its CG about 1.8 m above the bed: 0.39), so that the car slides without
#: tipping over its leading wheels (at the default 0.5 it does: MODEL's overturning on the bed)
MU_BED = 0.2


def _model(after=1.0, guides=False, mu=MU_BED, **solver):
    sc = load_scenario({"duration": 1.5, "solver": {"after_derailment": after,
                                                    "output_dt": 1e-3, **solver},
                        "track": {"bed": {"friction": mu}}, "guides": {"enabled": guides}})
    return static_equilibrium(build_model(sc))


@pytest.fixture(scope="module")
def model():
    return _model()


def _beside(model, y0, v0, drop=True):
    """The car's initial offset from its static state: every body y0 to the left (past both
    rail heads' edges), moving left at v0, and (``drop``) lowered so that the flange tips touch
    the bed."""
    x = np.zeros(L.N_STATE)
    x[LATERAL] = y0
    x[[L.N_DOF + k for k in LATERAL]] = v0
    if drop:
        x[VERTICAL] = model.par[L.P_BED_HEIGHT]
    return x


def _momentum(res, model):
    m = model.masses
    return res.state[:, [L.N_DOF + k for k in LATERAL]] @ m[LATERAL], m[LATERAL].sum()


def test_a_car_sliding_on_the_bed_decelerates_at_mu_g(model):
    """The car on the bed beside its rails, sliding sideways at 1.5 m/s: the bed's friction is
    mu_bed times the sum of the wheels' loads, which is the car's weight, so the car
    decelerates at mu_bed g (within 2 %) while it slides fast enough for full friction
    (sliding.SLIP_V), and has slowed to 0.3 m/s after (1.5 - 0.3) / (mu_bed g)."""
    mu = model.par[L.P_BED_MU]
    res = simulate(model.scenario, model=model, initial=_beside(model, 0.12, 1.5), duration_s=1.2)
    assert res.derailed and "post_derailment" in res.info
    p, mass = _momentum(res, model)
    win = (res.time > 0.1) & (res.time < 0.4)
    # on the bed or in the air (the friction below the CG unloads the trailing side), never
    # on a rail: the momentum changes by the bed's friction alone
    assert np.all(np.isin(res.wheel["contact"][win], (L.CONTACT_BED, L.CONTACT_AIR)))
    decel = -np.polyfit(res.time[win], p[win], 1)[0] / mass
    assert decel == pytest.approx(mu * GRAVITY, rel=0.02)
    assert np.sum(res.wheel["F_bed"][win], axis=1).mean() == pytest.approx(mass * GRAVITY,
                                                                          rel=0.02)
    t_slow = res.time[np.argmax(p <= 0.3 * mass)]  # down to 0.3 m/s, friction still full
    assert t_slow == pytest.approx((1.5 - 0.3) / (mu * GRAVITY), rel=0.03)


def test_the_car_dropped_beside_its_rails_lands_and_rebounds_below_the_drop(model):
    """The car at rest beside its rails, its wheels at the rail top's height: they fall the
    bed's depth less the flange height, strike, and bounce to less than that."""
    res = simulate(model.scenario, model=model, initial=_beside(model, 0.12, 0.0, drop=False),
                   duration=0.8)
    lift = res.wheel["lift"]
    drop = -model.par[L.P_BED_HEIGHT]
    assert lift[0].min() == pytest.approx(drop, rel=0.01)
    first = np.argmax(np.all(lift <= 0.0, axis=1) | np.any(lift <= 0.0, axis=1))
    assert 0 < first < len(lift) - 1
    assert np.max(lift[first:]) < 0.5 * drop
    assert max(res.info["indices"]["max_bed_force"]) > np.max(model.ps)  # an impact


def test_guides_stop_the_wheelsets_within_their_gap_and_deflection():
    """Sliding left on the bed at 1 m/s from 0.12 m, the right wheels' guides meet the right
    rail's field face once the wheels are the gap (0.20 m) inward of their rail: each wheel
    goes no further than the gap plus its guide's deflection under the largest force it
    took, F / k, and the wheelsets (whose roll under the stop moves the axle box against the
    centre by r0 sin(roll)) stop within 20 mm past the gap. Without guides the car's centre of
    mass has slid to 0.12 + (v^2 - 0.3^2) / (2 mu g) when it is down to 0.3 m/s (within 2 %;
    its wheelsets, braked first, lag and the body swings ahead) and the wheelsets go well
    past the gap."""
    g = Guides(enabled=True)
    with_g = _model(guides=True)
    res = simulate(with_g.scenario, model=with_g, initial=_beside(with_g, 0.12, 1.0))
    right = slice(0, L.N_WHEEL, 2)
    inward = -res.wheel["y_wr"][:, right]
    force = res.wheel["F_guide"][:, right]
    assert np.all(force.max(axis=0) > 0.0)  # every right guide took the car
    for k in range(L.N_WHEELSET):
        assert g.gap < inward[:, k].max() <= g.gap + force[:, k].max() / g.stiffness + 1e-4
    far = res.info["post_derailment"]["wheelset_offset_m"]
    assert all(g.gap < x < g.gap + 0.02 for x in far)
    p, mass = _momentum(res, with_g)
    v_hit = math.sqrt(1.0 - 2 * with_g.par[L.P_BED_MU] * GRAVITY * (g.gap - 0.12))
    assert abs(p[-1] / mass) < 0.5 * v_hit  # it may rebound, slower than it came
    free = _model()
    res_free = simulate(free.scenario, model=free, initial=_beside(free, 0.12, 1.0))
    mu = free.par[L.P_BED_MU]
    y = res_free.state[:, LATERAL] @ free.masses[LATERAL] / free.masses[LATERAL].sum()
    p_free, m_free = _momentum(res_free, free)
    k = np.argmax(p_free <= 0.3 * m_free)  # at 0.3 m/s, friction still full
    assert y[k] == pytest.approx(0.12 + (1.0 - 0.3 ** 2) / (2 * mu * GRAVITY), rel=0.02)
    assert max(res_free.info["post_derailment"]["wheelset_offset_m"]) > g.gap + 0.05


KOBE = ("data/scenarios/kobe_200kmh.toml", {"excitation.lateral.factor": 1.3,
                                            "excitation.vertical.factor": 1.3})


def _kobe(after, **solver):
    sets = dict(KOBE[1], **{"solver.after_derailment": after},
                **{f"solver.{k}": v for k, v in solver.items()})
    return simulate(load_scenario(KOBE[0], sets))


@pytest.fixture(scope="module")
def kobe():
    return _kobe(0.0), _kobe(2.0)


def test_going_on_changes_nothing_before_the_derailment(kobe):
    """after_derailment = 0 stops at the derailment as before; going on gives the same run up
    to it (the contact past the tables is reached only after it) and then 2 s more."""
    stop, going = kobe
    assert stop.derailed and going.derailed
    assert (going.derail_time, going.derail_wheel, going.derail_mode) == (
        stop.derail_time, stop.derail_wheel, stop.derail_mode)
    n = stop.time.size
    np.testing.assert_array_equal(going.state[:n], stop.state)
    assert going.time[-1] == pytest.approx(stop.derail_time + 2.0, abs=2e-3)
    assert "post_derailment" not in stop.info


def test_the_largest_offset_converges_with_the_step(kobe):
    """Kobe at 1.3, 2 s past the derailment: halving both steps (the coarse step, so every
    sub-step with it) changes the largest wheelset offset by under 5 %."""
    _, going = kobe
    half = _kobe(2.0, dt_tread=5e-4, output_dt=1e-3)
    a = max(going.info["post_derailment"]["wheelset_offset_m"])
    b = max(half.info["post_derailment"]["wheelset_offset_m"])
    assert a > 0.1  # it did leave its track
    assert b == pytest.approx(a, rel=0.05)


def test_a_car_overturning_after_its_derailment_ends_the_run_there():
    """Shaken far past its limit (1 m at 2 Hz) with guides, the car rolls past its overturning
    roll within the 2 s after its derailment: the run ends at that step, not contained, and
    its records run on in output steps to it (none after, none stale)."""
    res = simulate(load_scenario("artificial_wave", {
        "excitation.lateral.amplitude": 1.0, "excitation.lateral.frequency": 2.0,
        "duration": 3.3, "solver.after_derailment": 2.0, "guides.enabled": True,
        "track.containment_offset": 0.5}))
    post = res.info["post_derailment"]
    assert res.derailed and post["overturned"] and post["contained"] is False
    assert post["until_s"] < res.derail_time + 2.0
    step = res.scenario["solver"]["output_dt"]
    assert np.max(np.diff(res.time)) == pytest.approx(step, rel=1e-6)
    roll = res.state[-1, L.body_dof_slot(L.CB_ROLL)]
    assert abs(roll) > res.parameters["par"]["roll_limit"]
