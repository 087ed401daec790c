"""The track's curve under a car, in the car's track-following frame (issue 52).

A curve along the line is the shape u(s): 0 on the straight, rising linearly over the entry
transition (a clothoid: the curvature linear in s, the cant ramped with it) from par[P_CURVE_S1]
to P_CURVE_S2, 1 in the curve's body up to P_CURVE_S3, falling over the exit transition to 0 at
P_CURVE_S4 (S1 = S2 = -inf: the run starts in the body; S3 = S4 = inf: it never ends). The
curvature is kappa(s) = P_CURVE_KAPPA u(s) (signed as yaw: a left-hand curve positive), the
track plane's roll phi(s) = P_CURVE_ROLL u(s) (signed as roll: the left rail up positive).

Each car is written in one frame that follows the track (``car_frame``): its origin runs
along the centreline at the car's centre at V, its heading the track's there, its roll the
cant averaged over the car's wheelsets' span (a mean keeps the frame's roll acceleration
finite where a linear ramp begins or ends). In that frame every body moves by small
displacements; the frame's motion loads each of them by its inertia:

- the specific force of gravity and the frame's centripetal acceleration V^2 kappa, resolved
  into the frame's lateral and normal axes;
- the frame's yaw acceleration V^2 kappa' and roll acceleration phi'' at the body's place
  (x_b along the car, z_b above the rail plane): laterally -(V^2 kappa' x_b - phi'' z_b), and
  the moments -I_z V^2 kappa' and -I_x phi''.

Left out: the frame's rotation rates' centrifugal and Coriolis terms (about 1e-3 of g on a
200 mm ramp over 300 m at 300 km/h), the centreline's rise when the cant is given by raising
the outer rail (here the plane rolls about the centreline).

The track under wheelset j, at x_j from the car's centre, is then a geometry relative to the
frame (``curve_at_wheelset``): the centreline's lateral place there (the versine,
integral over (x_j - u) kappa), its heading (integral of kappa), and the rails' roll against
the frame's (the transitions' twist), each with its rate; the wheelset's longitudinal and spin
creepages take the frame's yaw rate V kappa_c on top of the wheelset's own (the rolling-radius
difference a curve asks of the wheels, b / R). Nothing here raises.
"""

import math

from ._jit import inline_kernel, kernel
from .layout import (
    BQ_ROLL,
    BQ_Y,
    BQ_YAW,
    BQ_Z,
    N_BODY,
    N_DOF,
    P_CURVE_GN0,
    P_CURVE_HALF_BASE,
    P_CURVE_KAPPA,
    P_CURVE_ROLL,
    P_CURVE_ROUND,
    P_CURVE_S1,
    P_CURVE_S2,
    P_CURVE_S3,
    P_CURVE_S4,
    P_GRAVITY,
    P_L0,
    P_L3,
    P_SPEED,
)

#: what ``car_frame`` gives when the track is straight: the frame of straight track
STRAIGHT = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


@inline_kernel
def _ramp(par, s):
    """u(s) of the straight-sided shape (the ramps' kinks unrounded) and its slope."""
    if s <= par[P_CURVE_S1]:
        return 0.0, 0.0
    if s < par[P_CURVE_S2]:
        m = 1.0 / (par[P_CURVE_S2] - par[P_CURVE_S1])
        return (s - par[P_CURVE_S1]) * m, m
    if s <= par[P_CURVE_S3]:
        return 1.0, 0.0
    if s < par[P_CURVE_S4]:
        m = 1.0 / (par[P_CURVE_S4] - par[P_CURVE_S3])
        return (par[P_CURVE_S4] - s) * m, -m
    return 0.0, 0.0


@inline_kernel
def _kink(par, k):
    """Breakpoint k's place and the slope of u before and after it."""
    bp = par[P_CURVE_S1 + k]
    if k == 0 or k == 1:
        m = 1.0 / (par[P_CURVE_S2] - par[P_CURVE_S1])
        return bp, (0.0, m) if k == 0 else (m, 0.0)
    m = -1.0 / (par[P_CURVE_S4] - par[P_CURVE_S3])
    return bp, (0.0, m) if k == 2 else (m, 0.0)


@kernel
def curve_shape_slope(par, s):
    """(u(s), du/ds): 0 on the straight, 1 in the curve's body, linear over the transitions,
    each kink rounded by a parabola over +-P_CURVE_ROUND (the rail's bending length: the
    rail cannot follow a kink in its support's level), so that u' is continuous."""
    u, du = _ramp(par, s)
    h = par[P_CURVE_ROUND]
    if h > 0.0:
        for k in range(4):
            bp, (ma, mb) = _kink(par, k)
            if bp - h < s < bp + h:
                w = s - bp + h
                # the line before the kink, bent by a parabola to the line after it
                u = (u if s <= bp else u - mb * (s - bp) + ma * (s - bp)) + (
                    (mb - ma) * w * w / (4.0 * h))
                du = ma + (mb - ma) * w / (2.0 * h)
    return u, du


@kernel
def curve_shape(par, s):
    """u(s) (``curve_shape_slope``; the kernels call that one)."""
    return curve_shape_slope(par, s)[0]


@kernel
def curve_slope(par, s):
    """du/ds (``curve_shape_slope``)."""
    return curve_shape_slope(par, s)[1]


@kernel
def shape_integrals(par, sa, sb, target):
    """(integral of u, integral of (target - s) u) over s from sa to sb, exact: u is linear
    or quadratic between the breakpoints and their roundings' ends, so the integrands are at
    most cubic there, which Simpson's rule integrates exactly."""
    lo = min(sa, sb)
    hi = max(sa, sb)
    h = par[P_CURVE_ROUND]
    i1 = 0.0
    i2 = 0.0
    p0 = lo
    for k in range(13):
        p1 = hi
        if k < 12:
            bp = par[P_CURVE_S1 + k // 3] + (k % 3 - 1) * h
            if not (p0 < bp < hi):
                continue
            p1 = bp
        w = p1 - p0
        pm = 0.5 * (p0 + p1)
        u0 = curve_shape_slope(par, p0)[0]
        u1 = curve_shape_slope(par, p1)[0]
        um = curve_shape_slope(par, pm)[0]
        i1 += w / 6.0 * (u0 + 4.0 * um + u1)
        i2 += w / 6.0 * ((target - p0) * u0 + 4.0 * (target - pm) * um + (target - p1) * u1)
        p0 = p1
    if sb < sa:
        return -i1, -i2
    return i1, i2


@kernel
def car_centre(par, t):
    """(s_c, half span): the car's centre along the line at t, midway between its first and
    last wheelsets, and half their distance."""
    return (par[P_SPEED] * t - 0.5 * (par[P_L0] + par[P_L3]),
            0.5 * (par[P_L3] - par[P_L0]))


@kernel
def car_frame(par, t):
    """The car's frame at t: (s_c, kappa_c, alpha_z, phi_f, phi_f', phi_f'', a_lat, g_n):
    the car's centre along the line, the curvature there, the frame's yaw acceleration
    V^2 kappa', its roll (the cant's mean over the wheelsets' span), roll rate and roll
    acceleration, the lateral specific force every body of the car feels in the frame (left
    positive: the centripetal acceleration's and gravity's) and the specific force pressing
    it onto the frame's plane."""
    v = par[P_SPEED]
    g = par[P_GRAVITY]
    sc, half = car_centre(par, t)
    u, du = curve_shape_slope(par, sc)
    kappa = par[P_CURVE_KAPPA] * u
    alpha = v * v * par[P_CURVE_KAPPA] * du
    rb = par[P_CURVE_ROLL]
    i1, _ = shape_integrals(par, sc - half, sc + half, 0.0)
    roll = rb * i1 / (2.0 * half)
    ahead = curve_shape_slope(par, sc + half)
    behind = curve_shape_slope(par, sc - half)
    roll_rate = v * rb * (ahead[0] - behind[0]) / (2.0 * half)
    roll_acc = v * v * rb * (ahead[1] - behind[1]) / (2.0 * half)
    cr = math.cos(roll)
    sr = math.sin(roll)
    a_lat = -v * v * kappa * cr - g * sr
    g_n = g * cr - v * v * kappa * sr
    return sc, kappa, alpha, roll, roll_rate, roll_acc, a_lat, g_n


@kernel
def curve_at_wheelset(par, t, x_along, frame):
    """The track under the wheelset at ``x_along`` on the line, against the car's ``frame``
    (``car_frame``) at t: (y, y', psi, dz, dz'): the centreline's lateral place in the frame
    and its rate, its heading, and the rise of the left rail (the right one's is -dz) that
    rolls the rails by their cant less the frame's, and its rate."""
    v = par[P_SPEED]
    sc, kappa_c = frame[0], frame[1]
    x = x_along - sc
    i1, i2 = shape_integrals(par, sc, x_along, x_along)
    kb = par[P_CURVE_KAPPA]
    psi = kb * i1
    y = kb * i2
    yd = v * (psi - x * kappa_c)
    u, du = curve_shape_slope(par, x_along)
    roll = par[P_CURVE_ROLL] * u - frame[3]
    roll_d = v * par[P_CURVE_ROLL] * du - frame[4]
    half = par[P_CURVE_HALF_BASE]
    return y, yd, psi, half * math.sin(roll), half * math.cos(roll) * roll_d


@kernel
def shaking_in_frame(par, frame, sh):
    """The ground's motion ``sh`` (lateral, its rate, vertical, its rate), given in the plane
    of the curve's body (``derail.track.curve.Curve.in_track_plane``), turned into the car's
    frame, rolled by phi_f less the body's cant (an identity in the body)."""
    d = frame[3] - par[P_CURVE_ROLL]
    dd = frame[4]
    c = math.cos(d)
    s = math.sin(d)
    lat, lat_v, ver, ver_v = sh
    return (c * lat + s * ver, c * lat_v + s * ver_v + dd * (-s * lat + c * ver),
            -s * lat + c * ver, -s * lat_v + c * ver_v - dd * (c * lat + s * ver))


@kernel
def frame_accelerations(par, frame, body_ref, body_dof, minv, dydt):
    """Add to the accelerations in ``dydt`` (a car's N_STATE) what the frame's motion gives
    each body per unit of its mass or inertia (the bodies, not the rail masses, which are
    held to the ground): laterally a_lat - V^2 kappa' x_b + phi'' z_b, normal to the plane
    the specific force's change since t = 0 (the statics' weights carry P_CURVE_GN0), in
    roll -phi'' and in yaw -V^2 kappa'. A frozen DOF (minv 0) takes none."""
    alpha = frame[2]
    roll_acc = frame[5]
    a_lat = frame[6]
    dg = frame[7] - par[P_CURVE_GN0]
    for b in range(N_BODY):
        d = body_dof[b, BQ_Y]
        if d >= 0 and minv[d] != 0.0:
            dydt[N_DOF + d] += a_lat - alpha * body_ref[b, 0] + roll_acc * body_ref[b, 2]
        d = body_dof[b, BQ_Z]
        if d >= 0 and minv[d] != 0.0:
            dydt[N_DOF + d] -= dg
        d = body_dof[b, BQ_ROLL]
        if d >= 0 and minv[d] != 0.0:
            dydt[N_DOF + d] -= roll_acc
        d = body_dof[b, BQ_YAW]
        if d >= 0 and minv[d] != 0.0:
            dydt[N_DOF + d] -= alpha
