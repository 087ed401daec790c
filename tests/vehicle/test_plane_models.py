"""The plane models: statics, a quasi-static hand calculation, the shared statics, and the
options that reach them from the 39-DOF model they are built from."""

import dataclasses

import numpy as np
import pytest

from derail.constants import GRAVITY
from derail.errors import InputError
from derail.kernels import layout as L
from derail.kernels import plane as kp
from derail.run.assembly import build_model
from derail.vehicle.parameters import load_vehicle
from derail.vehicle.plane_models import build3, build9, simulate_plane


@pytest.fixture(scope="module")
def m39():
    return build_model({"duration": 0.1})


@pytest.fixture(scope="module")
def model(m39):
    return build3(m39)


def test_static_equilibrium(model):
    dxdt = np.zeros(L.N_X3)
    wheel = np.zeros(L.N_PLANE_OUT)
    kp.rhs3(0.0, np.zeros(L.N_X3), model.par, np.zeros((L.N_TT, 10)), dxdt, wheel)
    assert np.all(dxdt == 0.0)
    assert wheel[L.PO_P] == wheel[L.PO_P + 1] == model.par[L.PL_PS]
    assert wheel[L.PO_Q] == wheel[L.PO_Q + 1] == 0.0


def test_static_wheel_load_by_hand(model):
    """The plane model carries the static wheel load of the hand calculation
    (m_b + 2 m_t + 4 m_w) g / 8 of this symmetric car."""
    veh = load_vehicle("shinkansen")
    ps = (veh["car_body.mass"] + 2 * veh["truck.mass"] + 4 * veh["wheelset.mass"]) * GRAVITY / 8
    assert model.par[L.PL_PS] == pytest.approx(ps, rel=1e-9)


def test_options_reach_the_plane_models():
    """A vehicle override, the friction and the rail inclination given to the scenario reach
    both plane models (they are built from the same Model)."""
    base = build_model({"duration": 0.1})
    other = build_model({"duration": 0.1, "track": {"friction": 0.1, "inclination": 0.05},
                         "vehicle": {"overrides": {"lateral_damper.damping": 1.0e5}}})
    for build, slot in ((build3, L.P3_CSY), (build9, L.P9_CSY)):
        a, b = build(base), build(other)
        assert b.par[slot] == 1.0e5 != a.par[slot]
        assert b.par[L.PL_QP_LIMIT] > a.par[L.PL_QP_LIMIT]  # Nadal rises as mu falls
        assert b.flange_angle != a.flange_angle  # other rail cant, other tables
    assert build9(other).par[L.P9_MU] == 0.1


@pytest.mark.parametrize("kw, text", [({"guard": True}, "guard"),
                                      ({"vertical_ratio": 0.5}, "vertical")])
def test_plane_models_refuse_options_they_would_ignore(kw, text):
    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.engine.runners import WaveRunner

    with pytest.raises(InputError, match=text):
        WaveRunner(CurveOptions(frequencies=[1.5], model="3dof", **kw))


def test_quasi_static_q_over_p_by_hand(model):
    """A steady lateral track acceleration a = 0.4 m/s^2 (ramped in, then held). By hand: each
    wheelset's rails carry its own inertia and half of the truck's and the half body's,
    Q = (m_w + (m_b/2 + m_t)/2) a with m_b the whole car body; the load transfer follows from the
    roll balance at rail level with the spring deflections of the statics (air-spring shear
    below the stopper gap here)."""
    veh = load_vehicle("shinkansen")
    a = 0.4
    t_ramp, t_end, dt = 2.0, 12.0, 1e-3
    t = np.arange(0.0, t_end + 2.0, dt)
    acc = np.clip(t / t_ramp, 0.0, 1.0) * a
    vel = np.cumsum(acc) * dt
    disp = np.cumsum(vel) * dt
    ttab = np.zeros((L.N_TT, t.size))
    ttab[L.TT_LAT], ttab[L.TT_LAT_V] = disp, vel
    r = simulate_plane(model, ttab, t_end)
    assert not r["derailed"]
    mb, mt, mw = veh["car_body.mass"] / 2, veh["truck.mass"], veh["wheelset.mass"]
    q_hand = (mw + (mb + mt) / 2) * a
    assert np.mean(r["Q"][-2000:, 0]) == pytest.approx(q_hand, rel=0.02)
    # load transfer by hand
    hb, ht, hs, r0 = (veh["car_body.cg_height"], veh["truck.cg_height"],
                      veh["secondary.height"], veh["wheelset.wheel_radius"])
    ksy = 2 * veh["secondary.lateral_stiffness"]
    kphi = 2 * veh["secondary.vertical_stiffness"] * veh["secondary.half_spacing"] ** 2
    kpl = 4 * veh["primary.lateral_stiffness"]
    arm = hb - hs
    fs = -mb * a
    d = fs / ksy
    assert abs(d) < veh["lateral_stopper.gap"]
    phi = -arm * fs / (kphi - mb * GRAVITY * arm)
    yt = -(mb + mt) * a / kpl
    yb = yt + d - arm * phi
    s = mb * (GRAVITY * yb - hb * a) + mt * (GRAVITY * yt - ht * a) - 2 * mw * r0 * a
    p_right = model.par[L.PL_PS] - s / (4 * model.par[L.P3_B])
    assert np.mean(r["P"][-2000:, 0]) == pytest.approx(p_right, rel=0.01)
    qp = np.mean(r["Q"][-2000:, 0] / r["P"][-2000:, 0])
    assert qp == pytest.approx(q_hand / p_right, rel=0.03)


@pytest.mark.slow
def test_3dof_curve_below_the_39dof_curve():
    """The paper: direct simulation gives higher limits than the indirect plane model."""
    from derail.studies.curves import limit_curve as lc
    from derail.studies.curves.curve_options import CurveOptions

    opts = dict(frequencies=[1.5], tol_m=0.01, amp_max_m=0.4, check_monotonic=False)
    p3 = lc.limit_curve(CurveOptions(model="3dof", **opts), workers=1)[0]
    p39 = lc.limit_curve(CurveOptions(**opts), workers=1)[0]
    assert p3["mode"] in ("unloading", "Q/P")
    assert p3["limit_amplitude_m"] < p39["limit_amplitude_m"]


def _steady_acceleration_table(a, t_ramp=2.0, t_end=14.0, dt=1e-3):
    t = np.arange(0.0, t_end, dt)
    acc = np.clip(t / t_ramp, 0.0, 1.0) * a
    vel = np.cumsum(acc) * dt
    ttab = np.zeros((L.N_TT, t.size))
    ttab[L.TT_LAT], ttab[L.TT_LAT_V] = np.cumsum(vel) * dt, vel
    return ttab


def test_9dof_static_equilibrium_and_shared_statics(model, m39):
    m9 = build9(m39)
    dxdt = np.zeros(L.N_X9)
    wheel = np.zeros(L.N_PLANE_OUT)
    kp.rhs9(0.0, np.zeros(L.N_X9), m9.par, np.zeros((L.N_TT, 10)), dxdt, wheel)
    assert np.max(np.abs(dxdt)) < 1e-9
    # two real wheels per side: twice the static wheel load of the other models
    np.testing.assert_allclose(wheel[L.PO_P:L.PO_P + 2], 2 * model.par[L.PL_PS], rtol=1e-12)
    # the cone's lateral part, P tan(gamma), the same on both rails
    assert wheel[L.PO_Q] == pytest.approx(wheel[L.PO_Q + 1])


def test_3dof_and_9dof_agree_on_quasi_static_lateral_force(model, m39):
    """Under the same steady track acceleration the rails carry the same lateral force per
    wheelset in both plane models (the 9DOF lumps the truck's two wheelsets)."""
    a = 0.4
    r3 = simulate_plane(model, _steady_acceleration_table(a), 12.0)
    r9 = simulate_plane(build9(m39), _steady_acceleration_table(a), 12.0)
    q3 = np.mean(r3["Q"][-2000:, 0])
    net9 = np.mean(r9["Q"][-4000:, 0] - r9["Q"][-4000:, 1]) / 2  # per wheelset, net lateral
    assert net9 == pytest.approx(q3, rel=0.03)


def test_the_papers_qp_criterion_for_the_plane_models(m39):
    """--qp-limit: the paper's 3DOF criterion, "only the ratio of Q/P (< 2)": the limit
    replaces Nadal's and unloading alone no longer derails (the artificial wave at 1.5 Hz,
    250 mm, derails the default 3DOF, and not with Q/P > 2; 1 m derails it by Q/P), and a
    wheel at zero load pushed toward its flange counts as above any limit: with the static
    load cut to 1 N (so that a wheel's load is at or below zero whenever it unloads), a
    limit of 99 still derails on the first such instant, as Q/P, and does not without the
    rule. The 39-DOF model refuses the option (it detects the derailment itself)."""
    from derail.studies.curves.curve_options import CurveOptions
    from derail.track import excitation as ex

    base = build3(m39)
    paper = build3(m39, qp_limit=2.0)
    assert paper.par[L.PL_QP_LIMIT] == 2.0 and paper.par[L.PL_UNLOADING] == 0.0
    assert paper.par[L.PL_QP_ZERO_LOAD] == 1.0 and base.par[L.PL_QP_ZERO_LOAD] == 0.0
    assert build9(m39, qp_limit=2.0).par[L.PL_QP_LIMIT] == 2.0

    def wave(pm, a, par=None):
        lat = ex.artificial_wave(a, 1.5, dt=1e-3, t_start=0.3, duration=4.5)
        t0, dt, ttab = ex.time_table(lat, None, 1e-3, 4.5)
        if par is not None:
            pm = dataclasses.replace(pm, par=par)
        return simulate_plane(pm, ttab, 3.8, t0=t0, dt_table=dt)

    assert wave(base, 0.25)["derailed"] and not wave(paper, 0.25)["derailed"]
    assert wave(paper, 1.0)["mode"] == "Q/P"
    light = build3(m39, qp_limit=99.0).par.copy()
    light[L.PL_PS] = 1.0
    r = wave(paper, 0.1, light)
    assert r["derailed"] and r["mode"] == "Q/P"
    k = int(np.searchsorted(r["time"], r["time_s"]))
    assert r["P"][k, r["wheel"]] <= 0.0 < r["Q"][k, r["wheel"]]
    light[L.PL_QP_ZERO_LOAD] = 0.0
    assert not wave(paper, 0.1, light)["derailed"]
    with pytest.raises(InputError, match="`qp_limit`"):
        CurveOptions(frequencies=[1.5], qp_limit=2.0).validated()
    with pytest.raises(InputError, match="`qp_limit`"):
        CurveOptions(frequencies=[1.5], model="3dof", qp_limit=-1.0).validated()
    CurveOptions(frequencies=[1.5], model="3dof", qp_limit=2.0).validated()
