"""The band of an uncertainty study (pure numpy and scipy, no runs): per frequency the
percentiles of the samples' limits and the share of each mode, the lognormal fragility fit,
and the parameters' influence (partial rank correlation)."""

from __future__ import annotations

import math

import numpy as np

#: the percentiles of the band
PERCENTILES = (5.0, 50.0, 95.0)
#: the modes every band reports a share of (others, such as lift, only where they occur)
MODES = ("jumping", "mounting", "overturning")


def limits(samples, freqs) -> np.ndarray:
    """[sample, frequency] limit amplitudes [m] (inf: censored, no derailment to amp_max_m)."""
    return np.array([[next(p.limit_amplitude_m for p in s.points if p.frequency_hz == f)
                      for f in freqs] for s in samples], dtype=float).reshape(len(samples),
                                                                                len(freqs))


def modes(samples, freqs) -> list:
    """[sample][frequency] mode names ("none" where censored)."""
    return [[next(p.mode or "none" for p in s.points if p.frequency_hz == f) for f in freqs]
            for s in samples]


def _percentile(lim, q) -> list:
    """The q-th percentile per column (linear between order statistics); one that reaches a
    censored sample (no derailment up to the largest amplitude tried: inf) is inf, not the
    nan of inf - inf."""
    finite = lim[np.isfinite(lim)]
    top = float(finite.max()) if finite.size else 0.0
    p = np.percentile(np.where(np.isfinite(lim), lim, 2.0 * top + 1.0), q, axis=0)
    return [math.inf if v > top else float(v) for v in p]


def band(result) -> dict:
    """The band: per frequency the nominal limit, the percentiles of the samples' limits,
    the share of each mode and the count of rocking limits; the fragility fits."""
    freqs = sorted(result["options"].curve.frequencies)
    lim = limits(result["samples"], freqs)
    md = modes(result["samples"], freqs)
    n = lim.shape[0]
    pct = {f"p{q:02.0f}_m": (_percentile(lim, q) if n else [math.nan] * len(freqs))
           for q in PERCENTILES}
    names = list(MODES) + sorted({m for row in md for m in row} - set(MODES))
    share = {m: [sum(row[j] == m for row in md) / n if n else math.nan
                 for j in range(len(freqs))] for m in names}
    nominal = {p.frequency_hz: p for p in result["nominal"]}
    return {"frequency_hz": freqs,
            "nominal_m": [nominal[f].limit_amplitude_m for f in freqs], **pct,
            "mode_share": share, "samples": n,
            "rocking": [sum(bool(p.rocking) for s in result["samples"] for p in s.points
                            if p.frequency_hz == f) for f in freqs],
            "fragility": [fragility(lim[:, j]) for j in range(len(freqs))]}


def fragility(limits_m) -> dict:
    """The lognormal fragility curve P(derailment | A) = Phi(ln(A / theta) / beta) fitted by
    maximum likelihood to the samples' limits (the amplitude at which each derails): theta
    the median [m], beta the standard deviation of ln(limit) (ddof 0); censored limits (no
    derailment up to amp_max_m) are left out and counted."""
    a = np.asarray(limits_m, dtype=float)
    ok = a[np.isfinite(a) & (a > 0)]
    if ok.size == 0:
        return {"theta_m": math.nan, "beta": math.nan, "n": 0, "censored": int(a.size)}
    ln = np.log(ok)
    return {"theta_m": float(np.exp(ln.mean())), "beta": float(ln.std()), "n": int(ok.size),
            "censored": int(a.size - ok.size)}


def influence(result) -> dict:
    """Per frequency the partial rank correlation (PRCC) of every sampled parameter with the
    limit, strongest first: [(name, prcc, p-value)]. Needs more samples than parameters + 2
    ({} otherwise)."""
    from scipy import stats

    samples = result["samples"]
    names = [k for k in result["parameters"]
             if len({s.values[k] for s in samples}) > 1]
    freqs = sorted(result["options"].curve.frequencies)
    n, k = len(samples), len(names)
    if k == 0 or n < k + 3:
        return {}
    x = np.column_stack([stats.rankdata([s.values[p] for s in samples]) for p in names])
    lim = limits(samples, freqs)
    out = {}
    for j, f in enumerate(freqs):
        y = stats.rankdata(lim[:, j])
        rows = []
        for i, name in enumerate(names):
            others = np.column_stack([np.ones(n), np.delete(x, i, axis=1)])
            rx = x[:, i] - others @ np.linalg.lstsq(others, x[:, i], rcond=None)[0]
            ry = y - others @ np.linalg.lstsq(others, y, rcond=None)[0]
            den = math.sqrt(float(rx @ rx) * float(ry @ ry))
            r = float(rx @ ry) / den if den > 0 else 0.0
            dof = n - 2 - (k - 1)
            t = r * math.sqrt(dof / max(1e-300, 1.0 - r * r))
            rows.append((name, r, float(2.0 * stats.t.sf(abs(t), dof))))
        out[f] = sorted(rows, key=lambda row: -abs(row[1]))
    return out


def share_of_samples(result, test) -> float:
    """The share of the samples whose points satisfy ``test(points by frequency)``."""
    s = result["samples"]
    return sum(bool(test({p.frequency_hz: p for p in x.points})) for x in s) / len(s) \
        if s else math.nan
