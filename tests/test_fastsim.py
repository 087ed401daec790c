"""Kalker's simplified theory: linear-theory limit, saturation, symmetry, convergence, CONTACT."""

import json
import math

import numpy as np
import pytest

from derail.creep import creep_force
from derail.kernels.fastsim import creep_forces, fastsim_grid, flexibilities
from derail.kernels.kalker import kalker_coefficients
from derail.kernels.layout import METHOD_FASTSIM, METHOD_LINEAR, METHOD_PAPER

from .naive import fastsim_naive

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


@pytest.mark.parametrize("marching", [True, False])
def test_kernel_equals_naive_reference(marching):
    a, b = _patch(2.0)
    c11, c22, c23 = kalker_coefficients(a / b, NU)
    l1, l2, l3 = flexibilities(a, b, G, c11, c22, c23)
    args = (a, b, N, MU, l1, l2, l3, 3e-4, -4e-4, 0.7, 9, 7)
    got = fastsim_grid(*args, marching)[:3]
    ref = fastsim_naive(*args, marching=marching)
    np.testing.assert_allclose(got, ref, rtol=1e-6)


def test_linear_method_is_kalker_linear_theory():
    a, b = _patch(3.0)
    c11, c22, c23 = kalker_coefficients(3.0, NU)
    tx, ty, _, _ = creep_forces(METHOD_LINEAR, a, b, N, MU, G, NU, 1e-3, 2e-3, 0.5, 10, 10)
    assert tx == pytest.approx(-G * a * b * c11 * 1e-3)
    assert ty == pytest.approx(-G * a * b * c22 * 2e-3 - G * (a * b) ** 1.5 * c23 * 0.5)


def test_fastsim_vs_contact_fastsim_example(reference_data):
    """CONTACT's example (8 x 4 mm, 82 kN, eta and spin). Our classic FASTSIM lands within 3 %
    of CONTACT's FASTSIM on its fine 220 x 220 grid, and 6-8 % above the exact theory: the
    known overestimate of three-flexibility FASTSIM under strong spin (CONTACT blends its
    flexibilities toward one at large creepage, Vollebregt & Voltr 2023, which lowers it)."""
    ref = json.loads((reference_data / "contact_fastsim_example.json").read_text())
    i = ref["inputs"]
    res = ref["results_Fy_over_mu_Fn"]
    r = creep_force(i["a_mm"] * 1e-3, i["b_mm"] * 1e-3, i["normal_force_N"], i["mu"],
                    xi=i["xi"], eta=i["eta"], phi=i["phi_per_m"], shear_modulus=i["G_Pa"],
                    poisson=i["nu"], grid=220)
    ratio = r.Fy / (i["mu"] * i["normal_force_N"])
    assert ratio < 0  # same sign convention as CONTACT (force on the wheel)
    assert ratio == pytest.approx(res["fastsim_parabolic_bound_220x220"], rel=0.03)
    assert 0.04 < ratio / res["exact_theory_44x44"] - 1 < 0.09
