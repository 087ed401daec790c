"""Derailment criteria shared by every model and study.

Nadal (1908): a wheel climbs its flange once the ratio of lateral force to wheel load exceeds

    Q/P = (tan gamma - mu) / (1 + mu tan gamma)

at the flange angle gamma with the friction coefficient mu (the flange's lateral creep
saturated, pointing down the flange).
"""

from __future__ import annotations

import math


def nadal_limit(flange_angle: float, mu: float) -> float:
    """Nadal's limit Q/P [-] at the flange angle [rad] and friction coefficient [-]."""
    tg = math.tan(flange_angle)
    return (tg - mu) / (1.0 + mu * tg)
