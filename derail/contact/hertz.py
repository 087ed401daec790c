"""Hertz's solution for an elliptic contact patch (MODEL section 6).

Inputs are the curvature sums of the gap h(x, y) = A x^2 + B y^2 between the undeformed
surfaces, with x the rolling direction:

    A = (1/2) (cos(gamma) / R)          wheel rolling radius R seen in the plane tilted by gamma
    B = (1/2) (k_wheel + k_rail)        transverse profile curvatures [1/m], convex positive

and the contact modulus E* from 1/E* = 2 (1 - nu^2) / E (two bodies of the same steel). For
A <= B the major semi-axis lies along x. With e^2 = 1 - (minor/major)^2 and the complete elliptic
integrals K(e), E(e) (scipy, modulus m = e^2) [Johnson, Contact Mechanics, 1985, eq. 4.39]:

    B/A = ((major/minor)^2 E - K) / (K - E)
    major^3 = 3 N (K - E) / (2 pi A E* e^2),     approach delta = 3 N K / (2 pi major E*)

Semi-axes scale as N^(1/3) and the approach as N^(2/3), so tables store the shape factors
``a = ka N^(1/3)``, ``b = kb N^(1/3)``, ``delta = kd N^(2/3)``; the contact stiffness is
dN/d(delta) = 1.5 N / delta.

Near-conformal contact (the flange root on the gauge corner) can make B tiny or negative. The
guard clamps B to at least ``MIN_B_OVER_A * A`` (a/b >= about 0.05, inside the range of Kalker's
asymptotes) and reports which entries were clamped.
"""

from __future__ import annotations

import numpy as np

from derail.contact.materials import STEEL
from derail.errors import InputError

#: floor of B/A used by the near-conformal guard; gives a/b = 0.05 at the floor
MIN_B_OVER_A = 0.0079


def contact_modulus(youngs_modulus: float, poisson: float) -> float:
    """E* [Pa] for two bodies of the same material: E / (2 (1 - nu^2))."""
    return youngs_modulus / (2.0 * (1.0 - poisson * poisson))


def _ratio_of_m(m):
    from scipy.special import ellipe, ellipk  # imported when a table is computed

    k = ellipk(m)
    e = ellipe(m)
    return (e / (1.0 - m) - k) / (k - e)


def _solve_m(rho):
    """Vectorised bisection for m = e^2 in (0, 1) with _ratio_of_m(m) = rho >= 1."""
    # work in log(1 - m) so that very slender ellipses resolve too
    tlo = np.full_like(rho, -40.0)  # log(1 - m) at the slender end
    thi = np.zeros_like(rho)
    for _ in range(80):
        tm = 0.5 * (tlo + thi)
        m = 1.0 - np.exp(tm)
        r = _ratio_of_m(np.clip(m, 1e-14, 1.0 - 1e-17))
        big = r > rho
        tlo = np.where(big, tm, tlo)
        thi = np.where(big, thi, tm)
    return 1.0 - np.exp(0.5 * (tlo + thi))


def shape_factors(A, B, e_star):
    """Hertz shape factors for curvature sums A (rolling) and B (lateral) [1/m].

    Returns ``(ka, kb, kd, clamped)``: a = ka N^(1/3), b = kb N^(1/3), delta = kd N^(2/3) in SI
    units, and a boolean array telling where the near-conformal guard raised B.
    """
    A = np.atleast_1d(np.asarray(A, dtype=float))
    B = np.atleast_1d(np.asarray(B, dtype=float))
    if np.any(~np.isfinite(A)) or np.any(A <= 0.0):
        raise InputError("Hertz: the rolling-direction curvature sum A must be finite and > 0")
    if not e_star > 0.0:
        raise InputError(f"Hertz: contact modulus must be > 0 Pa, got {e_star!r}")
    bad_b = ~np.isfinite(B)
    clamped = bad_b | (B < MIN_B_OVER_A * A)
    B = np.where(clamped, MIN_B_OVER_A * A, B)
    swap = B < A  # major axis along y
    small = np.minimum(A, B)
    large = np.maximum(A, B)
    rho = large / small
    sphere = rho < 1.0 + 1e-9
    m = np.where(sphere, 0.0, _solve_m(np.where(sphere, 2.0, rho)))
    from scipy.special import ellipe, ellipk

    k = ellipk(m)
    e = ellipe(m)
    # (K - E) / m -> pi/4 as m -> 0
    k_minus_e_over_m = np.where(m > 1e-8, (k - e) / np.where(m > 1e-8, m, 1.0),
                                np.pi / 4.0 * (1.0 + 3.0 * m / 8.0))
    major = (3.0 * k_minus_e_over_m / (2.0 * np.pi * small * e_star)) ** (1.0 / 3.0)
    minor = major * np.sqrt(1.0 - m)
    kd = 3.0 * k / (2.0 * np.pi * major * e_star)
    ka = np.where(swap, minor, major)
    kb = np.where(swap, major, minor)
    return ka, kb, kd, clamped


def hertz_patch(normal_force, A, B, youngs_modulus=STEEL.youngs_modulus,
                poisson=STEEL.poisson):
    """Semi-axes a, b [m], approach delta [m] and contact stiffness dN/d(delta) [N/m]."""
    if not normal_force > 0.0:
        raise InputError(f"normal force must be > 0 N, got {normal_force!r}")
    ka, kb, kd, clamped = shape_factors(A, B, contact_modulus(youngs_modulus, poisson))
    c = normal_force ** (1.0 / 3.0)
    a = ka * c
    b = kb * c
    delta = kd * c * c
    stiffness = 1.5 * normal_force / delta
    return a, b, delta, stiffness, clamped
