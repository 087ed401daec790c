"""Track-side kernels: rail fastening tilt stiffness, rail torsion, guard force, and the
linear interpolation of sampled inputs on uniform grids (MODEL sections 3 and 10).

The rail parameter vector has the slots ``layout.RP_*`` (names ``layout.RAIL_PARAM_NAMES``).
"""

import math

from ._jit import kernel, typed_kernel
from .layout import (
    EXTRAP_HOLD,
    RP_AR,
    RP_B1R,
    RP_B2R,
    RP_C,
    RP_CW,
    RP_EIY,
    RP_H0,
    RP_H2R,
    RP_K1R,
    RP_K2R,
    RP_KY,
    RP_N,
)


@kernel
def anti_tilt(theta, w1, k1r, k2r, b1r, b2r, a_r):
    """Anti-tilt coefficient k_f [N m/(rad m)] of the fastening at tilt theta [rad] under the
    rail-seat load w1 [N] (Eq. 14 while the pad is fully in contact, Eq. 15-16 once it lifts).

    Pad: width b1r, stiffness k1r [N/m] spread evenly over its width; clips at +-b2r/2 with
    stiffness k2r [N/m] each. The pad lifts at theta1 = 2 w1 / (b1r k1r) (Eq. 16b). Past it the
    contact width x follows from the vertical balance of pad, load and the far clip (Eq. 16a,
    restored: x = (b1r/k1r) (-k2r + sqrt(k2r^2 + (b1r+b2r)/b1r k1r k2r + 2 k1r w1/(b1r theta))))
    and k_f is the secant moment about the rail centre over theta, per fastening spacing a_r.
    """
    th = abs(theta)
    theta1 = 2.0 * w1 / (b1r * k1r) if w1 > 0.0 else 0.0
    if th <= theta1 or th == 0.0:
        return (k1r * b1r * b1r / 12.0 + k2r * b2r * b2r / 2.0) / a_r
    x = (b1r / k1r) * (-k2r + math.sqrt(k2r * k2r + (b1r + b2r) / b1r * k1r * k2r
                                        + 2.0 * k1r * max(w1, 0.0) / (b1r * th)))
    if x > b1r:
        x = b1r
    return ((k1r * x * x / (2.0 * b1r)) * (b1r / 2.0 - x / 3.0)
            + (k2r * b2r / 2.0) * ((b1r + b2r) / 2.0 - x)) / a_r


@kernel
def torsional_compliance(k_f, a_r, n, c_t, c_w, h0, h2r, k_y, ei_y):
    """Hoshino's torsional compliance d [rad/(N m)] of the rail about its shear centre (Eq. 12).

    Eq. 12 as printed adds N and N m inside the denominator's braces; we drop the factor alpha
    of its first term, the smallest change that makes it homogeneous (docs/track.md).
    """
    alpha = math.sqrt(c_t / c_w)
    beta_y = (k_y / (4.0 * ei_y)) ** 0.25
    akf = a_r * k_f
    num = (akf * n * (a_r * alpha - 1.0) * (1.0 + a_r * beta_y * h2r / (2.0 * h0))
           + (1.0 + h2r / h0) * alpha * c_t)
    den = akf * (akf * n * (a_r * alpha - 1.0) + (1.0 + 2.0 * n) * alpha * c_t)
    return num / den


@kernel
def lateral_rail_stiffness(d, h0, k_y, ei_y):
    """k_ry [N/m] = 1 / (d h0^2 + beta_y / (2 K_y)) (Eq. 11)."""
    beta_y = (k_y / (4.0 * ei_y)) ** 0.25
    return 1.0 / (d * h0 * h0 + beta_y / (2.0 * k_y))


@kernel
def rail_tilt(torque, w1, p):
    """Rail tilt theta [rad] under a torque [N m] about the shear centre, with the fastening's
    pad lifting (fixed point theta = d(k_f(theta)) torque), and the compliance d used."""
    theta = 0.0
    d = 0.0
    for _ in range(50):
        kf = anti_tilt(theta, w1, p[RP_K1R], p[RP_K2R], p[RP_B1R], p[RP_B2R], p[RP_AR])
        d = torsional_compliance(kf, p[RP_AR], p[RP_N], p[RP_C], p[RP_CW], p[RP_H0],
                                 p[RP_H2R], p[RP_KY], p[RP_EIY])
        new = d * torque
        if abs(new - theta) <= 1e-12 + 1e-9 * abs(new):
            theta = new
            break
        theta = 0.5 * (theta + new)  # damped: k_f falls with theta
    return theta, d


@kernel
def guard_force(y_out, ydot_out, gap, stiffness, damping):
    """Anti-derailment guard force Q_G [N] on the back of wheel i's flange (Eq. 19), in the
    wheel's outward sense. ``y_out`` is the wheel's outward displacement relative to the track;
    the guard is touched once the wheel has moved inward by more than ``gap``. Zero inside the
    gap; never pulls."""
    pen = -y_out - gap
    if pen <= 0.0:
        return 0.0
    f = stiffness * pen - damping * ydot_out
    return f if f > 0.0 else 0.0


@typed_kernel("float64(float64[:, ::1], int64, float64, float64, float64, int64)")
def sample_uniform(table, row, x0, dx, x, extrap):
    """Linear interpolation of ``table[row]`` sampled at x0 + k dx. Outside the samples:
    ``EXTRAP_ZERO`` gives 0, ``EXTRAP_HOLD`` the nearest end value."""
    n = table.shape[1]
    t = (x - x0) / dx
    if not (t >= 0.0):
        return table[row, 0] if extrap == EXTRAP_HOLD else 0.0
    if t >= n - 1:
        if t == n - 1 or extrap == EXTRAP_HOLD:
            return table[row, n - 1]
        return 0.0
    i = int(t)
    w = t - i
    return (1.0 - w) * table[row, i] + w * table[row, i + 1]
