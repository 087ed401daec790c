"""What a run records and decides at each coarse step (MODEL section 12): the step's size
(fine in flange, two-point or guard contact and around a landing), the indirect indices, each
wheel's climb, the side lift (rocking) and the safety margins, and the derailment test with its
mode (jumping, mounting, overturning). Called by the run loop of ``kernels.train``."""


from ._jit import inline_kernel
from .layout import (
    CB0,
    CB_ROLL,
    CONTACT_BED,
    CONTACT_FACE,
    CONTACT_FLANGE,
    CONTACT_HEAD,
    CONTACT_TWO_POINT,
    CRITERION_LIFT,
    H_IMPACT,
    H_LIFT_BEFORE,
    H_LOAD_T,
    H_T,
    I_LANDING_STEPS,
    I_MARGIN_CLIMB,
    I_MARGIN_LIFT,
    I_MARGIN_ROLL,
    I_SIDE_LIFT_RIGHT,
    I_SIDE_LIFTED_TIME_RIGHT,
    IMPACT_STEPS,
    IX_BED_MAX,
    IX_LIFT,
    IX_P_MAX,
    IX_QP,
    IX_QP15,
    IX_UNLOAD,
    IX_YWR,
    LANDING_STEPS,
    MODE_JUMPING,
    MODE_LIFT,
    MODE_MOUNTING,
    MODE_NONE,
    MODE_OVERTURNING,
    N_WHEEL,
    N_WHEELSET,
    OVERTURN_NONE,
    OVERTURN_ROLL,
    P_CRITERION,
    P_JUMP_LOAD,
    P_LIFT_LIMIT,
    P_ROLL_LIMIT,
    P_Y_JUMP,
    P_Y_MODE,
    P_Y_TIP,
    W_BED,
    W_CONTACT,
    W_GUIDE,
    W_LIFT,
    W_P,
    W_Q,
    W_QG,
    W_YWR,
)


@inline_kernel
def needs_fine_step(work):
    """A coarse step is refined while any wheel has flange, two-point or guard contact, or
    (after a derailment) stands on a rail head, presses its side, or is on the bed, or an
    axle box's guide touches a rail."""
    for i in range(work.shape[0]):
        c = work[i, W_CONTACT]
        if c == CONTACT_TWO_POINT or c == CONTACT_FLANGE or work[i, W_QG] > 0.0:
            return True
        if c == CONTACT_HEAD or c == CONTACT_FACE or c == CONTACT_BED or work[i, W_GUIDE] > 0.0:
            return True
    return False


@inline_kernel
def landing_ahead(work, hist, info):
    """True when a wheel in the air, its lift falling as it fell over the last coarse step,
    reaches its rail within LANDING_STEPS coarse steps, and for IMPACT_STEPS coarse steps after
    a wheel has touched down (MODEL section 12: the fine step is taken before a landing's
    contact is made, not after, and holds through the impact). Keeps each wheel's lift and
    impact countdown for the next call, and counts the refined steps (I_LANDING_STEPS)."""
    ahead = False
    for i in range(work.shape[0]):
        lift = work[i, W_LIFT]
        before = hist[i, H_LIFT_BEFORE]
        fall = before - lift
        if lift > 0.0 and fall > 0.0 and lift <= LANDING_STEPS * fall:
            ahead = True
        if before > 0.0 and lift <= 0.0:
            hist[i, H_IMPACT] = IMPACT_STEPS
        if hist[i, H_IMPACT] > 0.0:
            hist[i, H_IMPACT] -= 1.0
            ahead = True
        hist[i, H_LIFT_BEFORE] = lift
    if ahead:
        info[I_LANDING_STEPS] += 1.0
    return ahead


@inline_kernel
def update_indices(work, ps, ring, k_abs, indices):
    """The indirect indices of every wheel (IX_* slots) with this step's values: largest Q/P,
    largest Q/P held over the ring's length (QP_HOLD), largest unloading 1 - P/P_s, lift and
    y_wr. ``ring`` keeps each wheel's last Q/P values; ``k_abs`` is the coarse step's index."""
    n_ring = ring.shape[1]
    pos = k_abs % n_ring
    for i in range(N_WHEEL):
        p = work[i, W_P]
        qp = work[i, W_Q] / p if p > 1.0 else 0.0
        ring[i, pos] = qp
        held = ring[i, 0]
        for k in range(1, n_ring):
            held = min(held, ring[i, k])
        indices[i, IX_QP] = max(indices[i, IX_QP], qp)
        indices[i, IX_QP15] = max(indices[i, IX_QP15], held)
        indices[i, IX_UNLOAD] = max(indices[i, IX_UNLOAD], 1.0 - p / ps[i])
        indices[i, IX_LIFT] = max(indices[i, IX_LIFT], work[i, W_LIFT])
        indices[i, IX_YWR] = max(indices[i, IX_YWR], work[i, W_YWR])
        indices[i, IX_P_MAX] = max(indices[i, IX_P_MAX], p)
        indices[i, IX_BED_MAX] = max(indices[i, IX_BED_MAX], work[i, W_BED])


@inline_kernel
def update_peak_load(work, indices):
    """The largest wheel load also at the start of every fine step (a landing's impact lasts
    a few milliseconds)."""
    for i in range(work.shape[0]):
        indices[i, IX_P_MAX] = max(indices[i, IX_P_MAX], work[i, W_P])
        indices[i, IX_BED_MAX] = max(indices[i, IX_BED_MAX], work[i, W_BED])


@inline_kernel
def update_climb(work, hist, y_jump, y_mode, dt):
    """Each wheel's climb (MODEL section 12): the integral of its load and the time it spends
    between the flange take-over y_J and y_mode (two thirds of the flange height), restarted
    whenever it is back on its tread."""
    for i in range(N_WHEEL):
        ywr = work[i, W_YWR]
        if ywr <= y_jump:
            hist[i, H_LOAD_T] = 0.0
            hist[i, H_T] = 0.0
        elif ywr <= y_mode:
            hist[i, H_LOAD_T] += work[i, W_P] * dt
            hist[i, H_T] += dt


@inline_kernel
def climb_load(work, hist, ps, i):
    """Wheel i's mean load over its climb as a share of P_s (its load now if it crossed the
    climb within one step)."""
    if hist[i, H_T] > 0.0:
        return hist[i, H_LOAD_T] / hist[i, H_T] / ps[i]
    return work[i, W_P] / ps[i]


@inline_kernel
def overturning(y, par):
    """OVERTURN_ROLL once the car body has rolled past the angle at which its CG passes over
    the lower rail, else OVERTURN_NONE (MODEL section 12). A whole side lifted is rocking,
    not overturning (``update_rocking``)."""
    if abs(y[CB0 + CB_ROLL]) > par[P_ROLL_LIMIT]:
        return OVERTURN_ROLL
    return OVERTURN_NONE


@inline_kernel
def update_rocking(work, par, info, dt):
    """The side lift (MODEL section 12), an indirect index: per side the largest lift of its
    lowest wheel and the time every wheel of the side spent above the flange height (the car
    rocked once that time is above 0: ``layout.rocked``)."""
    for side in range(2):
        low = work[side, W_LIFT]
        for j in range(1, N_WHEELSET):
            low = min(low, work[2 * j + side, W_LIFT])
        info[I_SIDE_LIFT_RIGHT + side] = max(info[I_SIDE_LIFT_RIGHT + side], low)
        if low > par[P_LIFT_LIMIT]:
            info[I_SIDE_LIFTED_TIME_RIGHT + side] += dt


@inline_kernel
def update_margins(y, work, par, info):
    """The safety margins (info[I_MARGIN_*], layout.MARGIN_NAMES), the largest so far: each
    quantity derailment() tests against its threshold, as a share of that threshold, so that
    a run is safe while all stay at or below 1. Never negative (a wheel away from its flange
    has y_wr < 0)."""
    climb = 0.0
    lift = 0.0
    for i in range(N_WHEEL):
        climb = max(climb, work[i, W_YWR] / par[P_Y_TIP])
        lift = max(lift, work[i, W_LIFT] / par[P_LIFT_LIMIT])
    info[I_MARGIN_CLIMB] = max(info[I_MARGIN_CLIMB], climb)
    info[I_MARGIN_ROLL] = max(info[I_MARGIN_ROLL], abs(y[CB0 + CB_ROLL]) / par[P_ROLL_LIMIT])
    info[I_MARGIN_LIFT] = max(info[I_MARGIN_LIFT], lift)


@inline_kernel
def update_records(y, work, hist, ps, par, ring, indices, info, t, dt, derailed):
    """What each coarse step records: the climbs, the indirect indices, the margins and,
    until a derailment, the side lift."""
    update_climb(work, hist, par[P_Y_JUMP], par[P_Y_MODE], dt)
    update_indices(work, ps, ring, int(round(t / dt)), indices)
    update_margins(y, work, par, info)
    if not derailed:
        update_rocking(work, par, info, dt)


@inline_kernel
def derailment(y, work, hist, ps, par):
    """(wheel, MODE_*, climb load share, OVERTURN_*) of a derailment at this step, or
    (-1, MODE_NONE, 0, OVERTURN_NONE). Overturning first (the tables no longer hold once the
    car rolls over); then the first wheel whose flange tip has passed its rail's crown
    (y_wr > y_tip): jumping if it carried less than P_JUMP_LOAD of its static load over its
    climb, mounting if more; with the lift criterion also a wheel above the flange height."""
    kind = overturning(y, par)
    if kind != OVERTURN_NONE:
        worst = 0
        for i in range(1, N_WHEEL):
            if work[i, W_LIFT] > work[worst, W_LIFT]:
                worst = i
        return worst, MODE_OVERTURNING, 0.0, kind
    for i in range(N_WHEEL):
        if work[i, W_YWR] > par[P_Y_TIP]:
            share = climb_load(work, hist, ps, i)
            mode = MODE_JUMPING if share < par[P_JUMP_LOAD] else MODE_MOUNTING
            return i, mode, share, OVERTURN_NONE
        if par[P_CRITERION] == CRITERION_LIFT and work[i, W_LIFT] > par[P_LIFT_LIMIT]:
            return i, MODE_LIFT, climb_load(work, hist, ps, i), OVERTURN_NONE
    return -1, MODE_NONE, 0.0, OVERTURN_NONE
