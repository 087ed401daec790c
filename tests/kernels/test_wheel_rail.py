"""Each wheel/rail equation (derail.kernels.wheel_rail) against a hand or analytic value:
rigid-body rotation of the contact point (Eq. 1, 18), the load law (Eq. 17), the two-point
share (Eq. 22-25), the classic creepages of a coned wheelset (Eq. 3), the vertical balance of
the patch (Eq. 9-10), Nadal's ratio from the force resolution, the moments as r x F (Eq. 2),
the guard (Eq. 19-20) and the rail's balance (Eq. 36). ``tests/system/test_nojit.py`` runs this file
again with NUMBA_DISABLE_JIT=1."""

import functools
import math

import numpy as np
import pytest

from derail.kernels import layout as L
from derail.kernels import wheel_rail as wr
from derail.vehicle.criteria import nadal_limit

R0, B = 0.43, 0.75
V = 200 / 3.6


def _rot_x(phi):
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _contact_point(s, phi):
    """Where the wheelset's rotation by phi takes the contact point (0, s b, -r0)."""
    return _rot_x(phi) @ np.array([0.0, s * B, -R0])


@pytest.mark.parametrize("s", [-1.0, 1.0])
def test_eq1_displacement_is_the_rotated_contact_point(s):
    yw, phi, yr = 0.004, 0.02, 0.001
    ywr, _ = wr.wheel_rail_displacement(s, yw, 0.0, phi, 0.0, yr, 0.0, R0, B)
    point = _contact_point(s, phi)
    assert ywr == pytest.approx(s * (yw + point[1]) - B - yr, abs=1e-15)
    # the rate is the time derivative of the displacement
    ywd, phd, yrd, h = 0.3, 0.5, -0.1, 1e-6
    _, rate = wr.wheel_rail_displacement(s, yw, ywd, phi, phd, yr, yrd, R0, B)
    up = wr.wheel_rail_displacement(s, yw + ywd * h, 0, phi + phd * h, 0, yr + yrd * h, 0, R0,
                                    B)[0]
    dn = wr.wheel_rail_displacement(s, yw - ywd * h, 0, phi - phd * h, 0, yr - yrd * h, 0, R0,
                                    B)[0]
    assert rate == pytest.approx((up - dn) / (2 * h), rel=1e-6)


@pytest.mark.parametrize("s", [-1.0, 1.0])
def test_eq18_rise_is_the_rotated_contact_point(s):
    zw, phi, height, zg = 0.002, -0.015, 0.0005, 0.0003
    dz, _ = wr.contact_rise(s, zw, 0.0, phi, 0.0, R0, B, height, 0.0, 0.0, zg, 0.0)
    point = _contact_point(s, phi)
    assert dz == pytest.approx(zw + point[2] + R0 - height - zg, abs=1e-15)
    zwd, phd, dhdy, ywr_d, zgd = 0.1, -0.4, 0.3, 0.2, 0.05
    _, rate = wr.contact_rise(s, zw, zwd, phi, phd, R0, B, height, dhdy, ywr_d, zg, zgd)
    h = 1e-6
    up = wr.contact_rise(s, zw + zwd * h, 0, phi + phd * h, 0, R0, B,
                         height + dhdy * ywr_d * h, 0, 0, zg + zgd * h, 0)[0]
    dn = wr.contact_rise(s, zw - zwd * h, 0, phi - phd * h, 0, R0, B,
                         height - dhdy * ywr_d * h, 0, 0, zg - zgd * h, 0)[0]
    assert rate == pytest.approx((up - dn) / (2 * h), rel=1e-6)


def test_eq17_wheel_load_never_pulls():
    assert wr.wheel_load(70e3, 1e9, 1e5, 1e-5, 0.01) == pytest.approx(70e3 - 1e4 - 1e3)
    assert wr.wheel_load(70e3, 1e9, 0.0, 1e-3, 0.0) == 0.0


def test_eq22_25_two_point_share():
    y_jump, ye = 0.006, 0.0004
    assert wr.flange_share(50e3, y_jump - 1e-6, y_jump, ye) == 0.0
    assert wr.flange_share(50e3, y_jump + ye / 4, y_jump, ye) == pytest.approx(12.5e3)
    assert wr.flange_share(50e3, y_jump + 2 * ye, y_jump, ye) == 50e3
    assert wr.flange_share(0.0, y_jump + ye, y_jump, ye) == 0.0
    # y_e = b^2 / (2 r sin gamma) with b = kb (P / cos gamma)^(1/3): grows as P^(2/3)
    g, kb, r = math.radians(70), 1.2e-4, 0.013
    w1 = wr.two_point_width(40e3, g, kb, r, 0.0)
    b1 = kb * (40e3 / math.cos(g)) ** (1 / 3)
    assert w1 == pytest.approx(b1 * b1 / (2 * r * math.sin(g)))
    assert wr.two_point_width(320e3, g, kb, r, 0.0) == pytest.approx(4 * w1)
    assert wr.two_point_width(1.0, g, kb, r, 1e-3) == 1e-3


def test_eq3_classic_creepages_of_a_coned_wheel():
    """Linear creep theory (Wickens; Kalker): a wheel of radius r0 + dr rolling at r0's speed
    creeps -dr/r0 longitudinally; a yawed wheelset creeps -psi along +y (in the contact plane
    on the cone, -psi / cos gamma; eta is outward at each wheel, so -s psi / cos gamma); the
    cone's contact angle gives the spin -sin(gamma) / r."""
    dr, gamma, psi = 0.0004, 0.025, 0.002
    for s in (-1.0, 1.0):
        xi, eta, spin = wr.creepages(s, V, R0, B, dr, gamma, 0.0, 0.0, 0.0, 0.0, 0.0)
        assert xi == pytest.approx(-dr / R0)
        assert eta == 0.0
        assert spin == pytest.approx(-math.sin(gamma) / (R0 + dr))
        _, eta, _ = wr.creepages(s, V, R0, B, 0.0, gamma, psi, 0.0, 0.0, 0.0, 0.0)
        assert eta == pytest.approx(-s * psi / math.cos(gamma))
        # a wheelset moving outward on side s at y' creeps +y'/V there
        _, eta, _ = wr.creepages(s, V, R0, B, 0.0, 0.0, 0.0, s * 0.5, 0.0, 0.0, 0.0)
        assert eta == pytest.approx(0.5 / V)


def _fastsim_args(gamma):
    a_over_n, b_over_n = 1.1e-4, 0.9e-4  # m N^-1/3
    return dict(gamma=gamma, ka=a_over_n, kb=b_over_n, mu=0.25, g=8.2e10, nu=0.28,
                method=L.METHOD_FASTSIM, nx=10, ny=10, rule=L.GRID_ELONGATED, tol=1e-9,
                guess=0.0, ctab=np.zeros(0), branch=0)


@functools.cache
def _small_table():
    """A coarse creep table of one a/b (the patches of ``_fastsim_args``) on both branches:
    the N-T solve is checked against the table it uses, whatever its resolution."""
    from derail.kernels import creep_table as ct

    n = (5, 3, 5)  # 300 grid summations: the plain-Python run builds it in seconds
    tab = np.zeros(ct.table_size(*n, 2, 2))
    for br in (0, 1):
        ct.build_branch(tab, br, *n, 2, 1.1 / 0.9, 1.1 / 0.9 * 1.001, 10, 10,
                        L.GRID_ELONGATED, 6, True)
    return tab


def test_eq9_10_vertical_balance_of_the_patch():
    """N cos gamma + T sin gamma carries the load; without creepage T = 0 and N = P/cos."""
    for gamma in (0.025, math.radians(70)):
        kw = _fastsim_args(gamma)
        n, tx, t, it = wr.normal_tangential(60e3, xi=0.0, eta=0.0, spin=0.0, **kw)
        assert (t, tx, it) == (0.0, 0.0, 1)
        assert n == pytest.approx(60e3 / math.cos(gamma), rel=1e-15)
        n, tx, t, it = wr.normal_tangential(60e3, xi=-1e-3, eta=3e-3, spin=-2.0, **kw)
        assert t != 0.0
        assert n * math.cos(gamma) + t * math.sin(gamma) == pytest.approx(60e3, rel=1e-8)


@pytest.mark.parametrize("tabulated", [False, True])
@pytest.mark.parametrize("gamma", [0.025, math.radians(70)])
@pytest.mark.parametrize("off", [0.0, 1e-4, 1e-2, 0.2])
def test_eq9_10_newton_meets_the_creep_law_within_tolerance(gamma, off, tabulated):
    """From a guess ``off`` away, the returned (N, T) balance the load within the tolerance
    and T is the creep law's at N within it too: |N - P / cos + T_law(N) tan| <= 2 tol P / cos;
    a guess close by costs one creep evaluation on the tread and at most three on the flange.
    The same with the creep law looked up in a table (``kernels/creep_table.py``)."""
    from derail.kernels.creep_table import table_creep_forces
    from derail.kernels.fastsim import creep_forces, patch_grid

    kw = _fastsim_args(gamma)
    kw.update(tol=1e-6, slender=6)
    if tabulated:
        kw["ctab"] = _small_table()
    load, xi, eta, spin = 60e3, -2e-3, 4e-3, -2.1 if gamma > 1 else -0.05
    n_exact = wr.normal_tangential(load, xi=xi, eta=eta, spin=spin,
                                   **{**kw, "tol": 1e-13})[0]
    kw["guess"] = n_exact * (1.0 + off)
    n, tx, t, it = wr.normal_tangential(load, xi=xi, eta=eta, spin=spin, **kw)
    assert abs(n * math.cos(gamma) + t * math.sin(gamma) - load) <= 1e-6 * load
    c = n ** (1.0 / 3.0)
    a, b = kw["ka"] * c, kw["kb"] * c
    gx, gy = patch_grid(a, b, kw["nx"], kw["ny"], kw["rule"], kw["slender"])
    law = (table_creep_forces(kw["ctab"], 0, kw["method"], a, b, n, kw["mu"], kw["g"], kw["nu"],
                              xi, eta, spin) if tabulated else
           creep_forces(kw["method"], a, b, n, kw["mu"], kw["g"], kw["nu"], xi, eta, spin, gx,
                        gy))
    n0 = load / math.cos(gamma)
    assert abs(n - n0 + law[1] * math.tan(gamma)) <= 2e-6 * n0
    assert n == pytest.approx(n_exact, rel=1e-5)
    if off <= 1e-4:
        assert it <= (1 if gamma < 0.1 else 3)


def test_eq9_force_resolution_gives_nadal():
    """Q = N sin gamma - T cos gamma with the flange's creep force saturated at T = mu N
    (pointing down the flange) gives Nadal's Q/P."""
    for deg, mu in ((70.0, 0.25), (65.0, 0.3), (60.0, 0.1)):
        g = math.radians(deg)
        n = 1e5
        q = wr.outward_force(n, mu * n, g)
        p = n * math.cos(g) + mu * n * math.sin(g)
        assert q / p == pytest.approx(nadal_limit(g, mu), rel=1e-12)


@pytest.mark.parametrize("s", [-1.0, 1.0])
def test_eq2_moments_are_r_cross_f(s):
    q, load, tx, rr, gamma, psi, phi = 12e3, 55e3, -3e3, 0.431, 0.04, 0.003, 0.01
    fy, fz, mx, mz = wr.contact_moments(s, q, load, tx, B, rr, gamma, psi, phi)
    assert (fy, fz) == (-s * q, load)
    r = _rot_x(phi) @ np.array([0.0, s * B, -rr])
    r[0] = s * rr * math.tan(gamma) * psi  # the contact point ahead of the centre (Eq. 2)
    m = np.cross(r, np.array([tx, fy, fz]))
    assert mx == pytest.approx(m[0], rel=1e-12)
    assert mz == pytest.approx(m[2], rel=1e-12)


def test_eq19_20_guard_on_the_wheelset():
    par = np.zeros(L.N_PAR)
    par[L.P_R0] = R0
    par[L.P_GUARD_GAP], par[L.P_GUARD_K], par[L.P_GUARD_C] = 0.03, 15e6, 0.0
    par[L.P_GUARD_ARM] = 0.68
    assert wr.guard_on_wheelset(par, -1.0, 0.05, 0.0, 0.0) == (0.0, 0.0, 0.0)  # no guard
    par[L.P_GUARD_ON] = 1.0
    assert wr.guard_on_wheelset(par, -1.0, 0.02, 0.0, 0.0) == (0.0, 0.0, 0.0)  # in the gap
    # the wheelset 10 mm past the gap to the left: the right wheel's flange back meets the
    # guard, which pushes it back right at rail level (r0 below the axle)
    qg, fy, mx = wr.guard_on_wheelset(par, -1.0, 0.04, 0.0, 0.0)
    assert qg == pytest.approx(15e6 * 0.01)
    assert fy == pytest.approx(-qg)
    assert mx == pytest.approx(-R0 * qg)  # (r x F)_x = -z F_y with z = -r0


def test_eq36_rail_balance_and_head_shift():
    """The rail mass is at rest where its spring carries Q with the head shifted by the twist
    y_p = d h0 y_cr P, outward when the load sits outward of the rail's centre line."""
    par = np.zeros(L.N_PAR)
    par[L.P_KRY], par[L.P_CRY], par[L.P_RAIL_D], par[L.P_H0] = 12.6e6, 6.5e3, 2e-6, 0.136
    q, p, ycr = 20e3, 60e3, 0.005
    yp = 2e-6 * 0.136 * ycr * p
    for s, yg in ((-1.0, 0.01), (1.0, -0.02)):
        yr = q / 12.6e6 + yp + s * yg
        assert wr.rail_lateral_force(par, s, yr, s * 0.1, yg, 0.1, ycr, p, q) == pytest.approx(
            0.0, abs=1e-6)
    assert yp > 0
    assert wr.rail_lateral_force(par, 1.0, 0.0, 0.0, 0.0, 0.0, ycr, p, 0.0) > 0  # pulled out


def _table(gamma, kd, y_cr):
    geo = np.zeros((2, L.N_FIELDS, 3))
    geo[:, L.FIELD_GAMMA] = gamma
    geo[:, L.FIELD_KD] = kd
    geo[:, L.FIELD_Y_CR] = y_cr
    return geo


def test_vertical_contact_is_hertz_in_series_with_the_rail():
    """k_v = dP/d(dz) of the Hertz approach delta = kd N^(2/3) seen vertically (P = N cos g,
    dz = delta / cos g), in series with the rail; c_v gives the damping ratio zeta_v."""
    gamma, kd, ps = 0.05, 4.0e-8, 70e3
    par = np.zeros(L.N_PAR)
    par[L.P_ZETA_V], par[L.P_M_WHEEL] = 0.1, 900.0
    kv, cv = wr.vertical_contact(par, _table(gamma, kd, 0.0), 0, 0, 0.0, ps)

    def load_at(dz):
        return (dz * math.cos(gamma) / kd) ** 1.5 * math.cos(gamma)

    dz0 = kd * (ps / math.cos(gamma)) ** (2 / 3) / math.cos(gamma)
    h = dz0 * 1e-6
    assert kv == pytest.approx((load_at(dz0 + h) - load_at(dz0 - h)) / (2 * h), rel=1e-6)
    assert cv == pytest.approx(2 * 0.1 * math.sqrt(kv * 900.0))
    # the rail's compliances add in series (the twist with the load at y_cr)
    par[L.P_RAIL_CZ], par[L.P_RAIL_D] = 2e-10, 3e-6
    kv2, _ = wr.vertical_contact(par, _table(gamma, kd, 0.01), 0, 0, 0.0, ps)
    assert 1 / kv2 == pytest.approx(1 / kv + 2e-10 + 0.01**2 * 3e-6)


def test_contact_state_codes():
    assert wr.contact_state(0.0, 0.0, 0.0, 5.0) == L.CONTACT_AIR
    assert wr.contact_state(1.0, 1.0, 0.0, 0.0) == L.CONTACT_TREAD
    assert wr.contact_state(1.0, 1.0, 0.0, 5.0) == L.CONTACT_TWO_POINT  # tread + guard
    assert wr.contact_state(1.0, 0.5, 0.5, 0.0) == L.CONTACT_TWO_POINT
    assert wr.contact_state(1.0, 0.0, 1.0, 0.0) == L.CONTACT_FLANGE


def test_track_at_wheelset_adds_the_irregularity():
    par = np.zeros(L.N_PAR)
    par[L.P_SPEED], par[L.P_X_X0], par[L.P_X_DX] = V, 0.0, 1.0
    xtab = np.zeros((L.N_XT, 3))
    xtab[L.XT_LAT] = 0.002
    xtab[L.XT_LAT_SLOPE] = 1e-4
    xtab[L.XT_VL] = 0.001
    xtab[L.XT_VR_SLOPE] = -2e-4
    shake = (0.01, 0.2, 0.003, 0.04)
    assert wr.track_at_wheelset(par, xtab, 1.0, *shake) == (0.01, 0.2, 0.0, 0.003, 0.04,
                                                             0.003, 0.04)
    par[L.P_USE_IRR] = 1.0
    yg, ygd, psi, zl, zld, zr, zrd = wr.track_at_wheelset(par, xtab, 1.0, *shake)
    assert (yg, psi, zl, zr) == pytest.approx((0.012, 1e-4, 0.004, 0.003))
    assert (ygd, zld, zrd) == pytest.approx((0.2 + V * 1e-4, 0.04, 0.04 - V * 2e-4))


def test_wheel_contact_resolves_the_static_wheel():
    """One wheel of the built vehicle at rest on its rail: it carries P_s, and the work row
    satisfies both force resolutions of Eq. 9 (P = N cos + T sin, Q = N sin - T cos) on the
    tread, with T from the cone's spin."""
    from derail.run.assembly import build_model

    m = build_model({"duration": 0.1})
    rows = np.zeros((2, L.N_WORK))
    ws = (0.0,) * 8
    out = wr.wheel_contact(m.par, m.geo, m.ctab, m.ps[0], -1.0, ws, (0.0, 0.0),
                           (0.0, 0.0, 0.0, 0.0, 0.0), rows, 1)
    assert not rows[0].any()  # only its own row
    work = rows[1]
    assert out[-1] == L.TABLE_OK
    assert work[L.W_P] == pytest.approx(m.ps[0], rel=1e-6)
    assert work[L.W_CONTACT] == L.CONTACT_TREAD
    g, n, t = work[L.W_GAMMA], work[L.W_NT], work[L.W_T]
    assert t != 0.0
    assert n * math.cos(g) + t * math.sin(g) == pytest.approx(work[L.W_P], rel=1e-5)
    assert work[L.W_Q] == pytest.approx(n * math.sin(g) - t * math.cos(g), rel=1e-9)


@pytest.mark.parametrize("s", [-1.0, 1.0])
def test_the_guide_rises_at_its_own_arm(s):
    """The axle box guide, 0.95 m from the wheelset centre, rises with the wheelset's roll as
    its own point does (s a sin(roll)), not as the wheel's contact point at 0.75 m: with the
    contact point 55 mm down the guide (50 mm clearance) is 5 mm into the head's top at no
    roll (k 5 mm); a roll that lifts its side by (0.95 - 0.75) sin(0.05) = 10 mm more
    clears it, one that lowers it by as much puts it 15 mm deep, against the field face
    (deeper than it is past the gap, 10 mm)."""
    par = np.zeros(L.N_PAR)
    par[L.P_GUIDE_ON], par[L.P_GUIDE_GAP], par[L.P_GUIDE_CLEAR] = 1.0, 0.2, 0.05
    par[L.P_GUIDE_K], par[L.P_GUIDE_MU], par[L.P_SLIP_V] = 2e8, 0.25, 0.02
    par[L.P_GUIDE_ARM], par[L.P_ROLL_ARM], par[L.P_HEAD_W], par[L.P_R0] = 0.95, 0.75, 0.067, 0.43
    work = np.zeros((L.N_WHEEL, L.N_WORK))
    ywr, dz0 = -0.21, -0.055  # 10 mm inward past the gap, the contact point 55 mm down

    def press(roll):
        out = wr.guide_on_wheel(par, s, ywr, 0.0, dz0, 0.0, 0.0, roll, 0.0, work, 0)
        return out[1], out[4], work[0, L.W_GUIDE]  # F_z on the wheelset, on the rail, size

    fz, q, size = press(0.0)
    assert size == pytest.approx(2e8 * 0.005) and q == 0.0  # on the top, not sliding
    lift = 0.05 * s  # the roll that lifts this side: s sin(roll) > 0
    assert press(lift)[2] == 0.0
    fz_deep, q_deep, size_deep = press(-lift)
    assert q_deep == pytest.approx(-2e8 * 0.01) and size_deep == pytest.approx(2e8 * 0.01)


@pytest.mark.parametrize("s", [-1.0, 1.0])
def test_a_guard_with_a_top_carries_the_wheelset_at_its_arm(s):
    """Riding on a guard's top (the flange tip less deep below it than the flange back is
    past its face): an upward force k dv and its roll moment s a cos(roll) k dv about the
    wheelset centre, at the guard's arm a; no lateral force; climbed over once the tip is
    above the top."""
    par = np.zeros(L.N_PAR)
    par[L.P_GUARD_GAP], par[L.P_GUARD_H], par[L.P_GUARD_W] = 0.01, 0.05, 0.03
    par[L.P_GUARD_K], par[L.P_GUARD_ARM], par[L.P_H_END] = 1e8, 0.68, 0.03
    roll, dz0 = 0.04, 0.075  # the tip 5 mm below the top: dv = 0.05 + 0.03 - 0.075
    y_track = -s * 0.03  # the flange back 20 mm past the guard's face: pen 0.02 > dv
    qg, fy, fz, mx = wr.guard_with_top(par, s, y_track, roll, dz0, 0.0, 1.0, 2.0, 3.0)
    p = 1e8 * 0.005
    assert (qg, fy) == (0.0, 0.0) and fz == pytest.approx(p)
    assert mx == pytest.approx(s * 0.68 * math.cos(roll) * p)
    assert wr.guard_with_top(par, s, y_track, roll, 0.081, 0.0, 1.0, 2.0, 3.0) == (
        0.0, 0.0, 0.0, 0.0)  # the tip above the top: climbed over
