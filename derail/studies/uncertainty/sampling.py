"""The samples of the vehicle's uncertain values: every value with a ``range`` in the vehicle
file, drawn by a scrambled Latin hypercube (uniform, or uniform in the logarithm over spans
wider than LOG_SPAN)."""

from __future__ import annotations

import math

import numpy as np

#: a span wider than this factor is sampled log-uniformly (uniform in the logarithm)
LOG_SPAN = 3.0


def ranged(vehicle) -> list:
    """The names of the vehicle's ranged values, in the file's order."""
    return [k for k in vehicle.values if k in vehicle.ranges]


def log_scaled(lo: float, hi: float) -> bool:
    """A span sampled uniformly in the logarithm: wider than a factor LOG_SPAN."""
    return lo > 0.0 and hi > LOG_SPAN * lo


def free(vehicle) -> list:
    """The ranged values whose span is not collapsed (those a sample varies)."""
    return [k for k in ranged(vehicle) if vehicle.ranges[k][0] < vehicle.ranges[k][1]]


def from_unit(vehicle, names, row) -> dict:
    """The values at ``row`` of the unit cube over ``names`` (uniform, or uniform in the
    logarithm where ``log_scaled``); the other ranged values at their own."""
    vals = {k: vehicle.values[k] for k in ranged(vehicle)}
    for x, k in zip(row, names, strict=True):
        lo, hi = vehicle.ranges[k]
        vals[k] = (float(math.exp(math.log(lo) + x * math.log(hi / lo)))
                   if log_scaled(lo, hi) else float(lo + x * (hi - lo)))
    return vals


def to_unit(vehicle, names, values: dict) -> np.ndarray:
    """The point of the unit cube over ``names`` of ``values`` (``from_unit``'s inverse)."""
    out = []
    for k in names:
        lo, hi = vehicle.ranges[k]
        v = values[k]
        out.append(math.log(v / lo) / math.log(hi / lo) if log_scaled(lo, hi)
                   else (v - lo) / (hi - lo))
    return np.array(out)


def draw(vehicle, n: int, seed: int) -> list:
    """``n`` samples of the ranged values: a scrambled Latin hypercube (scipy.stats.qmc,
    seeded) over the spans that are not collapsed, uniform or log-uniform (``log_scaled``);
    a collapsed range (low = high) gives the value itself. One dict per sample."""
    names = free(vehicle)
    u = hypercube(len(names), n, seed) if names else np.zeros((n, 0))
    return [from_unit(vehicle, names, row) for row in u]


def hypercube(d: int, n: int, seed: int) -> np.ndarray:
    from scipy.stats import qmc

    try:  # scipy >= 1.15 names the generator rng
        sampler = qmc.LatinHypercube(d=d, scramble=True, rng=np.random.default_rng(seed))
    except TypeError:
        sampler = qmc.LatinHypercube(d=d, scramble=True, seed=np.random.default_rng(seed))
    return sampler.random(n)
