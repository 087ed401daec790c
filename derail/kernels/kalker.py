"""Kalker's creepage coefficients C11, C22, C23 of the linear theory of rolling contact.

Source: J.J. Kalker, *Three-dimensional elastic bodies in rolling contact*, Kluwer 1990,
Table E3 (values typed from the copy in ``tests/reference/kalker_creep_coefficients_
C11_C22_C23.csv``, itself transcribed from CONTACT ``src/m_hertz.f90``), and the asymptotes of
Kalker's Appendix E for a very slender ellipse (g = min(a/b, b/a) < 0.1).

Interpolation (MODEL section 8): linear in g inside each half of the table, then a parabola
through 1/C at nu = 0, 0.25, 0.5 evaluated at the actual nu. ``a`` is the semi-axis in the
rolling direction, ``b`` the lateral one. C23 is the spin-lateral coefficient (C23 = -C32).
"""

import math

import numpy as np

from ._jit import kernel

#: g = 0.1, 0.2, ..., 1.0 ; columns nu = 0, 0.25, 0.5
#: a <= b (g = a/b)
C11_A_LE_B = np.array([
    [2.51, 3.31, 4.85], [2.59, 3.37, 4.81], [2.68, 3.44, 4.80], [2.78, 3.53, 4.82],
    [2.88, 3.62, 4.83], [2.98, 3.72, 4.91], [3.09, 3.81, 4.97], [3.19, 3.91, 5.05],
    [3.29, 4.01, 5.12], [3.40, 4.12, 5.20]])
C22_A_LE_B = np.array([
    [2.51, 2.52, 2.53], [2.59, 2.63, 2.66], [2.68, 2.75, 2.81], [2.78, 2.88, 2.98],
    [2.88, 3.01, 3.14], [2.98, 3.14, 3.31], [3.09, 3.28, 3.48], [3.19, 3.41, 3.65],
    [3.29, 3.54, 3.82], [3.40, 3.67, 3.98]])
C23_A_LE_B = np.array([
    [0.334, 0.473, 0.731], [0.483, 0.603, 0.809], [0.607, 0.715, 0.889],
    [0.720, 0.823, 0.977], [0.827, 0.929, 1.07], [0.930, 1.03, 1.18], [1.03, 1.14, 1.29],
    [1.13, 1.25, 1.40], [1.23, 1.36, 1.51], [1.33, 1.47, 1.63]])
#: a > b (g = b/a), same g order 0.1 ... 1.0
C11_A_GT_B = np.array([
    [10.7, 11.7, 12.9], [6.96, 7.78, 8.82], [5.57, 6.34, 7.34], [4.84, 5.57, 6.57],
    [4.37, 5.10, 6.11], [4.06, 4.78, 5.80], [3.82, 4.54, 5.58], [3.65, 4.36, 5.42],
    [3.51, 4.22, 5.30], [3.40, 4.12, 5.20]])
C22_A_GT_B = np.array([
    [10.7, 12.8, 16.0], [6.96, 8.14, 9.79], [5.57, 6.40, 7.51], [4.84, 5.48, 6.31],
    [4.37, 4.90, 5.56], [4.06, 4.50, 5.04], [3.82, 4.21, 4.67], [3.65, 3.99, 4.39],
    [3.51, 3.81, 4.16], [3.40, 3.67, 3.98]])
C23_A_GT_B = np.array([
    [12.2, 14.6, 18.0], [5.72, 6.63, 7.89], [3.79, 4.32, 5.01], [2.88, 3.24, 3.70],
    [2.35, 2.62, 2.96], [2.01, 2.23, 2.50], [1.76, 1.95, 2.18], [1.58, 1.75, 1.94],
    [1.44, 1.59, 1.77], [1.33, 1.47, 1.63]])

#: one array for the kernel: [case, coefficient, row, nu]
KALKER_TABLE = np.ascontiguousarray(np.stack([
    np.stack([C11_A_LE_B, C22_A_LE_B, C23_A_LE_B]),
    np.stack([C11_A_GT_B, C22_A_GT_B, C23_A_GT_B]),
]))


@kernel
def _nu_parabola(c0, c1, c2, nu):
    """Parabola through 1/C at nu = 0, 0.25, 0.5 (Lagrange form), returned as C."""
    inv = (8.0 * (nu - 0.25) * (nu - 0.5) / c0
           - 16.0 * nu * (nu - 0.5) / c1
           + 8.0 * nu * (nu - 0.25) / c2)
    return 1.0 / inv


@kernel
def kalker_coefficients(a_over_b, nu):
    """(C11, C22, C23) for the ellipse ratio ``a_over_b`` > 0 and Poisson's ratio 0 <= nu <= 0.5."""
    if a_over_b <= 1.0:
        case = 0
        g = a_over_b
    else:
        case = 1
        g = 1.0 / a_over_b
    if g < 0.1:
        if case == 0:
            # slender ellipse across the rolling direction (a << b), Kalker 1990 App. E
            c11 = math.pi ** 2 / (4.0 * (1.0 - nu))
            c22 = math.pi ** 2 / 4.0
            c23 = (math.pi * math.sqrt(g) / (3.0 * (1.0 - nu))
                   * (1.0 + nu * (math.log(16.0 / g) - 5.0)))
        else:
            # slender ellipse along the rolling direction (a >> b)
            lg = math.log(16.0 / (g * g))
            k = 3.0 - math.log(4.0)
            c11 = 2.0 * math.pi / ((lg - 2.0 * nu) * g) * (1.0 + k / (lg - 2.0 * nu))
            den = (1.0 - nu) * lg + 2.0 * nu
            c22 = 2.0 * math.pi / g * (1.0 + (1.0 - nu) * k / den) / den
            c23 = 2.0 * math.pi / (3.0 * g ** 1.5 * ((1.0 - nu) * lg - 2.0 + 4.0 * nu))
        return c11, c22, c23
    t = (g - 0.1) / 0.1  # 0 at g = 0.1, 9 at g = 1.0
    row = int(t)
    if row > 8:
        row = 8
    w = t - row
    out0 = 0.0
    out1 = 0.0
    out2 = 0.0
    for coef in range(3):
        c0 = (1.0 - w) * KALKER_TABLE[case, coef, row, 0] + w * KALKER_TABLE[case, coef, row + 1, 0]
        c1 = (1.0 - w) * KALKER_TABLE[case, coef, row, 1] + w * KALKER_TABLE[case, coef, row + 1, 1]
        c2 = (1.0 - w) * KALKER_TABLE[case, coef, row, 2] + w * KALKER_TABLE[case, coef, row + 1, 2]
        c = _nu_parabola(c0, c1, c2, nu)
        if coef == 0:
            out0 = c
        elif coef == 1:
            out1 = c
        else:
            out2 = c
    return out0, out1, out2
