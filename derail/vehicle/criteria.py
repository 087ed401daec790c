"""Derailment criteria shared by every model and study.

Nadal (1908): a wheel climbs its flange once the ratio of lateral force to wheel load exceeds

    Q/P = (tan gamma - mu) / (1 + mu tan gamma)

at the flange angle gamma with the friction coefficient mu (the flange's lateral creep
saturated, pointing down the flange).

Direct derailment and its mode (MODEL section 12): a wheel is off its rail once its flange
tip has passed the rail's crown (y_wr > y_tip). The mode comes from the wheel's history, not
from the instant it crosses: over its climb, from the flange take-over y_J until it has risen
CLIMB_HEIGHT_SHARE of the flange height, a wheel that carried less than JUMP_LOAD_SHARE of its
static load on average jumped (it was lifted or nearly unloaded when its flange reached the
rail); one that carried more mounted (it climbed its flange in contact). Overturning is a third
outcome: the car body rolled past the angle at which its CG passes over the lower rail. All
wheels of one side above the flange height is the car rocking, not an outcome: the run goes
on, and a derailment that it preceded is flagged rocking.
"""

from __future__ import annotations

import math

#: the mode rule's load threshold, as a share of the wheel's static load (MODEL section 12)
JUMP_LOAD_SHARE = 0.5
#: the climb over which the mode is judged ends at this share of the flange height
CLIMB_HEIGHT_SHARE = 2.0 / 3.0


def nadal_limit(flange_angle: float, mu: float) -> float:
    """Nadal's limit Q/P [-] at the flange angle [rad] and friction coefficient [-]."""
    tg = math.tan(flange_angle)
    return (tg - mu) / (1.0 + mu * tg)


def overturning_roll(half_contact_spacing: float, cg_height: float) -> float:
    """Car-body roll [rad] at which a CG at ``cg_height`` above rail level, rolling about the
    lower rail ``half_contact_spacing`` from the centre line, passes over that rail."""
    return math.atan2(half_contact_spacing, cg_height)


def climb_end(tables) -> float:
    """y_wr [m] at which the flange's rigid contact height first reaches CLIMB_HEIGHT_SHARE of
    the flange height (the rigid height at y_tip), past the take-over y_J."""
    import numpy as np

    fl = tables.branches["flange"]
    reach = (tables.y_wr > tables.y_jump) & (fl["height"] >= CLIMB_HEIGHT_SHARE
                                             * tables.height_tip)
    k = np.flatnonzero(reach)
    return float(tables.y_wr[k[0]]) if k.size else float(tables.y_tip)
