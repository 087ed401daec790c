"""Kalker's simplified theory: linear-theory limit, saturation, symmetry, convergence, CONTACT."""

import json
import math

import numpy as np
import pytest

from derail.contact.creep import creep_force
from derail.kernels.fastsim import GRID_SCRATCH, creep_forces, fastsim_grid, flexibilities
from derail.kernels.kalker import kalker_coefficients
from derail.kernels.layout import METHOD_FASTSIM, METHOD_LINEAR, METHOD_PAPER

from ..naive import fastsim_naive

G = 8.2e10
NU = 0.28
MU = 0.3
N = 1.0e5


def _patch(aob, c=0.005):
    """Semi-axes with sqrt(ab) = c and a/b = aob."""
    return c * math.sqrt(aob), c / math.sqrt(aob)


def _saturation(a, b):
    c11, c22, c23 = kalker_coefficients(a / b, NU)
    return MU * N / (G * a * b * c11), MU * N / (G * a * b * c22), MU * N / (
        G * (a * b) ** 1.5 * c23)


@pytest.mark.parametrize("method", [METHOD_FASTSIM, METHOD_PAPER])
@pytest.mark.parametrize("aob", [0.2, 0.5, 1.0, 2.0, 5.0])
def test_linear_theory_limit(method, aob):
    """At creepages 1e-4 of saturation the forces equal Kalker's linear theory within 0.5 %."""
    a, b = _patch(aob)
    xs, es, ps = _saturation(a, b)
    c11, c22, c23 = kalker_coefficients(aob, NU)
    for xi, eta, phi in ((1e-4 * xs, 0, 0), (0, 1e-4 * es, 0), (0, 0, 1e-4 * ps)):
        tx, ty, _, adh = creep_forces(method, a, b, N, MU, G, NU, xi, eta, phi, 10, 10)
        tx_lin = -G * a * b * c11 * xi
        ty_lin = -G * a * b * c22 * eta - G * (a * b) ** 1.5 * c23 * phi
        if xi:
            assert tx == pytest.approx(tx_lin, rel=5e-3)
        else:
            assert ty == pytest.approx(ty_lin, rel=5e-3)
        assert adh == 1.0


@pytest.mark.parametrize("method", ["fastsim", "paper"])
def test_saturation_reaches_mu_n(method):
    a, b = _patch(1.5)
    for xi, eta in ((1.0, 0.0), (0.0, -1.0), (0.6, 0.8)):
        r = creep_force(a, b, N, MU, xi=xi, eta=eta, method=method)
        assert math.hypot(r.Fx, r.Fy) == pytest.approx(MU * N, rel=1e-9)
        assert r.adhesion_fraction == 0.0
        # the force opposes the creepage
        assert r.Fx * xi <= 0 and r.Fy * eta <= 0


def test_pure_spin_full_slip_moment():
    """Very large spin on a circle: FASTSIM's slip field turns about the centre, so the spin
    moment tends to the full-slip value of a Hertzian pressure, (8/15) mu N a, and the net force
    to zero (first order in the grid)."""
    a = 0.005
    r = creep_force(a, a, N, MU, phi=1e5, grid=40)
    assert -r.Mz == pytest.approx(8.0 / 15.0 * MU * N * a, rel=5e-3)
    assert abs(r.Fy) < 0.04 * MU * N


@pytest.mark.parametrize("method", ["fastsim", "paper", "linear"])
def test_mirror_symmetry(method):
    """Mirroring y maps (xi, eta, phi) to (xi, -eta, -phi) and (Tx, Ty, Mz) to (Tx, -Ty, -Mz)."""
    a, b = _patch(0.7)
    r = creep_force(a, b, N, MU, xi=2e-4, eta=5e-4, phi=0.4, method=method)
    m = creep_force(a, b, N, MU, xi=2e-4, eta=-5e-4, phi=-0.4, method=method)
    assert m.Fx == pytest.approx(r.Fx, rel=1e-12)
    assert m.Fy == pytest.approx(-r.Fy, rel=1e-12)
    assert m.Mz == pytest.approx(-r.Mz, rel=1e-12)
    z = creep_force(a, b, N, MU, method=method)
    assert (z.Fx, z.Fy, z.Mz) == (0.0, 0.0, 0.0)


def test_grid_convergence():
    """Against a 320 x 320 grid the error falls as the grid is refined (first order for FASTSIM
    with spin, as known for Kalker's algorithm), and is below 2 % of mu N at 40 x 40."""
    a, b = _patch(1.0)
    xs, es, ps = _saturation(a, b)
    cases = [(xs, 0, 0), (0, 0, ps), (0.5 * xs, 0.5 * es, 0.5 * ps), (0, 2 * es, 2 * ps)]
    for method in (METHOD_FASTSIM, METHOD_PAPER):
        errs = []
        for n in (10, 20, 40):
            e = 0.0
            for xi, eta, phi in cases:
                ref = creep_forces(method, a, b, N, MU, G, NU, xi, eta, phi, 320, 320)
                got = creep_forces(method, a, b, N, MU, G, NU, xi, eta, phi, n, n)
                e = max(e, abs(got[0] - ref[0]) / (MU * N), abs(got[1] - ref[1]) / (MU * N))
            errs.append(e)
        assert errs[0] > errs[1] > errs[2], errs
        assert errs[2] < 0.02


# strips are marched in blocks: one block of 8 lanes for at most 8 strips (1, 6 and 8 here), one
# of 12 for 9 to 12 (9, 10, 12), several blocks of 12 past that, the last partly empty (13, 25)
@pytest.mark.parametrize("ny", [1, 6, 8, 9, 10, 12, 13, 25])
@pytest.mark.parametrize("marching", [True, False])
def test_kernel_equals_naive_reference(marching, ny):
    a, b = _patch(2.0)
    c11, c22, c23 = kalker_coefficients(a / b, NU)
    l1, l2, l3 = flexibilities(a, b, G, c11, c22, c23)
    args = (a, b, N, MU, l1, l2, l3, 3e-4, -4e-4, 0.7, 9, ny)
    got = fastsim_grid(*args, marching)[:3]
    ref = fastsim_naive(*args, marching=marching)
    np.testing.assert_allclose(got, ref, rtol=1e-6)


@pytest.mark.parametrize("ny", [6, 10, 25])
def test_a_reused_work_array_gives_the_same_bits(ny):
    """The run loop hands every patch one array to work in, left as the last patch wrote it:
    nothing of it may leak into the next. Filled with NaN (any value read before it is
    written would spread), too short (the kernel then allocates its own), and the size the
    run loop gives, the result must be bitwise that of a fresh array."""
    a, b = _patch(2.0)
    c11, c22, c23 = kalker_coefficients(a / b, NU)
    l1, l2, l3 = flexibilities(a, b, G, c11, c22, c23)
    args = (a, b, N, MU, l1, l2, l3, 3e-4, -4e-4, 0.7, 9, ny, True)
    fresh = fastsim_grid(*args)
    for scratch in (np.full(GRID_SCRATCH, np.nan), np.full(3, np.nan)):
        assert fastsim_grid(*args, scratch) == fresh
    assert creep_forces(METHOD_FASTSIM, a, b, N, MU, G, NU, 3e-4, -4e-4, 0.7, 9, ny,
                        np.full(GRID_SCRATCH, np.nan)) == creep_forces(
        METHOD_FASTSIM, a, b, N, MU, G, NU, 3e-4, -4e-4, 0.7, 9, ny)


def test_linear_method_is_kalker_linear_theory():
    a, b = _patch(3.0)
    c11, c22, c23 = kalker_coefficients(3.0, NU)
    tx, ty, _, _ = creep_forces(METHOD_LINEAR, a, b, N, MU, G, NU, 1e-3, 2e-3, 0.5, 10, 10)
    assert tx == pytest.approx(-G * a * b * c11 * 1e-3)
    assert ty == pytest.approx(-G * a * b * c22 * 2e-3 - G * (a * b) ** 1.5 * c23 * 0.5)


def test_fastsim_vs_contact_fastsim_example(reference_data):
    """CONTACT's example (8 x 4 mm, 82 kN, eta and spin). Our FASTSIM with blended
    flexibilities (CONTACT's method, Vollebregt & Voltr 2023) lands within 1 % of CONTACT's
    FASTSIM on its fine 220 x 220 grid; the classic three-flexibility FASTSIM lies within 3 %
    of it and 4-9 % above the exact theory (its known overestimate under strong spin), and the
    blending brings it closer to the exact theory."""
    ref = json.loads((reference_data / "contact_fastsim_example.json").read_text())
    i = ref["inputs"]
    res = ref["results_Fy_over_mu_Fn"]

    def ratio(method):
        r = creep_force(i["a_mm"] * 1e-3, i["b_mm"] * 1e-3, i["normal_force_N"], i["mu"],
                        xi=i["xi"], eta=i["eta"], phi=i["phi_per_m"], shear_modulus=i["G_Pa"],
                        poisson=i["nu"], grid=220, method=method)
        return r.Fy / (i["mu"] * i["normal_force_N"])

    blended, classic = ratio("fastsim"), ratio("fastsim-classic")
    assert blended < 0  # same sign convention as CONTACT (force on the wheel)
    assert blended == pytest.approx(res["fastsim_parabolic_bound_220x220"], rel=0.01)
    assert classic == pytest.approx(res["fastsim_parabolic_bound_220x220"], rel=0.03)
    assert 0.04 < classic / res["exact_theory_44x44"] - 1 < 0.09
    exact = res["exact_theory_44x44"]
    assert abs(blended - exact) < abs(classic - exact)


# The 70 deg flange contact of the audit (MODEL section 8): the flank of the Shinkansen wheel
# on JIS 60 at N = 51 kN (the tables' Hertz patch there: a = 12.20 mm, b = 0.668 mm,
# a/b = 18.3), spin -sin(70 deg) / r = -2.133 1/m, xi = -0.025, eta = 4e-4, mu = 0.25.
# Kalker's exact theory (CONTACT) gives Fy = +0.024 mu N, CONTACT's FASTSIM +0.028.
FLANGE = dict(a=0.012204070364817812, b=0.0006683586336212653, normal_force=51e3, mu=0.25,
              xi=-0.025, eta=4e-4, phi=-2.133455975919514)
FLANGE_EXACT = 0.024


def _flange_fy(**kw):
    f = dict(FLANGE)
    r = creep_force(f.pop("a"), f.pop("b"), f.pop("normal_force"), f.pop("mu"), **f, **kw)
    return r.Fy / (FLANGE["mu"] * FLANGE["normal_force"])


def test_flange_contact_within_002_mu_n_of_exact_theory():
    """The vehicle's default creep model (FASTSIM, blended flexibilities, the elongated-patch
    grid) is within 0.02 mu N of Kalker's exact theory on the flange; the classic FASTSIM on a
    square 10 x 10 grid is not (+0.128 in the audit), nor is the paper's variant (+0.51)."""
    assert _flange_fy() == pytest.approx(FLANGE_EXACT, abs=0.02)
    assert abs(_flange_fy(method="fastsim-classic", grid=10) - FLANGE_EXACT) > 0.05
    assert abs(_flange_fy(method="paper") - FLANGE_EXACT) > 0.3


def test_elongated_grid_rule():
    """The rule lengthens only the long axis, to elements at most twice as long as wide, and
    leaves round patches on the base grid."""
    from derail.kernels.fastsim import patch_grid
    from derail.kernels.layout import GRID_ELONGATED, GRID_FIXED

    assert patch_grid(0.005, 0.005, 10, 10, GRID_ELONGATED) == (10, 10)
    assert patch_grid(0.012, 0.0006, 10, 10, GRID_ELONGATED) == (100, 10)
    assert patch_grid(0.0006, 0.012, 10, 10, GRID_ELONGATED) == (10, 100)
    assert patch_grid(0.012, 0.0006, 10, 10, GRID_FIXED) == (10, 10)
    # the vehicle's default: 6 strips across a slender patch, elements at most 2 : 1
    nx, ny = patch_grid(0.012, 0.0006, 10, 10, GRID_ELONGATED, 6)
    assert ny == 6 and (0.024 / nx) / (0.0012 / ny) <= 2.0 and nx <= 61
    assert patch_grid(0.0006, 0.012, 10, 10, GRID_ELONGATED, 6) == (ny, nx)
    assert patch_grid(0.005, 0.004, 10, 10, GRID_ELONGATED, 6) == (10, 10)


def test_blending_keeps_the_linear_limit():
    """At small creepage the blended flexibilities are Kalker's own: linear theory holds."""
    a, b = _patch(3.0)
    c11, c22, c23 = kalker_coefficients(3.0, NU)
    r = creep_force(a, b, N, MU, xi=1e-7, shear_modulus=G, poisson=NU)
    assert r.Fx == pytest.approx(-G * a * b * c11 * 1e-7, rel=1e-3)
