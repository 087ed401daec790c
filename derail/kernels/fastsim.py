"""Creep forces on an elliptic contact patch: Kalker's simplified theory (FASTSIM) and relatives.

Frame and signs (MODEL sections 7-8): x along the rolling direction, y lateral in the contact
plane; the patch is the ellipse x^2/a^2 + y^2/b^2 <= 1 with the leading edge at
x0(y) = a sqrt(1 - y^2/b^2). Creepages xi (longitudinal), eta (lateral) [-] and spin phi [1/m]
are those of the wheel relative to the rail divided by the speed; the returned forces act on the
wheel and oppose the creepage: in the small-creepage limit

    Tx = -G a b C11 xi,    Ty = -G a b C22 eta - G (a b)^1.5 C23 phi      (Kalker's linear theory)

and |T| -> mu N at large creepage. Mz is the moment of the tractions about the patch centre,
positive about the contact normal (x to y).

Four methods share one grid (``layout.METHOD_*``):

* ``fastsim``: Kalker's FASTSIM (1982) with the flexibilities blended toward one at large
  creepage (Vollebregt & Voltr 2023, as CONTACT applies it; ``blended_flexibilities``). Each
  strip is marched from its leading edge; the traction grows by the adhesion increment of Eq. 4
  element by element and is clipped to the local traction bound.
* ``fastsim-classic``: the same march with Kalker's three flexibilities unchanged (what the
  paper's authors had); it overestimates the lateral force under strong spin.
* ``paper``: the paper's direct variant (Eq. 4-8): the closed-form adhesion traction of Eq. 4 is
  evaluated in each element and clipped there, without memory along the strip.
* ``linear``: Kalker's linear theory (no saturation). Its Mz is the linear limit of the
  simplified theory (C33 is not in the table we hold).

Grid (this package's discretisation, documented in docs/contact.md): ny strips of equal width
2b/ny; in each, nx elements of equal length 2 x0_j / nx, tractions evaluated at element centres.
The strip half-length x0_j is the root-mean-square of x0(y) over the strip, which makes the
area and the xi/eta terms of the linear limit exact for any grid. The traction bound is
mu p with the parabolic pressure p = c (x0_j^2 - x^2), c chosen so that the discrete pressures
sum to N exactly (so full sliding gives |T| = mu N on any grid).
"""

import math

from ._jit import kernel
from .kalker import kalker_coefficients
from .layout import (
    BO_ADH,
    BO_MZ,
    BO_TX,
    BO_TY,
    BT_A,
    BT_B,
    BT_ETA,
    BT_G,
    BT_MU,
    BT_N,
    BT_NU,
    BT_PHI,
    BT_XI,
    GRID_ELONGATED,
    METHOD_CLASSIC,
    METHOD_FASTSIM,
    METHOD_LINEAR,
)

#: longest grid side of the elongated rule (elements along a strip or strips)
MAX_GRID = 400


@kernel
def flexibilities(a, b, shear_modulus, c11, c22, c23):
    """Kalker's three flexibilities L1, L2, L3 [m/Pa] (Eq. 5)."""
    l1 = 8.0 * a / (3.0 * c11 * shear_modulus)
    l2 = 8.0 * a / (3.0 * c22 * shear_modulus)
    l3 = math.pi * a * math.sqrt(a / b) / (4.0 * c23 * shear_modulus)
    return l1, l2, l3


@kernel
def blended_flexibilities(a, b, normal_force, mu, shear_modulus, c11, c22, c23, l1, l2, l3,
                          xi, eta, phi):
    """Kalker's three flexibilities blended toward a single one as the creepage grows past
    saturation (Vollebregt & Voltr 2023; the method of CONTACT's FASTSIM).

    The single flexibility L_c is the mean of 1/L weighted by the squared creepages (spin taken
    as phi 3 pi a / 32, the lever that makes its adhesion traction comparable):
    L_c = (xi^2 + eta^2 + s^2) / (xi^2 / L1 + eta^2 / L2 + s^2 / L3). The weight grows linearly
    from 0 at zero creepage to 1 at three times the characteristic creepage, the size at which
    linear theory alone would reach mu N (mu N / (c^2 G C11), mu N / (c^2 G C22),
    mu N / (c^3 G C23), c = sqrt(a b)); that size is measured, as CONTACT does, with spin in
    rad/mm. Returns (L1, L2, L3); unchanged at zero creepage, where the linear limit holds."""
    s = phi * 3.0 * math.pi * a / 32.0
    num = xi * xi + eta * eta + s * s
    if num <= 0.0 or mu * normal_force <= 0.0:
        return l1, l2, l3
    l_c = num / (xi * xi / l1 + eta * eta / l2 + s * s / l3)
    c = math.sqrt(a * b)
    lim = mu * normal_force / (c * c * shear_modulus)
    per_mm = 1e-3  # spin and its characteristic size in rad/mm (CONTACT's units)
    x_c = lim / c11
    e_c = lim / c22
    p_c = lim / (c * c23) * per_mm
    p_mm = phi * per_mm
    size = math.sqrt((xi * xi + eta * eta + p_mm * p_mm) / (x_c * x_c + e_c * e_c + p_c * p_c))
    w = size / 3.0
    if w > 1.0:
        w = 1.0
    return (1.0 - w) * l1 + w * l_c, (1.0 - w) * l2 + w * l_c, (1.0 - w) * l3 + w * l_c


@kernel
def patch_grid(a, b, nx, ny, rule, slender=0):
    """(nx, ny) for a patch: as given (GRID_FIXED) or, by GRID_ELONGATED, on a patch more than
    twice as long as wide, ``slender`` elements across its short axis (the base grid's count
    if 0) and the long axis divided so that no element is more than twice as long as it is
    wide: on an elongated patch (the flange: a/b near 18) FASTSIM converges at first order in
    the elements along the long axis (docs/contact.md), and a square base grid leaves them 18
    times too long."""
    if rule != GRID_ELONGATED:
        return nx, ny
    if a > 2.0 * b:
        if slender > 0:
            ny = slender
        nx = max(nx, min(MAX_GRID, int(math.ceil(ny * a / (2.0 * b)))))
    elif b > 2.0 * a:
        if slender > 0:
            nx = slender
        ny = max(ny, min(MAX_GRID, int(math.ceil(nx * b / (2.0 * a)))))
    return nx, ny


@kernel
def strip_half_length(a, b, j, ny):
    """RMS half-length of strip j of ny over the ellipse, and the strip centre y."""
    dy = 2.0 * b / ny
    ylo = -b + j * dy
    yhi = ylo + dy
    mean = 1.0 - (yhi * yhi * yhi - ylo * ylo * ylo) / (3.0 * b * b * dy)
    if mean < 0.0:
        mean = 0.0
    return a * math.sqrt(mean), 0.5 * (ylo + yhi)


@kernel
def _strip_triple(x0a, cxa, x0b, cxb, x0c, cxc, nx, bound, eta_l2, phi_2l3, marching):
    """Three strips (a, b, c) marched side by side, each exactly as alone (half-length x0,
    cx = xi / L1 - phi y / L3). The three recurrences are independent, so the processor overlaps
    their latencies: a saturated element waits on a square root and a division, and one strip
    alone leaves the arithmetic units idle most of the time (FASTSIM on the flange patch ran
    2.5 times faster this way, benchmarks/RESULTS.md). A strip given x0 = 0 costs little and
    sums to zero. Returns, per strip, the sums over its elements of px, py and x py and the
    count of elements in adhesion."""
    dxa = 2.0 * x0a / nx
    qa = x0a * x0a
    pxa = 0.0
    pya = 0.0
    xpa = x0a
    sxa = 0.0
    sya = 0.0
    sxya = 0.0
    na = 0
    dxb = 2.0 * x0b / nx
    qb = x0b * x0b
    pxb = 0.0
    pyb = 0.0
    xpb = x0b
    sxb = 0.0
    syb = 0.0
    sxyb = 0.0
    nb = 0
    dxc = 2.0 * x0c / nx
    qc = x0c * x0c
    pxc = 0.0
    pyc = 0.0
    xpc = x0c
    sxc = 0.0
    syc = 0.0
    sxyc = 0.0
    nc = 0
    for k in range(nx):
        xa = x0a - (k + 0.5) * dxa
        xb = x0b - (k + 0.5) * dxb
        xc = x0c - (k + 0.5) * dxc
        if marching:
            sta = xa - xpa
            pxa += cxa * sta
            pya += sta * (eta_l2 + phi_2l3 * (xa + xpa))
            stb = xb - xpb
            pxb += cxb * stb
            pyb += stb * (eta_l2 + phi_2l3 * (xb + xpb))
            stc = xc - xpc
            pxc += cxc * stc
            pyc += stc * (eta_l2 + phi_2l3 * (xc + xpc))
        else:
            sta = xa - x0a
            pxa = cxa * sta
            pya = sta * (eta_l2 + phi_2l3 * (xa + x0a))
            stb = xb - x0b
            pxb = cxb * stb
            pyb = stb * (eta_l2 + phi_2l3 * (xb + x0b))
            stc = xc - x0c
            pxc = cxc * stc
            pyc = stc * (eta_l2 + phi_2l3 * (xc + x0c))
        ga = bound * (qa - xa * xa)
        p2a = pxa * pxa + pya * pya
        gb = bound * (qb - xb * xb)
        p2b = pxb * pxb + pyb * pyb
        gc = bound * (qc - xc * xc)
        p2c = pxc * pxc + pyc * pyc
        if p2a > ga * ga:
            sa = ga / math.sqrt(p2a)
            pxa *= sa
            pya *= sa
        else:
            na += 1
        if p2b > gb * gb:
            sb = gb / math.sqrt(p2b)
            pxb *= sb
            pyb *= sb
        else:
            nb += 1
        if p2c > gc * gc:
            sc = gc / math.sqrt(p2c)
            pxc *= sc
            pyc *= sc
        else:
            nc += 1
        sxa += pxa
        sya += pya
        sxya += xa * pya
        xpa = xa
        sxb += pxb
        syb += pyb
        sxyb += xb * pyb
        xpb = xb
        sxc += pxc
        syc += pyc
        sxyc += xc * pyc
        xpc = xc
    return ((sxa, sya, sxya, na), (sxb, syb, sxyb, nb), (sxc, syc, sxyc, nc))


@kernel
def fastsim_grid(a, b, normal_force, mu, l1, l2, l3, xi, eta, phi, nx, ny, marching):
    """Tangential forces (Tx, Ty) [N], spin moment Mz [N m] and adhesion area fraction [-].

    ``marching`` True: Kalker's FASTSIM; False: the paper's element-wise clipped closed form.
    Strips are marched three at a time (``_strip_triple``) and summed in their order.
    """
    if normal_force <= 0.0 or a <= 0.0 or b <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    dy = 2.0 * b / ny
    corr = 4.0 / 3.0 + 2.0 / (3.0 * nx * nx)  # sum over a strip of (x0^2 - x_k^2) dx / x0^3
    psum = 0.0
    for j in range(ny):
        x0, _ = strip_half_length(a, b, j, ny)
        psum += x0 * x0 * x0 * corr
    psum *= dy
    if psum <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    bound = mu * normal_force / psum  # traction bound = bound * (x0^2 - x^2)
    eta_l2 = eta / l2
    phi_2l3 = 0.5 * phi / l3
    tx = 0.0
    ty = 0.0
    mz = 0.0
    area = 0.0
    adh = 0.0
    for j in range(0, ny, 3):
        x0a, ya = strip_half_length(a, b, j, ny)
        x0b, yb = strip_half_length(a, b, j + 1, ny) if j + 1 < ny else (0.0, 0.0)
        x0c, yc = strip_half_length(a, b, j + 2, ny) if j + 2 < ny else (0.0, 0.0)
        sums = _strip_triple(x0a, xi / l1 - phi * ya / l3, x0b, xi / l1 - phi * yb / l3,
                             x0c, xi / l1 - phi * yc / l3, nx, bound, eta_l2, phi_2l3, marching)
        for x0, y, (sx, sy, sxy, nadh) in ((x0a, ya, sums[0]), (x0b, yb, sums[1]),
                                           (x0c, yc, sums[2])):
            if x0 > 0.0:
                da = 2.0 * x0 / nx * dy
                tx += sx * da
                ty += sy * da
                mz += (sxy - y * sx) * da
                area += nx * da
                adh += nadh * da
    return tx, ty, mz, adh / area


@kernel
def linear_creep(a, b, shear_modulus, c11, c22, c23, l2, l3, xi, eta, phi):
    """Kalker's linear theory for Tx, Ty; the simplified theory's linear limit for Mz."""
    gab = shear_modulus * a * b
    tx = -gab * c11 * xi
    ty = -gab * c22 * eta - shear_modulus * (a * b) ** 1.5 * c23 * phi
    mz = eta * math.pi * a ** 3 * b / (4.0 * l2) - 8.0 * phi * a * a * b ** 3 / (15.0 * l3)
    return tx, ty, mz, 1.0


@kernel
def creep_forces(method, a, b, normal_force, mu, shear_modulus, nu, xi, eta, phi, nx, ny):
    """One patch, end to end: Kalker coefficients, flexibilities, then the chosen method.

    Returns (Tx [N], Ty [N], Mz [N m], adhesion fraction [-]) on the wheel.
    """
    c11, c22, c23 = kalker_coefficients(a / b, nu)
    l1, l2, l3 = flexibilities(a, b, shear_modulus, c11, c22, c23)
    if method == METHOD_LINEAR:
        return linear_creep(a, b, shear_modulus, c11, c22, c23, l2, l3, xi, eta, phi)
    if method == METHOD_FASTSIM:
        l1, l2, l3 = blended_flexibilities(a, b, normal_force, mu, shear_modulus, c11, c22,
                                           c23, l1, l2, l3, xi, eta, phi)
    return fastsim_grid(a, b, normal_force, mu, l1, l2, l3, xi, eta, phi, nx, ny,
                        method == METHOD_FASTSIM or method == METHOD_CLASSIC)


@kernel
def creep_forces_batch(method, params, nx, ny, out):
    """``creep_forces`` for every row of ``params`` (columns ``layout.BATCH_COLUMNS``) into
    ``out`` (columns ``layout.BATCH_OUT_COLUMNS``). One compiled loop: no Python per patch."""
    for k in range(params.shape[0]):
        p = params[k]
        r = creep_forces(method, p[BT_A], p[BT_B], p[BT_N], p[BT_MU], p[BT_G], p[BT_NU],
                         p[BT_XI], p[BT_ETA], p[BT_PHI], nx, ny)
        out[k, BO_TX] = r[0]
        out[k, BO_TY] = r[1]
        out[k, BO_MZ] = r[2]
        out[k, BO_ADH] = r[3]
