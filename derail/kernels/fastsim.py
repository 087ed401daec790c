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

import numpy as np

from ._jit import inline_kernel, kernel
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


@inline_kernel
def strip_half_length(a, b, j, ny):
    """RMS half-length of strip j over the ellipse, and the strip centre y, for 0 <= j < ny
    (inlined: ``_strip`` evaluates it for a whole block of lanes at once and drops the lanes
    past the last strip)."""
    dy = 2.0 * b / ny
    ylo = -b + j * dy
    yhi = ylo + dy
    mean = 1.0 - (yhi * yhi * yhi - ylo * ylo * ylo) / (3.0 * b * b * dy)
    if mean < 0.0:
        mean = 0.0
    return a * math.sqrt(mean), 0.5 * (ylo + yhi)


#: a block's values in the patch's flat array: each field a row of the block's lanes (strips):
#: the strip's half-length x0 and centre y, cx = xi / L1 - phi y / L3 and element length; the
#: traction (px, py) and x of the previous element; the sums of px, py and x py; the elements
#: in adhesion. Block b of w lanes starts at b * _N_FIELD * w.
_X0, _Y, _CX, _DX, _PX, _PY, _XP, _SX, _SY, _SXY, _NADH = range(11)
_N_FIELD = 11
#: strips per block: 8 (two AVX2 vectors) for a patch of at most 8 strips (the flange
#: patch's 6), else blocks of 12 (the tread's 10 strips in one block)
BLOCK_NARROW = 8
BLOCK_WIDE = 12
#: values of the array a patch works in (``fastsim_grid``): one block of the wider kind
GRID_SCRATCH = _N_FIELD * BLOCK_WIDE


@inline_kernel
def _cell(st, w, j, k, bound, eta_l2, phi_2l3, marching):
    """Element k of lane j of a block of w lanes (``st`` at field * w + j): the adhesion
    traction of Eq. 4, by the march from the previous element (FASTSIM) or in closed form
    from the leading edge (``marching`` False), clipped to the traction bound; its sums
    updated. ``w`` is a constant in each caller, so every field's offset is one too. The
    clip is a select (both sides computed), so that the lane loop has one path and
    vectorises; where it does not clip, the traction is multiplied by exactly 1."""
    x0 = st[_X0 * w + j]
    x = x0 - (k + 0.5) * st[_DX * w + j]
    ref = st[_XP * w + j] if marching else x0
    step = x - ref
    px = (st[_PX * w + j] if marching else 0.0) + st[_CX * w + j] * step
    py = (st[_PY * w + j] if marching else 0.0) + step * (eta_l2 + phi_2l3 * (x + ref))
    g = bound * (x0 * x0 - x * x)
    p2 = px * px + py * py
    clip = p2 > g * g
    scale = g / math.sqrt(p2) if clip else 1.0
    px *= scale
    py *= scale
    st[_NADH * w + j] += 0.0 if clip else 1.0
    st[_PX * w + j] = px
    st[_PY * w + j] = py
    st[_XP * w + j] = x
    st[_SX * w + j] += px
    st[_SY * w + j] += py
    st[_SXY * w + j] += x * py


@inline_kernel
def _march_narrow(st, nx, bound, eta_l2, phi_2l3, marching):
    """March the BLOCK_NARROW strips of a block side by side (``_cell``). This and
    ``_march_wide`` (and ``_strips_narrow`` / ``_strips_wide``) differ only in the width, kept
    a constant in each: a width known only at run time puts the fields at run-time offsets,
    which keeps LLVM from vectorising the lane loop (benchmarks/RESULTS.md)."""
    for k in range(nx):
        for j in range(BLOCK_NARROW):
            _cell(st, BLOCK_NARROW, j, k, bound, eta_l2, phi_2l3, marching)


@inline_kernel
def _march_wide(st, nx, bound, eta_l2, phi_2l3, marching):
    """March the BLOCK_WIDE strips of a block side by side (``_cell``)."""
    for k in range(nx):
        for j in range(BLOCK_WIDE):
            _cell(st, BLOCK_WIDE, j, k, bound, eta_l2, phi_2l3, marching)


@inline_kernel
def _strip(st, w, q, j, a, b, ny, nx, xi_l1, phi, l3):
    """Lane q of a block of w lanes: strip j's half-length and centre, its cx and element
    length; zeros past the last strip. Branch-free, so that the loop over a block's lanes
    vectorises (the square root and the divisions of its strips four at a time). Every field
    of the lane is written, so the array may come uninitialised (a reused scratch buffer)."""
    x0, y = strip_half_length(a, b, j, ny)
    real = j < ny
    x0 = x0 if real else 0.0
    y = y if real else 0.0
    st[_X0 * w + q] = x0
    st[_Y * w + q] = y
    st[_CX * w + q] = xi_l1 - phi * y / l3 if real else 0.0
    st[_DX * w + q] = 2.0 * x0 / nx
    st[_XP * w + q] = x0
    st[_PX * w + q] = 0.0  # the tractions and the sums start at 0
    st[_PY * w + q] = 0.0
    st[_SX * w + q] = 0.0
    st[_SY * w + q] = 0.0
    st[_SXY * w + q] = 0.0
    st[_NADH * w + q] = 0.0


@kernel
def _strips_narrow(st, j0, a, b, ny, nx, xi_l1, phi, l3):
    """The geometry of the BLOCK_NARROW strips from j0 (``_strip``)."""
    for q in range(BLOCK_NARROW):
        _strip(st, BLOCK_NARROW, q, j0 + q, a, b, ny, nx, xi_l1, phi, l3)


@kernel
def _strips_wide(st, j0, a, b, ny, nx, xi_l1, phi, l3):
    """The geometry of the BLOCK_WIDE strips from j0 (``_strip``)."""
    for q in range(BLOCK_WIDE):
        _strip(st, BLOCK_WIDE, q, j0 + q, a, b, ny, nx, xi_l1, phi, l3)


@kernel
def fastsim_grid(a, b, normal_force, mu, l1, l2, l3, xi, eta, phi, nx, ny, marching,
                 scratch=None):
    """Tangential forces (Tx, Ty) [N], spin moment Mz [N m] and adhesion area fraction [-].

    ``marching`` True: Kalker's FASTSIM; False: the paper's element-wise clipped closed form.

    The strips are marched in blocks side by side, element k of every strip of a block in one
    loop over the strips (``_march_narrow``, ``_march_wide``): the recurrences along the
    strips are independent, and each lane's values sit at a constant offset in one flat
    array, so LLVM turns the loop over the strips into vector arithmetic, four strips per
    AVX2 instruction (the square root and division of a saturated element included). Each
    strip's arithmetic is the same as alone, and the strips are summed in their order: the
    result is bitwise that of one strip at a time. A block's strip geometry is computed side
    by side like the march (``_strip``), its share of the pressure sum added in the strips'
    order. Every block is worked on in the same array, from its start: an offset computed
    at run time in the lane loop's index, or a view of the block's part, would keep LLVM from
    vectorising the loop (3.9 against 1.0 us) or take and drop a reference count (two atomic
    operations per view). The traction bound needs the pressure sum over all blocks, so a
    patch of several blocks (more than 12 strips) computes each block's geometry again
    before its march; the default grids are one block. Lanes past the last strip are 0 and
    not summed. The march is inlined here: a call took and dropped a reference count of the
    array too (the flange case ran 5 % faster inlined).

    ``scratch``: a float array of at least ``GRID_SCRATCH`` values to work in (the run loop
    passes one down, so that no patch allocates); without it, or if it is too short, the
    array is allocated.
    """
    if normal_force <= 0.0 or a <= 0.0 or b <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    dy = 2.0 * b / ny
    corr = 4.0 / 3.0 + 2.0 / (3.0 * nx * nx)  # sum over a strip of (x0^2 - x_k^2) dx / x0^3
    w = BLOCK_NARROW if ny <= BLOCK_NARROW else BLOCK_WIDE
    n_block = (ny + w - 1) // w
    if scratch is None:
        st = np.empty(GRID_SCRATCH)
    elif scratch.size < GRID_SCRATCH:
        st = np.empty(GRID_SCRATCH)
    else:
        st = scratch
    xi_l1 = xi / l1
    psum = 0.0
    for blk in range(n_block):
        if w == BLOCK_NARROW:
            _strips_narrow(st, blk * w, a, b, ny, nx, xi_l1, phi, l3)
        else:
            _strips_wide(st, blk * w, a, b, ny, nx, xi_l1, phi, l3)
        for q in range(min(w, ny - blk * w)):
            x0 = st[_X0 * w + q]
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
    for blk in range(n_block):
        if w == BLOCK_NARROW:
            if n_block > 1:
                _strips_narrow(st, blk * w, a, b, ny, nx, xi_l1, phi, l3)
            _march_narrow(st, nx, bound, eta_l2, phi_2l3, marching)
        else:
            if n_block > 1:
                _strips_wide(st, blk * w, a, b, ny, nx, xi_l1, phi, l3)
            _march_wide(st, nx, bound, eta_l2, phi_2l3, marching)
        for q in range(min(w, ny - blk * w)):
            if st[_X0 * w + q] > 0.0:
                sx = st[_SX * w + q]
                da = st[_DX * w + q] * dy
                tx += sx * da
                ty += st[_SY * w + q] * da
                mz += (st[_SXY * w + q] - st[_Y * w + q] * sx) * da
                area += nx * da
                adh += st[_NADH * w + q] * da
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
def creep_forces(method, a, b, normal_force, mu, shear_modulus, nu, xi, eta, phi, nx, ny,
                 scratch=None):
    """One patch, end to end: Kalker coefficients, flexibilities, then the chosen method
    (``scratch``: see ``fastsim_grid``).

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
                        method == METHOD_FASTSIM or method == METHOD_CLASSIC, scratch)


@kernel
def creep_forces_batch(method, params, nx, ny, out):
    """``creep_forces`` for every row of ``params`` (columns ``layout.BATCH_COLUMNS``) into
    ``out`` (columns ``layout.BATCH_OUT_COLUMNS``). One compiled loop: no Python per patch,
    and one array to work in for all."""
    scratch = np.empty(GRID_SCRATCH)
    for k in range(params.shape[0]):
        p = params[k]
        r = creep_forces(method, p[BT_A], p[BT_B], p[BT_N], p[BT_MU], p[BT_G], p[BT_NU],
                         p[BT_XI], p[BT_ETA], p[BT_PHI], nx, ny, scratch)
        out[k, BO_TX] = r[0]
        out[k, BO_TY] = r[1]
        out[k, BO_MZ] = r[2]
        out[k, BO_ADH] = r[3]
