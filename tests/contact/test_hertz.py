"""Hertz: closed-form sphere, N^(1/3) scaling, ellipse orientation, near-conformal guard."""

import numpy as np
import pytest

from derail.contact.hertz import MIN_B_OVER_A, contact_modulus, hertz_patch, shape_factors
from derail.errors import InputError

E, NU = 2.1e11, 0.28


def test_sphere_on_plane_closed_form():
    """a = (3 N R / (4 E*))^(1/3), approach a^2 / R (Johnson, eq. 4.22-4.23)."""
    R, n = 0.46, 1.0e5
    es = contact_modulus(E, NU)
    a, b, d, k, clamped = hertz_patch(n, 1 / (2 * R), 1 / (2 * R), E, NU)
    a_ref = (3 * n * R / (4 * es)) ** (1 / 3)
    assert a[0] == pytest.approx(a_ref, rel=1e-9)
    assert b[0] == pytest.approx(a_ref, rel=1e-9)
    assert d[0] == pytest.approx(a_ref**2 / R, rel=1e-9)
    assert k[0] == pytest.approx(1.5 * n / d[0])
    assert not clamped[0]


def test_crossed_cylinders_equal_radii_is_a_circle():
    # two cylinders of radius R crossed at right angles: A = B = 1/(2R) as for a sphere
    a, b, *_ = hertz_patch(5e4, 1 / (2 * 0.3), 1 / (2 * 0.3))
    assert a[0] == pytest.approx(b[0], rel=1e-9)


def test_scaling_and_orientation():
    A, B = 0.5 / 0.46, 0.5 / 0.3  # wheel r = 0.46 m on a R300 crown
    a1, b1, d1, *_ = hertz_patch(1e5, A, B)
    a8, b8, d8, *_ = hertz_patch(8e5, A, B)
    assert a8[0] / a1[0] == pytest.approx(2.0)
    assert d8[0] / d1[0] == pytest.approx(4.0)
    assert a1[0] > b1[0]  # larger semi-axis along the smaller curvature (rolling direction)
    a2, b2, *_ = hertz_patch(1e5, B, A)
    assert a2[0] == pytest.approx(b1[0]) and b2[0] == pytest.approx(a1[0])


def test_ellipse_ratio_relation():
    """The solved eccentricity satisfies Hertz's B/A relation (Johnson eq. 4.39)."""
    from scipy.special import ellipe, ellipk

    A, B = 1.0, 7.3
    ka, kb, _, _ = shape_factors(A, B, contact_modulus(E, NU))
    m = 1 - (kb[0] / ka[0]) ** 2
    ratio = ((ka[0] / kb[0]) ** 2 * ellipe(m) - ellipk(m)) / (ellipk(m) - ellipe(m))
    assert ratio == pytest.approx(B / A, rel=1e-8)


def test_near_conformal_guard():
    ka, kb, kd, clamped = shape_factors([1.0, 1.0, 1.0], [-0.5, 0.0, 2.0],
                                        contact_modulus(E, NU))
    assert list(clamped) == [True, True, False]
    assert np.all(np.isfinite(ka)) and np.all(np.isfinite(kb))
    # at the floor the ratio is that of B = MIN_B_OVER_A * A
    ka2, kb2, _, _ = shape_factors(1.0, MIN_B_OVER_A, contact_modulus(E, NU))
    assert ka[0] == pytest.approx(ka2[0]) and kb[0] == pytest.approx(kb2[0])


def test_bad_input():
    with pytest.raises(InputError, match="normal force"):
        hertz_patch(-1.0, 1.0, 1.0)
    with pytest.raises(InputError, match="curvature"):
        shape_factors(0.0, 1.0, 1e11)
