"""The creep table (kernels/creep_table.py) against the grid summation it tabulates, Kalker's
linear theory, full sliding, its symmetries and Kalker's exact theory on the flange case."""

import math

import numpy as np
import pytest

from derail.kernels import creep_table as ct
from derail.kernels.fastsim import creep_forces, fastsim_grid, patch_grid
from derail.kernels.kalker import kalker_coefficients
from derail.kernels.layout import GRID_ELONGATED, METHOD_CLASSIC, METHOD_FASTSIM, METHOD_PAPER

from .test_fastsim import FLANGE, FLANGE_EXACT

G, NU, MU = 8.2e10, 0.28, 0.25
#: the vehicle's grid: 10 x 10, 6 strips across a slender patch
GRID = (10, 10, GRID_ELONGATED, 6)
#: the a/b ranges of the default profiles' branches (tread near 0.8, flange 3.4-26.6), widened
TREAD, FLANGE_R = (0.6, 1.3), (3.0, 28.0)
RES = (97, 25, 65)


def _table(marching=True):
    n1, n2, n3 = RES
    nr = (3, 6)
    tab = np.zeros(ct.table_size(n1, n2, n3, *nr))
    for br, (lo, hi) in enumerate((TREAD, FLANGE_R)):
        ct.build_branch(tab, br, n1, n2, n3, nr[br], lo, hi, *GRID, marching)
    return tab


@pytest.fixture(scope="module")
def tab():
    return _table()


def _grid(method, a, b, n, xi, eta, phi):
    gx, gy = patch_grid(a, b, *GRID)
    return creep_forces(method, a, b, n, MU, G, NU, xi, eta, phi, gx, gy)[:2]


def test_the_table_holds_the_grid_summation_at_its_nodes(tab):
    """At a node the look-up is the grid summation there (the interpolation weights are 0 and
    1): the table is built from the kernel it stands in for."""
    n1, n2, n3 = RES
    for br, r in ((0, TREAD[0]), (1, FLANGE_R[0])):
        a, b = r, 1.0
        gx, gy = patch_grid(a, b, *GRID)
        for i1, i2, i3 in ((16, 0, 32), (40, 12, 10), (8, 24, 50), (64, 3, 33)):
            a1, a2, a3 = ct._node_creepages(ct.node_magnitude(i1, n1),
                                            0.5 * math.pi * i2 / (n2 - 1),
                                            -0.5 * math.pi + math.pi * i3 / (n3 - 1))
            want = fastsim_grid(a, b, 1.0, 1.0, 1.0, 1.0, 1.0, a1 / (a * a * b),
                                a2 / (a * a * b), a3 / (a * a * a * b), gx, gy, True)[:2]
            got = ct.lookup(tab, br, *ct.ratio_cell(tab, br, r), a1, a2, a3)
            assert got == pytest.approx(want, abs=1e-9)


def test_mirrored_states_get_mirrored_forces_to_the_last_bit(tab):
    """Mirroring y (eta, phi -> -eta, -phi) keeps Tx and reverses Ty; reversing every creepage
    reverses both: a left and a right wheel in mirrored states are treated alike."""
    a, b, n = 0.0122, 0.00067, 51e3
    for xi, eta, phi in ((-0.0025, 4e-4, -2.13), (3e-4, -1e-3, 0.6), (1e-5, 2e-4, 0.0)):
        tx, ty = ct.table_creep_forces(tab, 1, METHOD_FASTSIM, a, b, n, MU, G, NU, xi, eta,
                                       phi)
        mx, my = ct.table_creep_forces(tab, 1, METHOD_FASTSIM, a, b, n, MU, G, NU, xi, -eta,
                                       -phi)
        rx, ry = ct.table_creep_forces(tab, 1, METHOD_FASTSIM, a, b, n, MU, G, NU, -xi, -eta,
                                       -phi)
        assert (mx, my) == (tx, -ty)
        assert (rx, ry) == (-tx, -ty)


@pytest.mark.parametrize("aob", [0.8, 1.2])
def test_the_linear_limit_is_kalkers(tab, aob):
    """At creepages 1e-4 of saturation: Tx = -G a b C11 xi and Ty = -G a b C22 eta (Kalker's
    linear theory) within 1 %."""
    c = 0.005
    a, b = c * math.sqrt(aob), c / math.sqrt(aob)
    c11, c22, _ = kalker_coefficients(aob, NU)
    n = 1e5
    xs = MU * n / (G * a * b * c11)
    es = MU * n / (G * a * b * c22)
    tx, _ = ct.table_creep_forces(tab, 0, METHOD_FASTSIM, a, b, n, MU, G, NU, 1e-4 * xs, 0.0,
                                  0.0)
    _, ty = ct.table_creep_forces(tab, 0, METHOD_FASTSIM, a, b, n, MU, G, NU, 0.0, 1e-4 * es,
                                  0.0)
    assert tx == pytest.approx(-G * a * b * c11 * 1e-4 * xs, rel=0.01)
    assert ty == pytest.approx(-G * a * b * c22 * 1e-4 * es, rel=0.01)


def test_full_sliding_gives_mu_n_against_the_creepage(tab):
    """Far past saturation |T| = mu N, along the creepage (Coulomb)."""
    a, b, n = 0.0055, 0.0068, 6e4
    for xi, eta in ((0.5, 0.0), (0.0, -0.5), (0.3, 0.4)):
        tx, ty = ct.table_creep_forces(tab, 0, METHOD_FASTSIM, a, b, n, MU, G, NU, xi, eta, 0.0)
        assert math.hypot(tx, ty) == pytest.approx(MU * n, rel=2e-3)
        assert math.atan2(-ty, -tx) == pytest.approx(math.atan2(eta, xi), abs=0.02)


def random_states(rng, lo, hi, k):
    """k patches (a, b, N, xi, eta, phi): a/b log-uniform over [lo, hi], N 3-200 kN on a Hertz
    patch (sqrt(ab) = 1.1e-4 N^(1/3) m), |xi| and |eta| 1e-5 to 3 %, |phi| 0.01-5 1/m, each
    of either sign (benchmarks/bench_creep_table.py draws the same)."""
    for _ in range(k):
        r = math.exp(rng.uniform(math.log(lo), math.log(hi)))
        n = 10 ** rng.uniform(3.5, 5.3)
        c = 1.1e-4 * n ** (1.0 / 3.0)
        xi, eta = (rng.choice((-1, 1)) * 10 ** rng.uniform(-5, -1.5) for _ in range(2))
        phi = rng.choice((-1, 1)) * 10 ** rng.uniform(-2, 0.7)
        yield c * math.sqrt(r), c / math.sqrt(r), n, xi, eta, phi


@pytest.mark.parametrize("method", [METHOD_FASTSIM, METHOD_CLASSIC])
def test_within_two_percent_of_mu_n_of_the_grid_summation(tab, method):
    """Over 3,000 random states of each branch (loads 3-200 kN, creepages 1e-5 to 3 %, spin
    0.01-5 1/m, both signs, a/b over the branch's range), the table is within 0.02 mu N of
    the grid summation it stands in for (the issue's bound; 0.016 measured)."""
    rng = np.random.default_rng(7)
    worst = 0.0
    for br, (lo, hi) in enumerate((TREAD, FLANGE_R)):
        for a, b, n, xi, eta, phi in random_states(rng, lo, hi, 3000):
            want = _grid(method, a, b, n, xi, eta, phi)
            got = ct.table_creep_forces(tab, br, method, a, b, n, MU, G, NU, xi, eta, phi)
            worst = max(worst, abs(got[0] - want[0]) / (MU * n),
                        abs(got[1] - want[1]) / (MU * n))
    assert worst < 0.02


def test_the_flange_case_is_within_002_mu_n_of_exact_theory(tab):
    """The audit's 70 deg flange contact (a/b = 18.3, strong spin): the table, as the grid
    summation, within 0.02 mu N of Kalker's exact theory (CONTACT: Fy = +0.024 mu N)."""
    f = FLANGE
    _, ty = ct.table_creep_forces(tab, 1, METHOD_FASTSIM, f["a"], f["b"], f["normal_force"],
                                  f["mu"], G, NU, f["xi"], f["eta"], f["phi"])
    assert ty / (f["mu"] * f["normal_force"]) == pytest.approx(FLANGE_EXACT, abs=0.02)


def test_the_paper_variant_is_tabulated_unmarched():
    """A table built for the paper's element-wise closed form (marching False) holds that
    method, not FASTSIM's march: at a partly saturated state it matches the paper's grid
    summation and differs from FASTSIM's."""
    paper = _table(marching=False)
    a, b, n, xi, eta, phi = 0.0055, 0.0068, 6e4, 8e-4, 3e-4, 2.0
    want = _grid(METHOD_PAPER, a, b, n, xi, eta, phi)
    got = ct.table_creep_forces(paper, 0, METHOD_PAPER, a, b, n, MU, G, NU, xi, eta, phi)
    fastsim = _grid(METHOD_CLASSIC, a, b, n, xi, eta, phi)
    assert got[1] == pytest.approx(want[1], abs=0.01 * MU * n)
    assert abs(want[1] - fastsim[1]) > 0.2 * MU * n


def test_no_load_no_force(tab):
    """A patch without load, or without friction, carries nothing (as the grid summation)."""
    assert ct.table_creep_forces(tab, 0, METHOD_FASTSIM, 0.005, 0.006, 0.0, MU, G, NU, 1e-3,
                                 0.0, 0.0) == (0.0, 0.0)
    assert ct.table_creep_forces(tab, 0, METHOD_FASTSIM, 0.005, 0.006, 1e4, 0.0, G, NU, 1e-3,
                                 0.0, 0.0) == (0.0, 0.0)
