"""A car standing in the body of a curve (derail.track.curve in the assembly): at the balance
speed its wheels are loaded alike; under a cant deficiency or excess the loads move to the
outer or inner rail by the whole car's moment balance; a curve of infinite radius is straight
track to the last bit; a study on the curve at the balance speed is straight track shaken by
the ground's motion resolved into the canted plane."""

import math

import numpy as np
import pytest

from derail.kernels import layout as L
from derail.run.assembly import build_model, evaluate, static_equilibrium
from derail.run.simulate import simulate

CURVE = {"radius": 4000.0, "cant": 0.2, "hand": "right"}


def _at_rest(speed_kmh, curve=CURVE):
    """The model at rest and its wheels' work array (``curve`` None: straight track)."""
    track = {"curve": curve} if curve else {}
    m = static_equilibrium(build_model({"duration": 1.0, "speed_kmh": speed_kmh,
                                        "track": track}))
    return m, evaluate(m, m.y_static)[1]


def test_at_the_balance_speed_the_wheels_are_loaded_alike():
    """261.5 km/h balances R 4,000 m with 200 mm: the car's left and right wheels carry alike
    within 1 % (the issue's check, taken over the car: each wheelset's own pair differs by
    the roll moment of the lateral creep force that steers it, up to 8 % on the leading
    wheelsets), together 1 / cos theta of the straight track's (the plane carries the
    weight and the centripetal force)."""
    m, work = _at_rest(261.52)
    assert m.track_info["curve"]["cant_deficiency_m"] == pytest.approx(0.0, abs=2e-4)
    p = work[:, L.W_P]
    assert abs(p[0::2].sum() - p[1::2].sum()) <= 0.01 * p[1::2].sum()
    straight = _at_rest(261.52, curve=None)[1][:, L.W_P]
    theta = m.track_info["curve"]["cant_angle_rad"]
    assert p.sum() == pytest.approx(straight.sum() / math.cos(theta), rel=2e-3)


def _steady(overrides, radius, cant, hand="right"):
    """The car at rest on the curve at its balance speed with ``overrides`` of its values:
    each wheelset's offset and yaw against the track under it, and the model."""
    import warnings

    from derail.errors import PlausibilityWarning
    from derail.kernels import curving
    from derail.track.curve import curve_of

    curve = {"radius": radius, "cant": cant, "hand": hand}
    v = curve_of({"curve": curve}).balance_speed
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PlausibilityWarning)  # the idealised cars
        m = static_equilibrium(build_model({"duration": 1.0, "speed_kmh": v * 3.6,
                                            "vehicle": {"overrides": overrides},
                                            "track": {"curve": curve}}))
    frame = curving.car_frame(m.par, 0.0)
    rel = []
    for j in range(L.N_WHEELSET):
        yt, _, psi, _, _ = curving.curve_at_wheelset(m.par, 0.0, -m.par[L.P_L0 + j], frame)
        rel.append((m.y_static[L.wheelset_dof(j, L.WS_Y)] - yt,
                    m.y_static[L.wheelset_dof(j, L.WS_YAW)] - psi))
    return np.array(rel), m


def _rolling(m):
    """(Delta r, contact arm) of the centred tread's table as functions of y_wr."""
    y = m.tables.y_wr
    tread = m.geo[L.BRANCH_TREAD]
    return (lambda q: np.interp(q, y, tread[L.FIELD_DELTA_R]),
            lambda q: m.par[L.P_BW] + np.interp(q, y, tread[L.FIELD_Y_CW]))


def test_a_free_wheelset_curves_on_its_pure_rolling_line():
    """Linear steady-curving theory's first result: a wheelset free to yaw (no primary
    longitudinal stiffness, no anchors) runs radially where its wheels' rolling radii differ
    as the curve asks, r_outer - r_inner = 2 b r0 / R (b each contact's arm: the moments of
    the longitudinal creep forces cancel): on R 4,000 m with the 1/40 treads 3.2 mm out.
    Within 5 % (the theory's own tolerance is 10 %; the lateral spring to the truck and the
    spin leave 2 %)."""
    from scipy.optimize import brentq

    rel, m = _steady({"primary.longitudinal_stiffness": 1.0, "bolster_anchor.stiffness": 1.0},
                     4000.0, 0.2)
    dr, arm = _rolling(m)
    r0, kappa = m.par[L.P_R0], m.par[L.P_CURVE_KAPPA]

    def moment(y):  # the longitudinal creepages' yaw moment over f11 (Eq. 3 with b / R)
        return arm(y) * (arm(y) * kappa + dr(y) / r0) - arm(-y) * (-arm(-y) * kappa
                                                                  + dr(-y) / r0)

    y0 = brentq(moment, 0.0, 0.006)
    assert 3.0e-3 < y0 < 3.4e-3
    np.testing.assert_allclose(rel[:, 0], y0, rtol=0.05)
    # radial within a tenth of a bogie's a / R (the lateral creep that holds each wheelset
    # against its primary lateral spring needs 0.02 mrad)
    assert np.all(np.abs(rel[:, 1]) < 0.1 * 1.25 / 4000.0)


def test_a_rigid_bogie_curves_as_linear_theory_says():
    """A rigid two-axle bogie free to yaw under the body (primary stiffness x 100, no
    anchors, no air-spring shear), on R 20,000 m at its balance speed, where linear theory
    holds (the wheels on their treads): the bogie tangent, each wheelset's angle of attack
    a / R (leading outward, trailing inward); both out by y = r0 (b + (C22 / C11) a^2 / b) /
    (lambda R) (Boocock 1969; Iwnicki's handbook, curving chapter): beyond the pure rolling
    line, because the angles of attack's lateral creep forces turn the bogie outward and
    the longitudinal creep must turn it back. Kalker's C11, C22 at the tread's ellipse,
    lambda the tread's secant conicity. Within 10 % (the issue's)."""
    from derail.kernels.kalker import kalker_coefficients

    radius = 20000.0
    rel, m = _steady({"primary.longitudinal_stiffness": 1.5e9, "primary.lateral_stiffness": 6e8,
                      "bolster_anchor.stiffness": 1.0, "secondary.longitudinal_stiffness": 1.0},
                     radius, 0.02)
    a = m.vehicle["truck.half_wheelbase"]
    np.testing.assert_allclose(rel[:, 1], [a / radius, -a / radius] * 2, rtol=0.10)
    dr, arm = _rolling(m)
    y = rel[:, 0].mean()
    lam = (dr(y) - dr(-y)) / (2 * y)
    tread = m.geo[L.BRANCH_TREAD]
    i0 = int(np.argmin(np.abs(m.tables.y_wr)))
    c11, c22, _ = kalker_coefficients(tread[L.FIELD_KA, i0] / tread[L.FIELD_KB, i0],
                                      m.par[L.P_NU])
    b = arm(0.0)
    theory = m.par[L.P_R0] * (b + c22 / c11 * a * a / b) / (lam * radius)
    np.testing.assert_allclose(rel[:, 0], theory, rtol=0.10)
    assert theory > 3 * m.par[L.P_R0] * b / (lam * radius)  # well past the pure rolling line


def test_a_left_hand_curve_is_the_mirror_of_a_right_hand_one():
    right, mr = _steady({}, 4000.0, 0.2)
    left, ml = _steady({}, 4000.0, 0.2, hand="left")
    np.testing.assert_allclose(left, -right, rtol=1e-6, atol=1e-10)
    pr = evaluate(mr, mr.y_static)[1][:, L.W_P]
    pl = evaluate(ml, ml.y_static)[1][:, L.W_P]
    np.testing.assert_allclose(pl[0::2], pr[1::2], rtol=1e-8)


@pytest.mark.parametrize("speed_kmh", [300.0, 200.0])
def test_a_cant_deficiency_moves_the_load_between_the_rigid_car_and_newton(speed_kmh):
    """300 km/h (63 mm deficiency): the outer (left) wheels carry more; 200 km/h (excess): the
    inner. The load moved, times the contact points' half spacing b, is at least the rigid
    car's closed form, the lateral loads m a_y at their CG heights over the rail, and at most
    that plus the moment of the weights m g' over the lateral shift the suspension let each
    mass take (Newton for the whole car); docs/track.md says how much of the lean the model's
    linear kinematics carry."""
    m, work = _at_rest(speed_kmh)
    veh, y = m.vehicle, m.y_static
    ay = m.track_info["curve"]["lateral_acceleration_m_s2"]
    g = m.grav[L.body_dof_slot(L.CB_Z)] / -veh["car_body.mass"]  # g' of the plane
    p = work[:, L.W_P]
    moved = (p[1::2].sum() - p[0::2].sum()) * m.par[L.P_ROLL_ARM]
    masses = ([(veh["car_body.mass"], veh["car_body.cg_height"], L.body_dof_slot(L.CB_Y))]
              + [(veh["truck.mass"], veh["truck.cg_height"], L.truck_dof(k, L.TR_Y))
                 for k in range(2)]
              + [(veh["wheelset.mass"], veh["wheelset.wheel_radius"],
                  L.wheelset_dof(j, L.WS_Y)) for j in range(4)])
    rigid = sum(mass * ay * h for mass, h, _ in masses)
    lean = sum(mass * g * y[d] for mass, _, d in masses)
    assert np.sign(moved) == np.sign(ay) == np.sign(lean)
    assert abs(rigid) <= abs(moved) <= abs(rigid + lean)


def test_a_curve_of_infinite_radius_is_straight_track():
    sc = {"duration": 0.5, "excitation": {"lateral": {"type": "artificial", "amplitude": 0.1,
                                                       "frequency": 1.5, "t_start": 0.0}}}
    straight = simulate(sc)
    inf = simulate({**sc, "track": {"curve": {"radius": math.inf, "cant": 0.2}}})
    np.testing.assert_array_equal(inf.state, straight.state)
    assert "curve" not in inf.info and "curve" in simulate(
        {**sc, "track": {"curve": CURVE}}).info


@pytest.mark.slow
def test_at_the_balance_speed_the_limit_is_straight_tracks_shaken_in_the_plane():
    """The issue's check: on R 4,000 m, 200 mm at 260 km/h, 1.5 Hz, the limit amplitude A of the
    ground's horizontal motion is straight track's at 260 km/h shaken laterally by A cos theta
    and vertically by A sin theta (a left-hand curve: the plane rises toward the right, so
    the normal motion is in phase), within 3 % (3.4 mm: both found to 2 mm)."""
    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.curves.limit_curve import limit_curve

    theta = math.asin(0.2 / 1.5)

    def limit(**kw):
        opts = CurveOptions(frequencies=[1.5], speed_kmh=260.0, tol_m=2e-3, **kw).validated()
        return limit_curve(opts)[0]["limit_amplitude_m"]

    on_curve = limit(scenario={"track": {"curve": {**CURVE, "hand": "left"}}})
    straight = limit(vertical_ratio=math.tan(theta)) / math.cos(theta)
    assert on_curve == pytest.approx(straight, rel=0.03)


def test_a_train_of_one_on_the_curve_is_the_car_on_it():
    from derail.run.trainset import simulate_train

    sc = {"duration": 0.5, "speed_kmh": 300.0, "track": {"curve": CURVE},
          "excitation": {"lateral": {"type": "artificial", "amplitude": 0.1, "frequency": 1.5,
                                     "t_start": 0.0}}}
    np.testing.assert_array_equal(simulate_train(sc, cars=1).cars[0].state, simulate(sc).state)


def test_a_record_on_a_curve_runs_both_polarities():
    """The curve's outer rail is on one side: the other polarity is no mirror image."""
    from derail.studies.records.record_limit import asymmetry
    from derail.studies.records.record_options import RecordOptions

    o = RecordOptions("kobe-ns", scenario={"track": {"curve": CURVE}}).validated()
    assert "a curve" in asymmetry(o)
    assert asymmetry(RecordOptions("kobe-ns").validated()) == ""


def _twist_share(veh, par, ramp):
    """The wheel-load change [share of P_s] a ramp of ``ramp`` rad/m twists into a rigid car,
    by hand: each truck frame on its four primary springs over the wheelbase 2a (k b1^2
    dphi / 2b per wheel) and the body on its air springs over the truck centres 2l, shared by
    the truck's two wheelsets."""
    b = par[L.P_ROLL_ARM]
    ps = veh["car_body.mass"] / 8 + veh["truck.mass"] / 4 + veh["wheelset.mass"] / 2
    primary = veh["primary.vertical_stiffness"] * veh["primary.half_spacing"] ** 2 * (
        ramp * 2 * veh["truck.half_wheelbase"]) / (2 * b)
    secondary = veh["secondary.vertical_stiffness"] * veh["secondary.half_spacing"] ** 2 * (
        ramp * 2 * veh["truck.half_centre_distance"]) / (2 * b) / 2
    return (primary + secondary) / (ps * 9.80665)


def test_through_the_transitions_without_shaking_nothing_spikes():
    """The issue's check: into a 300 m transition (the cant ramped to 200 mm with the
    clothoid), 400 m of the body and out again at 260 km/h, no shaking: no derailment; Q/P
    nowhere above the quasi-static values of the straight and the body, and the least wheel
    load below theirs by no more than the ramp's twist explains by hand (3 % of P_s, with a
    half again for the car's dynamics)."""
    curve = {**CURVE, "start": 100.0, "entry_transition": 300.0, "length": 400.0,
             "exit_transition": 300.0}
    res = simulate({"duration": 18.0, "speed_kmh": 260.0, "track": {"curve": curve}})
    assert not res.derailed and res.status == L.STATUS_DONE
    (e0, e1), (x0, x1) = res.info["curve"]["transitions_s"]
    t = res.time
    qp = res.wheel["Q"] / res.wheel["P"]
    p = res.wheel["P"] / res.static_wheel_load
    ramps = ((t > e0 - 0.5) & (t < e1 + 0.5)) | ((t > x0 - 0.5) & (t < x1 + 0.5))
    steady = ((t > e1 + 1.5) & (t < x0 - 0.5)) | (t < e0 - 0.5) | (t > x1 + 1.5)
    model = build_model({"duration": 1.0})
    twist = _twist_share(model.vehicle, model.par, 0.2 / 1.5 / 300.0)
    assert 0.01 < twist < 0.05
    assert qp[ramps].max() <= qp[steady].max() * (1 + twist)
    assert p[ramps].min() >= p[steady].min() - 1.5 * twist


def test_a_train_is_refused_a_transition():
    from derail.errors import InputError
    from derail.run.trainset import build_train

    curve = {**CURVE, "start": 100.0, "entry_transition": 300.0}
    with pytest.raises(InputError, match="curve's body only"):
        build_train({"duration": 1.0, "track": {"curve": curve}}, cars=2)


@pytest.mark.parametrize("spec, match", [
    ({"entry_transition": 300.0}, "needs `start`"),
    ({"start": 100.0}, "needs its transitions"),
    ({"start": 100.0, "entry_transition": 300.0, "length": 500.0}, "needs its transitions"),
    ({"start": -5.0, "entry_transition": 300.0}, "at least 0"),
    ({"start": 100.0, "entry_transition": 1.0}, "at least 1.80 m long"),
    ({"start": 100.0, "entry_transition": 300.0, "rounding": -1.0}, "rounding must be"),
])
def test_a_curve_that_is_no_track_is_refused(spec, match):
    from derail.errors import InputError

    with pytest.raises(InputError, match=match):
        build_model({"duration": 1.0, "track": {"curve": {**CURVE, **spec}}})


@pytest.mark.parametrize("speed_kmh", [300.0, 200.0])
def test_under_a_deficiency_the_lean_and_the_load_moved_are_the_closed_forms(speed_kmh):
    """The issue's check, within 5 %: the car body's lean on its air springs and the load moved
    to the outer (300 km/h, 63 mm deficiency) or the inner rail (200 km/h, 83 mm excess)
    against the closed-form balance of the car on its suspension, for a car whose primary is
    10 x stiffer (the trucks held to their wheelsets) and whose lateral stops stand off.
    By hand: the body's roll phi = -d m a / (4 k_z b2^2 - m g' d) and lateral shift
    m a / (4 k_y) - d phi on four air springs of vertical k_z at +-b2 and shear k_y, their seats
    d below its CG; the load moved times the contacts' arms, a (m_c h_c + 2 m_t h_t + 4 m_w r0)
    + m_c g' d |phi| + the loads over the wheelsets' own offsets from the track (their steady
    curving). That is the balance of the elements as the model writes them, each force at its
    own end; the weight's couple over the springs' shear, m_c g' m_c a / (4 k_y), is not in the
    model (10-14 kN m here: issue 53) and not in the check."""
    import warnings

    from derail.errors import PlausibilityWarning
    from derail.kernels import curving

    overrides = {"primary.vertical_stiffness": 1.18e7, "primary.lateral_stiffness": 6e7,
                 "lateral_stopper.gap": 0.2, "lateral_stopper.stiff_gap": 0.3}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PlausibilityWarning)
        m = static_equilibrium(build_model({"duration": 1.0, "speed_kmh": speed_kmh,
                                            "vehicle": {"overrides": overrides},
                                            "track": {"curve": CURVE}}))
    veh, y = m.vehicle, m.y_static
    work = evaluate(m, y)[1]
    a = m.track_info["curve"]["lateral_acceleration_m_s2"]
    g = m.par[L.P_CURVE_GN0]
    mc, hc = veh["car_body.mass"], veh["car_body.cg_height"]
    kz, ky = veh["secondary.vertical_stiffness"], veh["secondary.lateral_stiffness"]
    b2, d = veh["secondary.half_spacing"], hc - veh["secondary.height"]
    phi = -d * mc * a / (4 * kz * b2 ** 2 - mc * g * d)
    trucks = [L.truck_dof(k, q) for k in range(2) for q in (L.TR_Y, L.TR_ROLL)]
    roll = y[L.body_dof_slot(L.CB_ROLL)] - y[trucks[1::2]].mean()
    shift = y[L.body_dof_slot(L.CB_Y)] - y[trucks[0::2]].mean()
    assert roll == pytest.approx(phi, rel=0.05)
    assert shift == pytest.approx(mc * a / (4 * ky) - d * phi, rel=0.05)

    frame = curving.car_frame(m.par, 0.0)
    offsets = 0.0
    for j in range(L.N_WHEELSET):
        track_y = curving.curve_at_wheelset(m.par, 0.0, -m.par[L.P_L0 + j], frame)[0]
        offsets += work[2 * j:2 * j + 2, L.W_P].sum() * (y[L.wheelset_dof(j, L.WS_Y)] - track_y)
    closed = (a * (mc * hc + 2 * veh["truck.mass"] * veh["truck.cg_height"]
                   + 4 * veh["wheelset.mass"] * veh["wheelset.wheel_radius"])
              + mc * g * d * abs(phi) * np.sign(a) + offsets)
    y_wr = m.tables.y_wr
    moved = 0.0
    for i in range(L.N_WHEEL):  # each load at its contact, tread and flange
        s = -1.0 if i % 2 == 0 else 1.0
        pf = work[i, L.W_PF]
        for branch, load in ((L.BRANCH_TREAD, work[i, L.W_P] - pf), (L.BRANCH_FLANGE, pf)):
            arm = m.par[L.P_BW] + np.interp(work[i, L.W_YWR], y_wr, m.geo[branch, L.FIELD_Y_CR])
            moved += s * arm * load
    assert moved == pytest.approx(closed, rel=0.05)
    couple = mc * g * mc * a / (4 * ky)
    assert abs(couple) > 0.2 * abs(closed)  # what the model leaves out is no rounding
