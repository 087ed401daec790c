"""Creep forces on one patch (derail.contact.creep) against Kalker's linear theory at small
creepage and Coulomb's bound at large, with the signs of the creepages."""

import math

import pytest

from derail.contact.creep import creep_force
from derail.contact.materials import STEEL
from derail.errors import InputError
from derail.kernels.kalker import kalker_coefficients

A, B, N, MU = 0.006, 0.004, 1e5, 0.3


def test_small_creepage_is_kalkers_linear_theory():
    """F_x = -G a b C11 xi, F_y = -G a b C22 eta (Kalker's linear theory, c^2 = a b)."""
    c11, c22, _ = kalker_coefficients(A / B, STEEL.poisson)[:3]
    g = STEEL.shear_modulus
    xi = eta = 1e-5
    fx = creep_force(A, B, N, MU, xi=xi).Fx
    fy = creep_force(A, B, N, MU, eta=eta).Fy
    assert fx == pytest.approx(-g * A * B * c11 * xi, rel=0.03)
    assert fy == pytest.approx(-g * A * B * c22 * eta, rel=0.03)


def test_forces_change_sign_with_the_creepage_and_saturate_at_mu_n():
    assert creep_force(A, B, N, MU, xi=1e-3).Fx == pytest.approx(
        -creep_force(A, B, N, MU, xi=-1e-3).Fx, rel=1e-9)
    full = creep_force(A, B, N, MU, xi=0.05, eta=0.05)
    assert math.hypot(full.Fx, full.Fy) == pytest.approx(MU * N, rel=0.02)
    assert full.adhesion_fraction < 0.05


def test_a_patch_out_of_range_is_refused_naming_it():
    with pytest.raises(InputError, match="semi-axis a must be between"):
        creep_force(6.0, B, N, MU)
