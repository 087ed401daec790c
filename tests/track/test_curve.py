"""A curve's loads and motion in the canted track plane (derail.track.curve): the balance
speed by hand, the loads' directions, the ground's motion resolved and back, and the keys of
[track.curve] refused by name."""

import math

import numpy as np
import pytest

from derail.constants import GRAVITY
from derail.errors import InputError
from derail.kernels import layout as L
from derail.track.curve import Curve, curve_of

R4000 = Curve(radius_m=4000.0, cant_m=0.2, hand="right")


def test_the_balance_speed_is_the_textbooks():
    """tan theta = V^2 / (g R): R 4,000 m, 200 mm over 1,500 mm balance at 261.5 km/h (the
    issue's 'about 260'); there the lateral specific force vanishes and the car is pressed
    onto the plane by g / cos theta."""
    v = R4000.balance_speed
    assert v * 3.6 == pytest.approx(3.6 * math.sqrt(GRAVITY * 4000.0 * 0.2 / math.sqrt(
        1.5 ** 2 - 0.2 ** 2)), rel=1e-12)
    assert 255.0 < v * 3.6 < 265.0
    assert R4000.lateral_acceleration(v) == pytest.approx(0.0, abs=1e-12)
    assert R4000.normal_gravity(v) == pytest.approx(GRAVITY / math.cos(R4000.theta))
    assert R4000.cant_deficiency(v) == pytest.approx(0.0, abs=1e-12)


def test_the_loads_point_outward_above_the_balance_speed_and_inward_below():
    """A right-hand curve's outer rail is the left (+y): above the balance speed the specific
    force points left, below it right; a left-hand curve mirrors it. 300 km/h on R 4,000 m:
    V^2/R cos theta - g sin theta = 1.7361 x 0.99107 - 1.3080 = 0.4126 m/s^2 (by hand), a
    deficiency of 1.5 x 0.4126 / g = 63.1 mm (the practice's 1.5 V^2 / (g R) - 0.2: 66 mm)."""
    v = 300.0 / 3.6
    assert R4000.lateral_acceleration(v) == pytest.approx(
        v ** 2 / 4000.0 * math.cos(R4000.theta) - GRAVITY * 0.2 / 1.5)
    assert 0.40 < R4000.lateral_acceleration(v) < 0.42
    assert R4000.cant_deficiency(v) == pytest.approx(0.0631, abs=2e-4)
    assert R4000.lateral_acceleration(200 / 3.6) < 0.0 < R4000.lateral_acceleration(v)
    left = Curve(4000.0, 0.2, "left")
    assert left.lateral_acceleration(v) == -R4000.lateral_acceleration(v)


def test_the_grounds_motion_resolved_into_the_plane_and_back():
    """A horizontal motion u toward the raised (left) rail of a right-hand curve has u cos
    theta along the plane and -u sin theta normal to it (the plane rises toward the left);
    vertical w: +w sin theta and w cos theta; the inverse gives the table back."""
    tt = np.zeros((L.N_TT, 3))
    tt[L.TT_LAT] = [1.0, 0.0, 2.0]
    tt[L.TT_VER] = [0.0, 1.0, 0.0]
    tt[L.TT_LAT_V] = [0.5, 0.0, 0.0]
    c, s = math.cos(R4000.theta), math.sin(R4000.theta)
    out = R4000.in_track_plane(tt)
    np.testing.assert_allclose(out[L.TT_LAT], [c, s, 2 * c])
    np.testing.assert_allclose(out[L.TT_VER], [-s, c, -2 * s])
    np.testing.assert_allclose(out[L.TT_VER_V], [-0.5 * s, 0.0, 0.0])
    np.testing.assert_allclose(R4000.in_track_plane(out, inverse=True), tt, atol=1e-15)
    left = Curve(4000.0, 0.2, "left").in_track_plane(tt)
    np.testing.assert_allclose(left[L.TT_VER], [s, c, 2 * s])


@pytest.mark.parametrize(("curve", "match"), [
    ({"radius": 900.0}, "at least 1000 m"),
    ({"radius": -1.0}, "a radius in m"),
    ({"radius": 4000.0, "cant": 0.3}, "cant must be 0 to 0.2 m"),
    ({"radius": 4000.0, "hand": "up"}, "hand must be left or right"),
    ({"radius": 4000.0, "entry_transition": 300.0}, "needs `start`"),
    ({"radius": 4000.0, "radus": 1.0}, "no key 'radus'"),
    (3.0, "must be a table"),
])
def test_a_curves_bad_keys_are_refused_by_name(curve, match):
    with pytest.raises(InputError, match=match):
        curve_of({"curve": curve}, "s.toml")


def test_straight_track_is_no_curve():
    assert curve_of({}) is None and curve_of({"curve": {"radius": math.inf}}) is None
