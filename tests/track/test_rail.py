"""Rail springs after Hoshino (Eq. 11-16), rail damping, the anti-derailment guard (Eq. 19)."""

import math

import pytest

from derail.errors import InputError
from derail.kernels.trackside import anti_tilt, guard_force, torsional_compliance
from derail.track.rail import PAPER_GUARD, RAIL_60KG, Guard, RailParameters

# the paper's section 6 values, typed again here in kN and m as printed
KN = 1e3


def test_anti_tilt_full_contact_is_eq14():
    # Eq. 14 by hand: (k1r b1r^2/12 + k2r b2r^2/2) / a_r
    hand = (89_000 * KN * 0.138**2 / 12 + 5_780 * KN * 0.103**2 / 2) / 0.6
    assert RAIL_60KG.anti_tilt() == pytest.approx(hand, rel=1e-12)


def test_anti_tilt_falls_once_the_pad_lifts():
    w1 = 60e3
    theta1 = 2 * w1 / (0.138 * 89e6)  # Eq. 16b
    k0 = RAIL_60KG.anti_tilt(0.0, w1)
    assert RAIL_60KG.anti_tilt(0.99 * theta1, w1) == k0
    ks = [RAIL_60KG.anti_tilt(f * theta1, w1) for f in (1.01, 2.0, 5.0, 20.0)]
    assert all(a > b for a, b in zip(ks, ks[1:], strict=False))
    assert ks[0] < k0 * 1.05


def test_k_ry_in_band_and_frequencies():
    """k_ry of the paper's 60 kg track lies in the band of lateral rail-support stiffness for
    discretely supported 60 kg rails, 10 to 20 MN/m per wheel (docs/track.md); the natural
    frequencies follow from it and the masses."""
    k = RAIL_60KG.lateral_stiffness()
    assert 10e6 < k < 20e6
    f = RAIL_60KG.natural_frequencies(890.0)
    assert f["rail_alone_hz"] == pytest.approx(math.sqrt(k / 100.0) / (2 * math.pi))
    assert f["with_wheel_hz"] == pytest.approx(math.sqrt(k / 990.0) / (2 * math.pi))


def _params(scale_n, scale_m):
    """The paper's parameters in units of (scale_n N, scale_m m)."""
    n, m = scale_n, scale_m
    return dict(k_f=RAIL_60KG.anti_tilt() / n, a_r=0.6 / m, n=1.7, c_t=230.3e3 / (n * m * m),
                c_w=3.26e3 / (n * m**4), h0=0.136 / m, h2r=0.038 / m, k_y=19.6e6 / (n / m**2),
                ei_y=1.072e6 / (n * m * m))


def _printed_eq12(k_f, a_r, n, c_t, c_w, h0, h2r, k_y, ei_y):
    alpha = math.sqrt(c_t / c_w)
    beta = (k_y / (4 * ei_y)) ** 0.25
    num = (a_r * k_f * n * (a_r * alpha - 1) * (1 + a_r * beta * h2r / (2 * h0))
           + (1 + h2r / h0) * alpha * c_t)
    den = a_r * k_f * (a_r * k_f * alpha * n * (a_r * alpha - 1) + (1 + 2 * n) * alpha * c_t)
    return num / den


def test_dimension_check_of_eq12():
    """d [rad/(N m)] must not depend on the units it is computed in. Ours (Eq. 12 with the
    alpha of the denominator's first term dropped) passes in kN-mm; the printed form does not,
    which is why we changed it (docs/track.md)."""
    d_si = torsional_compliance(**_params(1.0, 1.0))
    d_knmm = torsional_compliance(**_params(1e3, 1e-3)) / (1e-3 * 1e3)  # back to 1/(N m)
    assert d_knmm == pytest.approx(d_si, rel=1e-12)
    p_si = _printed_eq12(**_params(1.0, 1.0))
    p_knmm = _printed_eq12(**_params(1e3, 1e-3)) / (1e-3 * 1e3)
    assert abs(p_knmm / p_si - 1) > 0.1


def test_vertical_spring():
    assert math.isinf(RAIL_60KG.vertical_stiffness(0.0))
    d = RAIL_60KG.torsional_compliance()
    assert RAIL_60KG.vertical_stiffness(0.01) == pytest.approx(1 / (0.01**2 * d))
    soft = RailParameters(D=50e6)
    beta = (50e6 / (4 * 6.359e6)) ** 0.25
    zeta = 0.6 * beta / 2
    kp = 8 * 6.359e6 * beta**3 / (math.exp(-zeta) * (math.cos(zeta) + math.sin(zeta)))
    assert soft.vertical_bending_stiffness() == pytest.approx(kp)


def test_overrides_and_damping_basis():
    r = RailParameters(k_ry=30e6, c_ry=1e4)
    assert r.lateral_stiffness() == 30e6 and r.lateral_damping() == 1e4
    # default damping: the paper's guard loss ratio c/k = 7.756 kN s/m / 15,000 kN/m
    assert RAIL_60KG.lateral_damping() == pytest.approx(
        RAIL_60KG.lateral_stiffness() * 7.756 / 15000)


def test_bad_rail_parameters():
    with pytest.raises(InputError, match="m_r"):
        RailParameters(m_r=-1.0)
    with pytest.raises(InputError, match="h_rq"):
        RailParameters(h_rq=0.1)


def test_guard_zero_inside_gap_and_pushes_outward():
    g = PAPER_GUARD
    assert (g.gap, g.stiffness, g.damping) == (0.03, 15e6, 7.756e3)
    for y in (0.01, 0.0, -0.02, -0.0299999):
        assert g.force(y, -1.0) == 0.0
    assert g.force(-0.031, 0.0) == pytest.approx(15e6 * 0.001)
    assert g.force(-0.031, +10.0) == 0.0  # the damper never pulls the wheel onto the guard
    assert Guard().force(-0.05) == 0.0  # off by default
    assert guard_force(-0.04, -0.1, 0.03, 1e6, 1e3) == pytest.approx(1e6 * 0.01 + 1e3 * 0.1)


def test_anti_tilt_kernel_without_load_lifts_at_once():
    k0 = anti_tilt(0.0, 0.0, 89e6, 5.78e6, 0.138, 0.103, 0.6)
    assert anti_tilt(1e-4, 0.0, 89e6, 5.78e6, 0.138, 0.103, 0.6) < k0


def test_loaded_lateral_stiffness_softens_when_the_pad_lifts():
    k0 = RAIL_60KG.lateral_stiffness()
    assert RAIL_60KG.loaded_lateral_stiffness(10e3, 70e3) == pytest.approx(k0)
    k_lift = RAIL_60KG.loaded_lateral_stiffness(60e3, 30e3)
    assert k_lift < 0.8 * k0
    assert RAIL_60KG.loaded_lateral_stiffness(60e3, 70e3) > k_lift  # more load, less lift
    # analysis only: the rail report carries it (the vehicle runs on the linear k_ry)
    rep = RAIL_60KG.report(lateral_force=60e3, wheel_load=30e3)
    assert rep["k_ry_loaded_N_m"] == k_lift and rep["k_ry_N_m"] == pytest.approx(k0)


def test_a_rails_bending_length_is_its_beams_one_over_beta():
    """1 / beta = (4 EI / D)^(1/4) of a beam on an elastic foundation: 0.89 m for the model's
    rail (EI_z 6.359 MN m^2) on D 40 MN/m^2; a rigid support (the paper's) has none."""
    import math

    from derail.track.rail import RailParameters

    assert RailParameters(D=4.0e7).bending_length() == pytest.approx(
        (4 * 6.359e6 / 4.0e7) ** 0.25, rel=1e-12)
    assert 0.88 < RailParameters(D=4.0e7).bending_length() < 0.90
    assert RailParameters(D=math.inf).bending_length() == 0.0
