"""Creep forces looked up in a table of the FASTSIM grid, not summed over the grid per call.

What the grid summation depends on (``fastsim.fastsim_grid``): in the patch's own coordinates
X = x / a, Y = y / b the ellipse is the unit disc, the traction bound is mu N / (a b) times a
fixed shape, and the adhesion increments are, per unit of X and in units of that bound,

    A1 = a^2 b xi / (L1 mu N)        (longitudinal creepage)
    A2 = a^2 b eta / (L2 mu N)       (lateral creepage)
    A3 = a^3 b phi / (L3 mu N)       (spin: its lateral term, ``phi x / L3``; its
                                      longitudinal term ``phi y / L3`` is A3 b / a)

so (Tx, Ty) / (mu N) is a function of (A1, A2, A3, a/b) and the grid (nx, ny), itself set by
a/b (``fastsim.patch_grid``): four numbers, as Kalker's USETAB tabulates the exact theory.
The flexibilities L1, L2, L3 (Kalker's, blended toward one at large creepage for
``fastsim``) are computed per call as the grid summation computes them, so the table holds
the march alone and is the same for any load, friction and steel.

Symmetries, exact in the grid summation (the grid is symmetric in y, and the clip to the
bound is symmetric in the traction): reversing all creepages reverses the forces; mirroring
y (eta, phi -> -eta, -phi) leaves Tx and reverses Ty. So the table holds A1 >= 0, A2 >= 0 and
A3 of either sign, and every other state is looked up by its mirror: a left and a right wheel
in mirrored states get mirrored forces to the last bit.

Axes: the size rho of (A1 / s1, A2 / s2, A3 / s3) (s: the size at which linear theory alone
reaches mu N, 3/8 for A1 and A2 and 4/pi for A3) on u = rho / (1 + rho) in [0, 1], its
in-plane direction atan2(A2 / s2, A1 / s1) in [0, pi/2] and its spin angle in [-pi/2, pi/2],
each uniform; a/b uniform in ln(a/b) over the range of the branch's contact table. (One axis
per creepage was 15-27 % of mu N off where two are large together: the direction of full
sliding needs an axis of its own.) The force over u is stored, so that the linear limit
interpolates as a line and full sliding is a node. Multilinear interpolation in the four.
One table per contact branch (tread, flange: their a/b differ by an order of magnitude).

Layout of the flat array: a header of CT_HEADER values per branch (counts, the ln(a/b) range,
the offset of the branch's values), then each branch's nodes, (Fx, Fy) / (mu N u)
interleaved, the magnitude fastest, then the in-plane direction, the spin angle, a/b.
"""

import math

import numpy as np

from ._jit import inline_kernel, kernel
from .fastsim import (
    GRID_SCRATCH,
    blended_flexibilities,
    creep_forces,
    fastsim_grid,
    flexibilities,
    patch_grid,
)
from .kalker import kalker_coefficients
from .layout import METHOD_CLASSIC, METHOD_FASTSIM, METHOD_LINEAR

#: header slots of one branch: node counts of A1, A2, A3, ln(a/b); ln(a/b) at the first node
#: and its step; the offset of the branch's values in the flat array
CT_N1, CT_N2, CT_N3, CT_NR, CT_R0, CT_DR, CT_OFF = range(7)
CT_HEADER = 8
#: branches a table holds (the contact tables' BRANCH_TREAD, BRANCH_FLANGE)
CT_BRANCHES = 2
#: the axes' scales s (u = A / (|A| + s)): where linear theory alone reaches mu N, Tx = -8/3
#: A1 mu N, Ty = -8/3 A2 mu N - pi/4 A3 mu N (fastsim.py's linear limit in these variables)
S_LONG = 3.0 / 8.0
S_LAT = 3.0 / 8.0
S_SPIN = 4.0 / math.pi
#: the first and last nodes of the magnitude axis (u = 0: the linear limit; u = 1: full
#: sliding) are taken at these u
U_FIRST = 1e-9
U_LAST = 1.0 - 1e-9


@kernel
def table_size(n1, n2, n3, nr_tread, nr_flange):
    """Length of the flat array of a two-branch table."""
    return CT_BRANCHES * CT_HEADER + 2 * n1 * n2 * n3 * (nr_tread + nr_flange)


@kernel
def node_magnitude(i, n):
    """u of node i of n on the magnitude axis, the first and last taken just inside [0, 1]
    (the force over u is stored: at u = 0 its limit, at u = 1 full sliding)."""
    u = i / (n - 1)
    return min(max(u, U_FIRST), U_LAST)


@kernel
def _node_creepages(u, th, ps):
    """(A1, A2, A3) at magnitude u (in (0, 1)) and direction angles th, ps."""
    rho = u / (1.0 - u)
    c = rho * math.cos(ps)
    return S_LONG * c * math.cos(th), S_LAT * c * math.sin(th), S_SPIN * rho * math.sin(ps)


@kernel
def build_branch(out, branch, n1, n2, n3, nr, r_lo, r_hi, nx, ny, rule, slender, marching):
    """Fill branch ``branch`` of the flat table ``out`` (its header and nodes; the branches
    before it filled first): the grid summation at every node, a/b from ``r_lo`` to ``r_hi``
    (ln-uniform, ``nr`` >= 2 nodes), on the grid ``patch_grid`` gives each node's a/b."""
    h = branch * CT_HEADER
    off = CT_BRANCHES * CT_HEADER
    for k in range(branch):
        hk = k * CT_HEADER
        off += 2 * int(out[hk + CT_N1] * out[hk + CT_N2] * out[hk + CT_N3] * out[hk + CT_NR])
    lo = math.log(r_lo)
    step = (math.log(r_hi) - lo) / (nr - 1)
    out[h + CT_N1] = n1
    out[h + CT_N2] = n2
    out[h + CT_N3] = n3
    out[h + CT_NR] = nr
    out[h + CT_R0] = lo
    out[h + CT_DR] = step
    out[h + CT_OFF] = off
    scratch = np.empty(GRID_SCRATCH)
    b = 1.0
    k = off
    for ir in range(nr):
        a = math.exp(lo + ir * step) * b
        gx, gy = patch_grid(a, b, nx, ny, rule, slender)
        for i3 in range(n3):
            ps = -0.5 * math.pi + math.pi * i3 / (n3 - 1)
            for i2 in range(n2):
                th = 0.5 * math.pi * i2 / (n2 - 1)
                for i1 in range(n1):
                    u = node_magnitude(i1, n1)
                    a1, a2, a3 = _node_creepages(u, th, ps)
                    # N = mu = L = 1: xi = A1 / (a^2 b), eta = A2 / (a^2 b), phi = A3 / (a^3 b)
                    r = fastsim_grid(a, b, 1.0, 1.0, 1.0, 1.0, 1.0, a1 / (a * a * b),
                                     a2 / (a * a * b), a3 / (a * a * a * b), gx, gy,
                                     marching, scratch)
                    out[k] = r[0] / u
                    out[k + 1] = r[1] / u
                    k += 2


@kernel
def _cell(t, n):
    """(node, weight) of position t (in nodes) on an axis of n nodes, clamped to it."""
    if t < 0.0:
        t = 0.0
    i = int(t)
    if i > n - 2:
        i = n - 2
    w = t - i
    if w > 1.0:
        w = 1.0
    return i, w


@kernel
def ratio_cell(tab, branch, r):
    """(node, weight) of a/b = ``r`` on the a/b axis of the table's branch ``branch``."""
    h = branch * CT_HEADER
    tr = (math.log(r) - tab[h + CT_R0]) / tab[h + CT_DR] if tab[h + CT_DR] > 0.0 else 0.0
    return _cell(tr, int(tab[h + CT_NR]))


@kernel
def lookup(tab, branch, ir, wr, a1, a2, a3):
    """(Fx, Fy) / (mu N) at (A1, A2, A3) and the a/b cell (ir, wr) (``ratio_cell``), by the
    table's symmetries and multilinear interpolation."""
    sx = 1.0
    sy = 1.0
    if a2 < 0.0:  # mirror in y: Ty reverses
        a2 = -a2
        a3 = -a3
        sy = -1.0
    if a1 < 0.0:  # all reversed, then mirrored: Tx reverses, Ty stays
        a1 = -a1
        sx = -1.0
    h = branch * CT_HEADER
    n1 = int(tab[h + CT_N1])
    n2 = int(tab[h + CT_N2])
    n3 = int(tab[h + CT_N3])
    off = int(tab[h + CT_OFF])
    x = a1 / S_LONG
    y = a2 / S_LAT
    z = a3 / S_SPIN
    pl = math.sqrt(x * x + y * y)
    rho = math.sqrt(pl * pl + z * z)
    u = rho / (1.0 + rho)
    i1, w1 = _cell(u * (n1 - 1), n1)
    i2, w2 = _cell(math.atan2(y, x) * (2.0 / math.pi) * (n2 - 1), n2)
    i3, w3 = _cell((math.atan2(z, pl) / math.pi + 0.5) * (n3 - 1), n3)
    fx = 0.0
    fy = 0.0
    s2 = 2 * n1
    s3 = s2 * n2
    s4 = s3 * n3
    base = off + 2 * i1 + s2 * i2 + s3 * i3 + s4 * ir
    for cr in range(2):
        wgt_r = wr if cr == 1 else 1.0 - wr
        for c3 in range(2):
            wgt_3 = wgt_r * (w3 if c3 == 1 else 1.0 - w3)
            for c2 in range(2):
                wgt_2 = wgt_3 * (w2 if c2 == 1 else 1.0 - w2)
                k = base + cr * s4 + c3 * s3 + c2 * s2
                fx += wgt_2 * ((1.0 - w1) * tab[k] + w1 * tab[k + 2])
                fy += wgt_2 * ((1.0 - w1) * tab[k + 1] + w1 * tab[k + 3])
    return sx * u * fx, sy * u * fy


@kernel
def table_forces(tab, branch, ir, wr, method, a, b, normal_force, mu, shear_modulus, c11, c22,
                 c23, xi, eta, phi):
    """(Tx, Ty) [N] on the wheel of one patch from the table ``tab`` (``build_branch``), with
    Kalker's coefficients of its a/b and its a/b cell (``ratio_cell``) given (the normal
    force's iteration keeps a/b): the flexibilities as ``fastsim.creep_forces`` takes them
    for ``method`` (fastsim: blended; fastsim-classic and paper: Kalker's), the creepages
    scaled to the table's variables."""
    if normal_force <= 0.0 or a <= 0.0 or b <= 0.0 or not (mu > 0.0):
        return 0.0, 0.0
    l1, l2, l3 = flexibilities(a, b, shear_modulus, c11, c22, c23)
    if method == METHOD_FASTSIM:
        l1, l2, l3 = blended_flexibilities(a, b, normal_force, mu, shear_modulus, c11, c22,
                                           c23, l1, l2, l3, xi, eta, phi)
    mu_n = mu * normal_force
    q = a * a * b / mu_n
    fx, fy = lookup(tab, branch, ir, wr, q * xi / l1, q * eta / l2, q * a * phi / l3)
    return fx * mu_n, fy * mu_n


@kernel
def table_creep_forces(tab, branch, method, a, b, normal_force, mu, shear_modulus, nu, xi, eta,
                       phi):
    """``table_forces`` of one patch from its semi-axes alone (Kalker's coefficients and the
    a/b cell computed here)."""
    c11, c22, c23 = kalker_coefficients(a / b, nu)
    ir, wr = ratio_cell(tab, branch, a / b)
    return table_forces(tab, branch, ir, wr, method, a, b, normal_force, mu, shear_modulus,
                        c11, c22, c23, xi, eta, phi)


@kernel
def patch_shape(ctab, branch, method, ka, kb, nu):
    """What a patch of semi-axes (ka c, kb c) keeps for any c (the normal force's iteration
    moves c alone): whether its creep forces are looked up in ``ctab`` (not for the linear
    law, nor with an empty table), Kalker's coefficients of its a/b and its a/b cell."""
    if method == METHOD_LINEAR or ctab.size == 0:
        return False, 0.0, 0.0, 0.0, 0, 0.0
    c11, c22, c23 = kalker_coefficients(ka / kb, nu)
    ir, wr = ratio_cell(ctab, branch, ka / kb)
    return True, c11, c22, c23, ir, wr


@inline_kernel
def patch_creep(shape, ctab, branch, method, a, b, normal_force, mu, shear_modulus, nu, xi,
                eta, phi, nx, ny, rule, slender, scratch):
    """(Tx, Ty) [N] of one patch: looked up in the table where ``shape`` (``patch_shape``)
    says so, else summed over its grid (``fastsim.creep_forces`` on ``patch_grid``'s grid)."""
    tabulated, c11, c22, c23, ir, wr = shape
    if tabulated:
        return table_forces(ctab, branch, ir, wr, method, a, b, normal_force, mu,
                            shear_modulus, c11, c22, c23, xi, eta, phi)
    gx, gy = patch_grid(a, b, nx, ny, rule, slender)
    r = creep_forces(method, a, b, normal_force, mu, shear_modulus, nu, xi, eta, phi, gx, gy,
                     scratch)
    return r[0], r[1]


def marching(method):
    """True for the methods whose grid is marched (``fastsim``, ``fastsim-classic``)."""
    return method == METHOD_FASTSIM or method == METHOD_CLASSIC
