"""The curve's geometry under a car (derail.kernels.curving) against its closed forms: in the
body of a curve a wheelset x from the car's centre finds the track at the versine kappa x^2 / 2
and the heading kappa x; at the start of a clothoid of length L the track ahead is at
kappa x^3 / (6 L) (the clothoid's cubic) heading kappa x^2 / (2 L); the car's frame takes the
cant's mean over its wheelsets' span; its loads vanish in the body at the balance speed."""

import math

import numpy as np
import pytest

from derail.kernels import curving
from derail.kernels import layout as L

R = 4000.0
V = 70.0


def _par(s1=-math.inf, s2=-math.inf, s3=math.inf, s4=math.inf, roll=0.1, kappa=-1.0 / R):
    par = np.zeros(L.N_PAR)
    par[L.P_SPEED] = V
    par[L.P_L0:L.P_L0 + 4] = (0.0, 2.5, 17.5, 20.0)  # the car's centre 10 m behind the front
    par[L.P_CURVE_ON] = 1.0
    par[L.P_CURVE_KAPPA] = kappa
    par[L.P_CURVE_ROLL] = roll
    par[L.P_CURVE_S1:L.P_CURVE_S4 + 1] = (s1, s2, s3, s4)
    par[L.P_CURVE_HALF_BASE] = 0.75
    par[L.P_GRAVITY] = 9.80665
    return par


@pytest.mark.parametrize("j", range(4))
def test_in_the_body_the_track_is_at_its_versine(j):
    par = _par()
    t = 3.0
    frame = curving.car_frame(par, t)
    x_along = V * t - par[L.P_L0 + j]
    x = x_along - frame[0]
    y, yd, psi, dz, dzd = curving.curve_at_wheelset(par, t, x_along, frame)
    kappa = par[L.P_CURVE_KAPPA]
    assert y == pytest.approx(kappa * x * x / 2, rel=1e-12)
    assert psi == pytest.approx(kappa * x, rel=1e-12)
    assert yd == pytest.approx(0.0, abs=1e-15)  # the geometry stands still in the frame
    assert (dz, dzd) == (0.0, 0.0)
    assert frame[3] == pytest.approx(0.1, rel=1e-14) and frame[2] == frame[5] == 0.0


def test_at_the_clothoids_start_the_track_ahead_is_its_cubic():
    """The car's centre at the clothoid's start (s = 500 m, L = 300 m): the front wheelset,
    10 m ahead, finds the track at kappa x^3 / (6 L) and heading kappa x^2 / (2 L); the
    rear ones on the straight's tangent, 0; the rails under the front wheelset rolled by
    the cant's ramp over 10 m against the frame's mean."""
    lt = 300.0
    par = _par(500.0, 500.0 + lt, 2000.0, 2300.0)
    t = (500.0 + 10.0) / V
    frame = curving.car_frame(par, t)
    assert frame[0] == pytest.approx(500.0, abs=1e-9)
    kappa = par[L.P_CURVE_KAPPA]
    y, yd, psi, dz, _ = curving.curve_at_wheelset(par, t, V * t, frame)
    x = 10.0
    assert y == pytest.approx(kappa * x ** 3 / (6 * lt), rel=1e-9)
    assert psi == pytest.approx(kappa * x ** 2 / (2 * lt), rel=1e-9)
    assert yd == pytest.approx(V * kappa * x ** 2 / (2 * lt), rel=1e-9)
    # the frame's roll: the mean of the ramp over the 20 m span, half of it on the ramp
    ramp = 0.1 / lt
    assert frame[3] == pytest.approx(ramp * 10.0 ** 2 / 2 / 20.0, rel=1e-9)
    assert dz == pytest.approx(0.75 * math.sin(ramp * 10.0 - frame[3]), rel=1e-9)
    back = curving.curve_at_wheelset(par, t, V * t - 20.0, frame)
    assert back[0] == pytest.approx(0.0, abs=1e-15) and back[2] == pytest.approx(0.0, abs=1e-15)


def test_the_frames_accelerations_in_a_clothoid():
    """Inside the entry's ramp the frame's yaw acceleration is V^2 kappa_b / L; where its
    span straddles the ramp's start its roll acceleration is V^2 (phi_b / L) / span."""
    lt = 300.0
    par = _par(500.0, 500.0 + lt, 2000.0, 2300.0)
    inside = curving.car_frame(par, (700.0 + 10.0) / V)
    assert inside[2] == pytest.approx(V * V * par[L.P_CURVE_KAPPA] / lt, rel=1e-12)
    assert inside[5] == 0.0
    straddle = curving.car_frame(par, (505.0 + 10.0) / V)
    assert straddle[5] == pytest.approx(V * V * (0.1 / lt) / 20.0, rel=1e-12)


def test_the_shape_integrals_are_exact_across_the_breakpoints():
    par = _par(10.0, 40.0, 60.0, 100.0)
    s = np.linspace(-20.0, 130.0, 300001)
    u = np.array([curving.curve_shape(par, x) for x in s])
    i1, i2 = curving.shape_integrals(par, 130.0, -20.0, 50.0)
    assert i1 == pytest.approx(-np.trapezoid(u, s), rel=1e-8)
    assert i2 == pytest.approx(-np.trapezoid((50.0 - s) * u, s), rel=1e-7)
    assert i1 == pytest.approx(-(30.0 / 2 + 20.0 + 40.0 / 2), rel=1e-12)


def test_at_the_balance_speed_the_body_feels_no_lateral_load():
    theta = 0.1
    par = _par(roll=theta)
    par[L.P_SPEED] = math.sqrt(9.80665 * R * math.tan(theta))
    frame = curving.car_frame(par, 1.0)
    assert frame[6] == pytest.approx(0.0, abs=1e-12)
    assert frame[7] == pytest.approx(9.80665 / math.cos(theta), rel=1e-12)


def test_the_shaking_turns_into_the_frame_only_where_its_roll_differs():
    par = _par()
    frame = curving.car_frame(par, 1.0)
    sh = (0.1, 0.2, 0.3, 0.4)
    assert curving.shaking_in_frame(par, frame, sh) == pytest.approx(sh, rel=1e-15)
    # the frame level (on the straight), the shaking given in the body's plane rolled by 0.1
    lat, _, ver, _ = curving.shaking_in_frame(par, curving.STRAIGHT, sh)
    assert (lat, ver) == pytest.approx((0.1 * math.cos(0.1) - 0.3 * math.sin(0.1),
                                        0.1 * math.sin(0.1) + 0.3 * math.cos(0.1)))


def test_a_rounded_kink_keeps_the_ramps_slope_continuous_and_the_integrals_exact():
    """Each kink rounded by a parabola over +-2 m: u' runs linearly from one side's slope to
    the other's, u meets both lines at the rounding's ends, and the integrals stay exact
    (Simpson's rule on the parabola's cubic)."""
    par = _par(10.0, 40.0, 60.0, 100.0)
    par[L.P_CURVE_ROUND] = 2.0
    assert curving.curve_slope(par, 10.0) == pytest.approx(0.5 / 30.0, rel=1e-12)
    assert curving.curve_slope(par, 8.0) == 0.0 and curving.curve_slope(par, 12.0) == (
        pytest.approx(1.0 / 30.0, rel=1e-12))
    assert curving.curve_shape(par, 12.0) == pytest.approx(2.0 / 30.0, rel=1e-12)
    assert curving.curve_shape(par, 10.0) == pytest.approx(0.5 * 2.0 / 30.0 / 2, rel=1e-12)
    s = np.linspace(-20.0, 130.0, 300001)
    u = np.array([curving.curve_shape(par, x) for x in s])
    du = np.array([curving.curve_slope(par, x) for x in s])
    assert np.max(np.abs(np.diff(du))) < 1e-5  # no step anywhere
    i1, i2 = curving.shape_integrals(par, -20.0, 130.0, 50.0)
    assert i1 == pytest.approx(np.trapezoid(u, s), rel=1e-8)
    assert i2 == pytest.approx(np.trapezoid((50.0 - s) * u, s), rel=1e-7)
