"""The wheel/rail equations of the paper, one compiled function per equation group (MODEL
sections 5-7, 9-12; paper Eq. 1-3, 9-10, 17-25, 36).

Each function is named for what it computes and carries its equation number; ``wheel_contact``
strings them together for one wheel, and ``kernels.dynamics.rhs`` calls that for all eight.
Signs: s = -1 for the right wheel, +1 for the left; y_wr and Q are outward (toward the field
side of that wheel's rail); forces are those of the rail on the wheel unless a name says
otherwise. Nothing here raises.
"""

import math
from collections import namedtuple

from ._jit import inline_kernel, kernel
from .creep_table import patch_creep, patch_shape
from .derailed import guide, off_rail, past_tables
from .geometry_table import table_position, table_value
from .layout import (
    BRANCH_FLANGE,
    BRANCH_TREAD,
    CONTACT_AIR,
    CONTACT_FLANGE,
    CONTACT_TREAD,
    CONTACT_TWO_POINT,
    EXTRAP_ZERO,
    FIELD_DELTA_R,
    FIELD_GAMMA,
    FIELD_HEIGHT,
    FIELD_KA,
    FIELD_KB,
    FIELD_KD,
    FIELD_Y_CR,
    FIELD_Y_CW,
    P_BW,
    P_CREEP_METHOD,
    P_CRY,
    P_GEO_STEP,
    P_GEO_Y0,
    P_GRID_RULE,
    P_GRID_SLENDER,
    P_GUARD_ARM,
    P_GUARD_C,
    P_GUARD_GAP,
    P_GUARD_H,
    P_GUARD_K,
    P_GUARD_ON,
    P_GUARD_W,
    P_GUIDE_ARM,
    P_GUIDE_ON,
    P_H0,
    P_H_END,
    P_KRY,
    P_M_WHEEL,
    P_MU,
    P_NT_TOL,
    P_NU,
    P_NX,
    P_NY,
    P_OFF_RAIL,
    P_R0,
    P_RAIL_CZ,
    P_RAIL_D,
    P_ROLL_ARM,
    P_SHEAR_MODULUS,
    P_SPEED,
    P_USE_IRR,
    P_X_DX,
    P_X_X0,
    P_Y_JUMP,
    P_YE_FLOOR,
    P_YE_GAMMA,
    P_YE_KB,
    P_YE_RF,
    P_ZETA_V,
    TABLE_OK,
    W_BED,
    W_CONTACT,
    W_DZ,
    W_ETA,
    W_FRAIL,
    W_GAMMA,
    W_GUIDE,
    W_LIFT,
    W_NF,
    W_NT,
    W_OFFSET,
    W_P,
    W_PF,
    W_Q,
    W_QG,
    W_QW,
    W_SPIN,
    W_T,
    W_TX,
    W_XI,
    W_YWR,
    XT_LAT,
    XT_LAT_SLOPE,
    XT_VL,
    XT_VL_SLOPE,
    XT_VR,
    XT_VR_SLOPE,
)
from .trackside import guard_force, sample_uniform


@kernel
def track_at_wheelset(par, xtab, x, lat, lat_v, ver, ver_v):
    """Track under a wheelset at distance x along the line: the shaking (lat, ver and their
    rates, common to all wheelsets) plus the irregularity sampled at x (MODEL section 3).
    Returns (y_g, y_g', psi_r, z_g left, z_g' left, z_g right, z_g' right); psi_r is the
    alignment's slope, whose rate V psi_r the rails move with."""
    yg = lat
    ygd = lat_v
    psi_r = 0.0
    zg_l = ver
    zg_r = ver
    zgd_l = ver_v
    zgd_r = ver_v
    if par[P_USE_IRR] > 0.0:
        v = par[P_SPEED]
        x0 = par[P_X_X0]
        dx = par[P_X_DX]
        ys = sample_uniform(xtab, XT_LAT, x0, dx, x, EXTRAP_ZERO)
        psi_r = sample_uniform(xtab, XT_LAT_SLOPE, x0, dx, x, EXTRAP_ZERO)
        yg += ys
        ygd += v * psi_r
        zg_l += sample_uniform(xtab, XT_VL, x0, dx, x, EXTRAP_ZERO)
        zgd_l += v * sample_uniform(xtab, XT_VL_SLOPE, x0, dx, x, EXTRAP_ZERO)
        zg_r += sample_uniform(xtab, XT_VR, x0, dx, x, EXTRAP_ZERO)
        zgd_r += v * sample_uniform(xtab, XT_VR_SLOPE, x0, dx, x, EXTRAP_ZERO)
    return yg, ygd, psi_r, zg_l, zgd_l, zg_r, zgd_r


@kernel
def wheel_rail_displacement(s, yw, ywd, ph, phd, yr, yrd, r0, b):
    """Eq. 1: outward displacement y_wr of the wheel relative to its (moving) rail, and its
    rate, for a wheelset at lateral y_w and roll phi on a rail at y_r (outward)."""
    cph = math.cos(ph)
    sph = math.sin(ph)
    ywr = s * yw + s * r0 * sph + b * (cph - 1.0) - yr
    ywr_d = s * ywd + (s * r0 * cph - b * sph) * phd - yrd
    return ywr, ywr_d


@kernel
def contact_rise(s, zw, zwd, ph, phd, r0, b, height, dhdy, ywr_d, zg, zgd):
    """Eq. 18: rise dz of the wheel's contact point above its static position on the rail
    (moving vertically by z_g), and its rate; ``height`` is the rigid contact height of the
    tables at y_wr and ``dhdy`` its slope."""
    cph = math.cos(ph)
    sph = math.sin(ph)
    dz = zw + s * b * sph + r0 * (1.0 - cph) - height - zg
    dzd = zwd + (s * b * cph + r0 * sph) * phd - dhdy * ywr_d - zgd
    return dz, dzd


@kernel
def wheel_load(p_static, kv, cv, dz, dzd):
    """Eq. 17: wheel load P = P_s - k_v dz - c_v dz', never pulling (0 once the wheel lifts)."""
    p = p_static - kv * dz - cv * dzd
    return p if p > 0.0 else 0.0


@kernel
def two_point_width(p, gamma_f, kb_f, r_f, floor):
    """Eq. 25: width y_e of the two-point transition, from the semi-axis b of the flange
    contact carrying the whole load (b = kb N^(1/3), N = P / cos gamma_f) on the gauge
    corner's radius r_f: y_e = b^2 / (2 r_f sin gamma_f), no less than ``floor``."""
    nf = p / math.cos(gamma_f)
    bf = kb_f * nf ** (1.0 / 3.0)
    ye = bf * bf / (2.0 * r_f * math.sin(gamma_f))
    return ye if ye > floor else floor


@kernel
def flange_share(p, ywr, y_jump, ye):
    """Eq. 22-24: the flange's part P_f of the wheel load P: none up to the take-over y_J,
    rising linearly over the width y_e to all of it."""
    if not (p > 0.0 and ywr > y_jump):
        return 0.0
    frac = (ywr - y_jump) / ye
    if frac > 1.0:
        frac = 1.0
    return p * frac


@kernel
def creepages(s, v, r0, arm, dr, gamma, psi_rel, ywd, phd, psd, yrd):
    """Eq. 3 (MODEL section 7): longitudinal xi, lateral eta (in the contact plane) and spin
    creepage [1/m] of a wheel whose contact sits at lateral arm ``arm`` from the wheelset
    centre, rolling radius r0 + dr, contact angle gamma, yaw relative to the track psi_rel."""
    rr = r0 + dr
    cg = math.cos(gamma)
    sg = math.sin(gamma)
    xi = -(s * arm * psd + dr * v / r0) / v
    eta = (s * (ywd + rr * phd - v * psi_rel) - yrd) / (v * cg)
    spin = (s * psd * cg - (v / rr) * sg) / v
    return xi, eta, spin


@kernel
def creep_slope_share(t, mu_n):
    """d ln T / d ln N of a patch's creep force T at fixed creepages, estimated from its
    saturation |T| / (mu N) by the Vermeulen-Johnson law T / (mu N) = 1 - (1 - u / 3)^3
    (u proportional to N^(-1/3) on a Hertz patch): 2/3 in the linear regime (T ~ c^2 ~
    N^(2/3)), 1 when saturated (T = mu N)."""
    if not mu_n > 0.0:
        return 2.0 / 3.0
    phi = abs(t) / mu_n
    if phi >= 1.0:
        return 1.0
    if phi < 1e-9:
        return 2.0 / 3.0
    r = (1.0 - phi) ** (1.0 / 3.0)
    return 1.0 - (1.0 - r) * r * r / phi


@inline_kernel
def normal_tangential(load, gamma, ka, kb, mu, g, nu, xi, eta, spin, method, nx, ny, rule,
                      tol, guess, ctab, branch, slender=0, scratch=None):
    """Eq. 9-10: the normal force N of a patch carrying the vertical load ``load`` at contact
    angle gamma, from P = N cos gamma + T sin gamma, i.e. g(N) = N - P / cos gamma + T(N) tan
    gamma = 0 with T(N) from the creep ``method`` (METHOD_*) on the Hertz patch
    a = ka N^(1/3), b = kb N^(1/3), grid (nx, ny) by ``rule`` (GRID_*, ``slender``).

    Newton from ``guess`` (the last solution) or P / cos gamma: the first slope dT/dN is
    estimated from the saturation (``creep_slope_share``; its error is at most mu / 3), later
    ones are secants. A step whose slope error can move g by no more than ``tol`` P / cos
    gamma is taken without a further creep evaluation, with T carried along the same line,
    so that the returned (N, T) balance the load exactly and T is within tol P / sin gamma
    of the creep law at N. ``scratch``: the creep law's work array (``fastsim_grid``).
    ``ctab``: a creep table (``creep_table``; empty: none) whose ``branch`` is looked up in
    place of the grid summation. Returns (N, Tx, T, creep evaluations)."""
    cg = math.cos(gamma)
    tg = math.sin(gamma) / cg
    n0 = load / cg
    shape = patch_shape(ctab, branch, method, ka, kb, nu)  # what stays while N moves
    n = guess if (guess > 0.0 and guess < 3.0 * n0 + 1.0) else n0
    tx = 0.0
    ty = 0.0
    iters = 0
    n_prev = 0.0
    tx_prev = 0.0
    ty_prev = 0.0
    sl_prev = 0.0
    for k in range(20):
        c = n ** (1.0 / 3.0)
        tx, ty = patch_creep(shape, ctab, branch, method, ka * c, kb * c, n, mu, g, nu, xi,
                             eta, spin, nx, ny, rule, slender, scratch)
        iters += 1
        gn = n - n0 + ty * tg
        if abs(gn) <= tol * n0:
            break
        if k == 0 or n == n_prev:
            share = creep_slope_share(ty, mu * n)
            sl_x = share * tx / n
            sl_y = share * ty / n
            unc = mu / 3.0
        else:
            sl_x = (tx - tx_prev) / (n - n_prev)
            sl_y = (ty - ty_prev) / (n - n_prev)
            unc = abs(sl_y - sl_prev)
        den = 1.0 + sl_y * tg
        n_new = n - gn / den if den > 0.2 else n0 - ty * tg  # Newton, else fixed point
        if not (n_new > 0.0):
            n_new = 0.5 * n
        elif den > 0.2 and unc * abs(n_new - n) * tg <= tol * n0:
            dn = n_new - n
            return n_new, tx + sl_x * dn, ty + sl_y * dn, iters
        n_prev = n
        tx_prev = tx
        ty_prev = ty
        sl_prev = sl_y
        n = n_new
    return n, tx, ty, iters


@kernel
def outward_force(n, t, gamma):
    """Eq. 9: lateral force Q = N sin gamma - T cos gamma of the wheel on the rail, outward."""
    return n * math.sin(gamma) - t * math.cos(gamma)


@inline_kernel
def patch_forces(par, geo, ctab, branch, it, wt, load, s, psi_rel, ywd, phd, psd, yrd, guess,
                 scratch):
    """One contact patch (tread or flange) carrying the vertical load ``load``: table values
    at the wheel's position, Eq. 3, Eq. 9-10. Returns (N, Tx, T, Q, gamma, rolling radius,
    y_cw, y_cr, iterations, xi, eta, spin)."""
    v = par[P_SPEED]
    r0 = par[P_R0]
    gamma = table_value(geo, branch, FIELD_GAMMA, it, wt)
    dr = table_value(geo, branch, FIELD_DELTA_R, it, wt)
    ka = table_value(geo, branch, FIELD_KA, it, wt)
    kb = table_value(geo, branch, FIELD_KB, it, wt)
    y_cw = table_value(geo, branch, FIELD_Y_CW, it, wt)
    y_cr = table_value(geo, branch, FIELD_Y_CR, it, wt)
    xi, eta, spin = creepages(s, v, r0, par[P_BW] + y_cw, dr, gamma, psi_rel, ywd, phd, psd,
                              yrd)
    n, tx, ty, iters = normal_tangential(load, gamma, ka, kb, par[P_MU], par[P_SHEAR_MODULUS],
                                         par[P_NU],
                                         xi, eta, spin, int(par[P_CREEP_METHOD]),
                                         int(par[P_NX]), int(par[P_NY]), int(par[P_GRID_RULE]),
                                         par[P_NT_TOL], guess, ctab, branch,
                                         int(par[P_GRID_SLENDER]), scratch)
    q = outward_force(n, ty, gamma)
    return n, tx, ty, q, gamma, r0 + dr, y_cw, y_cr, iters, xi, eta, spin


@kernel
def contact_moments(s, q, load, tx, arm_y, rr, gamma, psi_rel, ph):
    """Eq. 2: roll and yaw moments about the wheelset centre of the rail's force on the wheel
    (lateral -s Q, vertical load, longitudinal Tx) at the contact point: lateral arm
    ``arm_y`` and r_r below the centre in the wheelset frame, rolled by phi, and ahead by
    s r_r tan(gamma) psi_rel. Returns (F_y, F_z, M_x, M_z)."""
    cph = math.cos(ph)
    sph = math.sin(ph)
    fy = -s * q
    fz = load
    ly = s * arm_y
    lz = -rr
    ax = s * rr * math.tan(gamma) * psi_rel
    ay = ly * cph - lz * sph
    az = ly * sph + lz * cph
    return fy, fz, ay * fz - az * fy, ax * fy - ay * tx


@kernel
def guard_on_wheelset(par, s, y_track, ywd_track, ph):
    """Eq. 19-20: the guard's force Q_G on the back of the flange of the wheel on side s of a
    wheelset displaced y_track from the track centre (rate ywd_track). Returns (Q_G, F_y,
    M_x) on the wheelset; zero without a guard."""
    if par[P_GUARD_ON] <= 0.0:
        return 0.0, 0.0, 0.0
    qg = guard_force(s * y_track, s * ywd_track, par[P_GUARD_GAP], par[P_GUARD_K],
                     par[P_GUARD_C])
    if qg <= 0.0:
        return qg, 0.0, 0.0
    cph = math.cos(ph)
    sph = math.sin(ph)
    fy = s * qg
    az = s * par[P_GUARD_ARM] * sph - par[P_R0] * cph
    return qg, fy, -az * fy


@kernel
def rail_lateral_force(par, s, yr, yrd, yg, ygd, y_cr, p, q):
    """Eq. 36: outward force on the rail mass under a wheel: the rail spring and damper to the
    moving track (head shifted by the twist y_p = d h0 y_cr P under a load at y_cr from the
    rail's centre line, Eq. 12) plus the wheel's outward Q."""
    yp = par[P_RAIL_D] * par[P_H0] * y_cr * p
    return -par[P_KRY] * (yr - yp - s * yg) - par[P_CRY] * (yrd - s * ygd) + q


@kernel
def vertical_contact(par, geo, branch, it, wt, p_static):
    """Vertical contact spring k_v and damper c_v at the carrying contact (MODEL section 5):
    Hertz, linearised at the static load on this branch, in series with the rail's vertical
    spring k_rz = k_rz' / (1 + y_cr^2 d k_rz') (Eq. 11, restored), so that the twist of the rail
    under a load far from its centre line (the flange on the gauge corner) softens it. The
    damper gives the wheel's vertical contact mode (half a wheelset) the ratio P_ZETA_V."""
    gamma = table_value(geo, branch, FIELD_GAMMA, it, wt)
    kd = table_value(geo, branch, FIELD_KD, it, wt)
    y_cr = table_value(geo, branch, FIELD_Y_CR, it, wt)
    n_s = p_static / math.cos(gamma)
    k_hertz = 1.5 * n_s ** (1.0 / 3.0) / kd * math.cos(gamma) ** 2
    compliance = 1.0 / k_hertz + par[P_RAIL_CZ] + y_cr * y_cr * par[P_RAIL_D]
    kv = 1.0 / compliance
    cv = 2.0 * par[P_ZETA_V] * math.sqrt(kv * par[P_M_WHEEL])
    return kv, cv


@kernel
def contact_state(p, pt, pf, qg):
    """The CONTACT_* code of a wheel: in the air, tread, flange, or two-point (both parts, or
    the tread with the guard)."""
    if p <= 0.0:
        return CONTACT_AIR
    if pf <= 0.0:
        return CONTACT_TWO_POINT if qg > 0.0 else CONTACT_TREAD
    if pt <= 0.0:
        return CONTACT_FLANGE
    return CONTACT_TWO_POINT


#: what ``wheel_contact`` gives: the forces and moments on the wheelset [N, N m] (lateral,
#: vertical, roll, yaw), the wheel's lateral force on its rail mass [N], the normal-tangential
#: iterations and the table status (TABLE_*)
WheelContact = namedtuple("WheelContact", ("fy", "fz", "mx", "mz", "f_rail", "nt_iters",
                                           "table"))


@kernel
def wheel_contact(par, geo, ctab, p_static, s, ws, rail, track, work, i, scratch=None):
    """Everything at one wheel: Eq. 1, 17-18, 22-25, the patches (Eq. 2-3, 9-10), the guard
    (Eq. 19) and the rail (Eq. 36). ``ws`` = (y, z, roll, yaw, y', z', roll', yaw') of the
    wheelset, ``rail`` = (y_r, y_r'), ``track`` = (y_g, y_g', psi_r, z_g, z_g') on this side.
    Fills row i of ``work`` (W_* slots; W_NT and W_NF carry the N-T guesses between calls;
    indexed in two dimensions, as a row view would cost a reference count per call);
    ``scratch`` is the creep law's work array (``fastsim_grid``).
    Returns a ``WheelContact``: (F_y, F_z, M_x, M_z) on the wheelset, the force on the rail,
    the N-T iterations and the table status (TABLE_*)."""
    yw, zw, ph, psi, ywd, zwd, phd, psd = ws
    yr, yrd = rail
    yg, ygd, psi_r, zg, zgd = track
    r0 = par[P_R0]
    b = par[P_ROLL_ARM]
    y_jump = par[P_Y_JUMP]
    step = par[P_GEO_STEP]
    ywr, ywr_d = wheel_rail_displacement(s, yw, ywd, ph, phd, yr, yrd, r0, b)
    work[i, W_OFFSET] = yw - yg
    if par[P_OFF_RAIL] > 0.0:  # past the tables, or sunk below the head beside it
        done, fy, fz, mx, mz, f_rail = derailed_wheel(par, p_static, s, ws, rail, track, work, i,
                                                      ywr, ywr_d)
        if done:
            return WheelContact(fy, fz, mx, mz, f_rail, 0, TABLE_OK)
    it, wt, st = table_position(ywr, par[P_GEO_Y0], step, geo.shape[2])
    carry = BRANCH_FLANGE if ywr >= y_jump else BRANCH_TREAD
    hh = table_value(geo, carry, FIELD_HEIGHT, it, wt)
    kv, cv = vertical_contact(par, geo, carry, it, wt, p_static)
    dhdy = (geo[carry, FIELD_HEIGHT, it + 1] - geo[carry, FIELD_HEIGHT, it]) / step
    dz, dzd = contact_rise(s, zw, zwd, ph, phd, r0, b, hh, dhdy, ywr_d, zg, zgd)
    p = wheel_load(p_static, kv, cv, dz, dzd)
    pf = 0.0
    if p > 0.0 and ywr > y_jump:
        ye = two_point_width(p, par[P_YE_GAMMA], par[P_YE_KB], par[P_YE_RF], par[P_YE_FLOOR])
        pf = flange_share(p, ywr, y_jump, ye)
    pt = p - pf
    psi_rel = psi - psi_r  # Eq. 3b: the alignment angle takes the moving point's rate
    fy_tot = 0.0
    fz_tot = 0.0
    mx_tot = 0.0
    mz_tot = 0.0
    q_tot = 0.0
    tx_tot = 0.0
    t_tot = 0.0
    ycr_w = 0.0
    mean = (0.0, 0.0, 0.0, 0.0)  # load-weighted gamma, xi, eta, spin
    iters = 0
    for part in range(2):
        load = pt if part == 0 else pf
        if load <= 0.0:
            continue
        br = BRANCH_TREAD if part == 0 else BRANCH_FLANGE
        slot = W_NT if part == 0 else W_NF
        n, tx, ty, q, gam, rr, ycw, ycr, nit, cxi, ceta, cspin = patch_forces(
            par, geo, ctab, br, it, wt, load, s, psi_rel, ywd, phd, psd, yrd, work[i, slot],
            scratch)
        work[i, slot] = n
        iters += nit
        q_tot += q
        tx_tot += tx
        t_tot += ty
        ycr_w += ycr * load
        mean = (mean[0] + gam * load, mean[1] + cxi * load, mean[2] + ceta * load,
                mean[3] + cspin * load)
        fy, fz, mx, mz = contact_moments(s, q, load, tx, par[P_BW] + ycw, rr, gam, psi_rel, ph)
        fy_tot += fy
        fz_tot += fz
        mx_tot += mx
        mz_tot += mz
    dz0, dzd0 = 0.0, 0.0  # the devices' need of the wheel's rise
    if par[P_GUARD_H] > 0.0 or par[P_GUIDE_ON] > 0.0:
        dz0, dzd0 = contact_rise(s, zw, zwd, ph, phd, r0, b, 0.0, 0.0, ywr_d, zg, zgd)
    qg, fy_g, fz_g, mx_g, mz_g, q_dev = devices_on_wheel(par, s, ws, track, ywr, ywr_d, dz0,
                                                         dzd0, psi_rel, work, i)
    fy_tot, fz_tot, mx_tot, mz_tot = fy_tot + fy_g, fz_tot + fz_g, mx_tot + mx_g, mz_tot + mz_g
    q_rail = q_tot + q_dev
    work[i, W_BED] = 0.0
    f_rail = rail_lateral_force(par, s, yr, yrd, yg, ygd, ycr_w / p if p > 0.0 else 0.0, p,
                                q_rail)
    work[i, W_P] = p
    work[i, W_Q] = q_tot
    work[i, W_QW] = q_tot - qg
    work[i, W_QG] = qg
    work[i, W_TX] = tx_tot
    work[i, W_T] = t_tot
    work[i, W_YWR] = ywr
    work[i, W_DZ] = dz
    work[i, W_PF] = pf
    work[i, W_GAMMA] = mean[0] / p if p > 0.0 else 0.0
    work[i, W_XI] = mean[1] / p if p > 0.0 else 0.0
    work[i, W_ETA] = mean[2] / p if p > 0.0 else 0.0
    work[i, W_SPIN] = mean[3] / p if p > 0.0 else 0.0
    work[i, W_FRAIL] = f_rail
    work[i, W_LIFT] = dz - p_static / kv if p <= 0.0 else 0.0
    work[i, W_CONTACT] = contact_state(p, pt, pf, qg)
    return WheelContact(fy_tot, fz_tot, mx_tot, mz_tot, f_rail, iters, st)


@kernel
def guide_on_wheel(par, s, ywr, ywr_d, dz0, dzd0, psi_rel, ph, phd, work, i):
    """The axle box guide beside wheel i (``derailed.guide``) as forces and moments on the
    wheelset (F_y, F_z, M_x, M_z) and its outward force on the rail; its size into
    work[i, W_GUIDE]. The guide rises as its own point does, at its arm (P_GUIDE_ARM) from
    the wheelset centre, not as the wheel's contact point at the roll arm (Eq. 18's s b
    sin(roll) with the guide's arm: 20 mm apart at 0.1 rad of roll, against its 50 mm
    clearance)."""
    lever = s * (par[P_GUIDE_ARM] - par[P_ROLL_ARM])
    dz_g = dz0 + lever * math.sin(ph)
    dzd_g = dzd0 + lever * math.cos(ph) * phd
    q, fz, size = guide(par, ywr, ywr_d, dz_g, dzd_g)
    work[i, W_GUIDE] = size
    if size <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    fy, fz_w, mx, mz = contact_moments(s, q, fz, 0.0, par[P_GUIDE_ARM], par[P_R0], 0.0,
                                       psi_rel, ph)
    return fy, fz_w, mx, mz, q


@kernel
def devices_on_wheel(par, s, ws, track, ywr, ywr_d, dz0, dzd0, psi_rel, work, i):
    """The track's guard and the axle box's guide at wheel i, whose contact point has risen
    dz0 (rate dzd0; ``contact_rise`` at rigid height 0, needed only by a guard with a top or
    the guides): (Q_G, F_y, F_z, M_x, M_z on the wheelset, outward force on the rail). A guard
    with a top (P_GUARD_H > 0) is climbed over once the flange tip is above it, and ridden on
    while the tip is less deep below its top than the flange back is past its face
    (``guard_with_top``); the paper's has no top."""
    yw, zw, ph, psi, ywd, zwd, phd, psd = ws
    yg, ygd, psi_r, zg, zgd = track
    qg, fy, mx = guard_on_wheelset(par, s, yw - yg, ywd - ygd, ph)
    fz = 0.0
    mz = 0.0
    if qg > 0.0 and par[P_GUARD_H] > 0.0:
        qg, fy, fz, mx = guard_with_top(par, s, yw - yg, ph, dz0, dzd0, qg, fy, mx)
    q_rail = 0.0
    if par[P_GUIDE_ON] > 0.0:  # (off, work[i, W_GUIDE] stays 0)
        gfy, gfz, gmx, gmz, q_rail = guide_on_wheel(par, s, ywr, ywr_d, dz0, dzd0, psi_rel, ph,
                                                    phd, work, i)
        fy, fz, mx, mz = fy + gfy, fz + gfz, mx + gmx, mz + gmz
    return qg, fy, fz, mx, mz, q_rail


@kernel
def guard_with_top(par, s, y_track, ph, dz0, dzd0, qg, fy, mx):
    """The guard as a body of height P_GUARD_H above the rail top and width P_GUARD_W, the
    flange back pressing it by ``pen``: climbed over (nothing) once the flange tip is above
    its top or past its width, ridden on (its stiffness and damping upward, at the guard's arm)
    while the tip is less deep below the top than ``pen``; else the face force (Q_G, F_y, M_x)
    given. Returns (Q_G, F_y, F_z, M_x)."""
    pen = -s * y_track - par[P_GUARD_GAP]
    dv = par[P_GUARD_H] + par[P_H_END] - dz0  # the flange tip below the guard's top
    if dv <= 0.0 or pen >= par[P_GUARD_W]:
        return 0.0, 0.0, 0.0, 0.0
    if dv < pen:
        p = par[P_GUARD_K] * dv - par[P_GUARD_C] * dzd0
        if p <= 0.0:
            return 0.0, 0.0, 0.0, 0.0
        return 0.0, 0.0, p, s * par[P_GUARD_ARM] * math.cos(ph) * p
    return qg, fy, 0.0, mx


@kernel
def derailed_wheel(par, p_static, s, ws, rail, track, work, i, ywr, ywr_d):
    """A wheel past its contact tables after a derailment (``derailed.off_rail``): fills row i
    of ``work`` and returns (handled, F_y, F_z, M_x, M_z on the wheelset, force on the rail);
    not handled: the tread is still on the head (the tables' contact)."""
    yw, zw, ph, psi, ywd, zwd, phd, psd = ws
    yr, yrd = rail
    yg, ygd, psi_r, zg, zgd = track
    r0 = par[P_R0]
    b = par[P_ROLL_ARM]
    dz0, dzd0 = contact_rise(s, zw, zwd, ph, phd, r0, b, 0.0, 0.0, ywr_d, zg, zgd)
    if not past_tables(par, ywr, dz0):
        return False, 0.0, 0.0, 0.0, 0.0, 0.0
    v_bed = ywr_d + yrd - s * ygd  # the wheel's outward sliding over the bed (moving as y_g)
    done, code, q_r, load, q_w, arm, rr, lift, f_bed = off_rail(par, p_static, ywr, ywr_d, dz0,
                                                                dzd0, v_bed)
    if not done:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0
    psi_rel = psi - psi_r
    fy, fz, mx, mz = contact_moments(s, q_w, load, 0.0, arm, rr, 0.0, psi_rel, ph)
    qg, fy_g, fz_g, mx_g, mz_g, q_dev = devices_on_wheel(par, s, ws, track, ywr, ywr_d, dz0,
                                                         dzd0, psi_rel, work, i)
    fy, fz, mx, mz = fy + fy_g, fz + fz_g, mx + mx_g, mz + mz_g
    f_rail = rail_lateral_force(par, s, yr, yrd, yg, ygd, 0.0, 0.0, q_r + q_dev)
    p = load if load > 0.0 else 0.0
    work[i, W_P] = p
    work[i, W_Q] = q_w
    work[i, W_QW] = q_w
    work[i, W_QG] = qg
    work[i, W_TX] = 0.0
    work[i, W_T] = 0.0
    work[i, W_YWR] = ywr
    work[i, W_DZ] = dz0
    work[i, W_PF] = 0.0
    work[i, W_GAMMA] = 0.0
    work[i, W_XI] = 0.0
    work[i, W_ETA] = 0.0
    work[i, W_SPIN] = 0.0
    work[i, W_FRAIL] = f_rail
    work[i, W_LIFT] = lift
    work[i, W_CONTACT] = code
    work[i, W_BED] = f_bed
    return True, fy, fz, mx, mz, f_rail
