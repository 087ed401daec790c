"""Contact after the flange tip has passed its rail (docs/post-derailment.md), and the axle
boxes' L-shaped guides.

A wheel beyond the contact tables (its y_wr past the last row, outward, or past the first,
inward) meets the rail head as a rectangle seen from the wheel's frame, and the track bed as a
plane ``depth`` below the rail top:

* outward, while the flange tip is over the head (y_wr below ``edge_out``): the tip stands on
  the head's top (the vertical contact spring of the tread, Coulomb friction across the head),
  or, when it is lower than the top by more than it is inside the head's field edge, it has come
  from the field side and presses the head's field face (a face spring and damper, Coulomb
  friction along it), its tip on the bed if it has reached it;
* inward, while the wheel's field-side rim is over the head (y_wr above ``edge_in``): the tread
  on the head is the tables' own contact (returned as not handled), unless the wheel is lower
  than the top by more than it is inside the head's gauge edge: then its rim presses the
  head's gauge face, its flange tip on the bed if it has reached it;
* past either edge: the flange tip, the wheel's lowest point, on the bed (stiffness, damping,
  Coulomb friction against the bed's own motion, the track's).

Which of top and face a wheel inside the head's rectangle meets is decided by the smaller of
its two penetrations, as for a point in a box: no state is kept, so a wheel that has left its
rail comes back over it, or is held by it, by the same rule. A wheel within the tables' range
but sunk below the rail top (``SUNK``) has come from beside the head: it presses the nearer
face. Coulomb friction is regularised
as mu N tanh(v / slip_v). Heights are the tables' rigid heights of the wheel's contact point
above its static position, less the static compression p_s / k_v, as ``wheel_rail`` measures
a wheel's lift.
"""

import math
from collections import namedtuple

from ._jit import kernel
from .layout import (
    CONTACT_AIR,
    CONTACT_BED,
    CONTACT_FACE,
    CONTACT_HEAD,
    P_BED_C,
    P_BED_HEIGHT,
    P_BED_K,
    P_BED_MU,
    P_BW,
    P_CV,
    P_EDGE_IN,
    P_EDGE_OUT,
    P_FACE_C,
    P_FACE_K,
    P_GUIDE_C,
    P_GUIDE_CLEAR,
    P_GUIDE_GAP,
    P_GUIDE_K,
    P_GUIDE_MU,
    P_H_END,
    P_H_START,
    P_HEAD_W,
    P_KV,
    P_MU,
    P_R0,
    P_RIM_Y,
    P_SLIP_V,
    P_TIP_R,
    P_TIP_Y,
    P_Y_TABLE_END,
    P_Y_TABLE_START,
)


@kernel
def sliding(v, v_reg):
    """Coulomb friction's share of mu N at sliding speed ``v``: tanh(v / v_reg), the sign of
    v once |v| is a few v_reg."""
    return math.tanh(v / v_reg)


@kernel
def on_bed(par, eps0, dz0, dzd0, v_bed):
    """The flange tip over the bed: (contact code, vertical force on the wheel, outward
    friction force of the wheel on the bed, lift)."""
    gap = dz0 - par[P_BED_HEIGHT] - eps0
    if gap >= 0.0:
        return CONTACT_AIR, 0.0, 0.0, gap
    p = -par[P_BED_K] * gap - par[P_BED_C] * dzd0
    if p <= 0.0:
        return CONTACT_BED, 0.0, 0.0, 0.0
    return CONTACT_BED, p, par[P_BED_MU] * p * sliding(v_bed, par[P_SLIP_V]), 0.0


@kernel
def face_force(k, c, depth, rate, mu, dzd0, v_reg):
    """A face pressed ``depth`` deep at ``rate`` (its growth): (normal force, vertical friction
    on the wheel against its vertical motion dzd0)."""
    f = k * depth + c * rate
    if f <= 0.0:
        return 0.0, 0.0
    return f, -mu * f * sliding(dzd0, v_reg)


#: m: a wheel inside the tables' range this far below the rail top has come from beside the
#: head (a contact spring is never pressed so deep: the static 0.06 mm, a few mm in impacts)
SUNK = 0.02


@kernel
def past_tables(par, ywr, dz0):
    """The wheel's contact is not the tables': its y_wr is past their range, or it is SUNK
    below the rail top beside the head."""
    if ywr > par[P_Y_TABLE_END] or ywr < par[P_Y_TABLE_START]:
        return True
    return dz0 < par[P_H_START] - SUNK


#: what ``off_rail`` finds at a wheel past its tables: whether it handled the wheel (False:
#: the tread is on the head, the tables' own contact), the contact code (CONTACT_*), the
#: outward force on the rail [N], the vertical force on the wheel [N], the outward force of
#: the wheel on what it touches [N], the contact's lateral arm from the wheelset centre [m],
#: its radius below the axle [m], the wheel's lift [m] and the bed's force [N]
OffRail = namedtuple("OffRail", ("handled", "code", "q_rail", "load", "q_wheel", "arm",
                                 "radius", "lift", "f_bed"))


@kernel
def off_rail(par, p_static, ywr, ywr_d, dz0, dzd0, v_bed):
    """Wheel past its contact tables (module docstring). ``ywr``, ``ywr_d``: its outward
    displacement from its rail and rate; ``dz0``, ``dzd0``: the rise of its contact point above
    its static position (rigid height 0) and rate; ``v_bed``: its outward sliding speed over
    the bed. Returns an ``OffRail`` (its fields say what each is). Not handled: the tread is
    on the head, the tables' own contact."""
    eps0 = p_static / par[P_KV]
    mu = par[P_MU]
    vr = par[P_SLIP_V]
    arm = par[P_BW] + par[P_TIP_Y]
    rr = par[P_TIP_R]
    if ywr > par[P_Y_TABLE_END]:
        dl = par[P_EDGE_OUT] - ywr
        if dl > 0.0:
            gap = dz0 - par[P_H_END] - eps0
            if gap >= 0.0:
                return OffRail(True, CONTACT_AIR, 0.0, 0.0, 0.0, arm, rr, gap, 0.0)
            if -gap <= dl:  # standing on the head's top
                p = -par[P_KV] * gap - par[P_CV] * dzd0
                if p <= 0.0:
                    return OffRail(True, CONTACT_HEAD, 0.0, 0.0, 0.0, arm, rr, 0.0, 0.0)
                q = mu * p * sliding(ywr_d, vr)
                return OffRail(True, CONTACT_HEAD, q, p, q, arm, rr, 0.0, 0.0)
            f, fz = face_force(par[P_FACE_K], par[P_FACE_C], dl, -ywr_d, mu, dzd0, vr)
            _, p, q, lift = on_bed(par, eps0, dz0, dzd0, v_bed)  # and its tip on the bed
            return OffRail(True, CONTACT_FACE, -f, fz + p, q - f, arm, rr, lift, p)
    elif ywr >= par[P_Y_TABLE_START]:  # sunk beside the head within the tables' range
        out = par[P_EDGE_OUT] - ywr
        inn = ywr - par[P_EDGE_IN]
        _, p, q, lift = on_bed(par, eps0, dz0, dzd0, v_bed)
        if out < inn:  # nearer the field face
            f, fz = face_force(par[P_FACE_K], par[P_FACE_C], out, -ywr_d, mu, dzd0, vr)
            return OffRail(True, CONTACT_FACE, -f, fz + p, q - f, arm, rr, lift, p)
        f, fz = face_force(par[P_FACE_K], par[P_FACE_C], inn, ywr_d, mu, dzd0, vr)
        return OffRail(True, CONTACT_FACE, f, fz + p, q + f, par[P_BW] + par[P_RIM_Y],
                       par[P_R0], lift, p)
    else:
        dl = ywr - par[P_EDGE_IN]
        if dl > 0.0:
            gap = dz0 - par[P_H_START] - eps0
            if -gap <= dl:
                return OffRail(False, CONTACT_AIR, 0.0, 0.0, 0.0, arm, rr, 0.0, 0.0)
            f, fz = face_force(par[P_FACE_K], par[P_FACE_C], dl, ywr_d, mu, dzd0, vr)
            _, p, q, lift = on_bed(par, eps0, dz0, dzd0, v_bed)
            return OffRail(True, CONTACT_FACE, f, fz + p, q + f, par[P_BW] + par[P_RIM_Y],
                           par[P_R0], lift, p)
    code, p, q, lift = on_bed(par, eps0, dz0, dzd0, v_bed)
    return OffRail(True, code, 0.0, p, q, arm, rr, lift, p)


@kernel
def guide(par, ywr, ywr_d, dz0, dzd0):
    """The L-shaped guide on this wheel's axle box, outside the wheel: its lowest point
    ``guide_clear`` above the rail top at rest and ``guide_gap`` from the head's field face with
    the wheelset centred. It meets the head once the wheelset has moved inward from this rail
    by more than the gap with the guide below the rail top: against the field face (a stop),
    or on the top if it is less deep than it is over the head (it rides over; past the head's
    width it has crossed the rail and holds nothing). Returns (outward
    force on the rail, vertical force on the wheelset, the force's size)."""
    dl = -par[P_GUIDE_GAP] - ywr
    dv = -(dz0 + par[P_GUIDE_CLEAR])
    if dl <= 0.0 or dv <= 0.0 or dl >= par[P_HEAD_W]:
        return 0.0, 0.0, 0.0
    vr = par[P_SLIP_V]
    if dv <= dl:  # riding on the head's top
        p = par[P_GUIDE_K] * dv - par[P_GUIDE_C] * dzd0
        if p <= 0.0:
            return 0.0, 0.0, 0.0
        q = par[P_GUIDE_MU] * p * sliding(ywr_d, vr)
        return q, p, math.hypot(p, q)
    f, fz = face_force(par[P_GUIDE_K], par[P_GUIDE_C], dl, -ywr_d, par[P_GUIDE_MU], dzd0, vr)
    return -f, fz, math.hypot(f, fz)
