"""The figure of a calibration (derail.studies.calibration.calibrate): every car's outputs
against the targets, and where the not-implausible region and the accepted cars lie in each span."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from derail.plot.canvas import _plt, _save

#: the spans drawn: the values whose not-implausible extent shrank most
SHOWN = 16


def _scaled(t, ys):
    """A target's outputs in the unit it is read in (mm for a limit)."""
    return np.asarray(ys, float) * (1e3 if t.kind == "limit" else 1.0)


def calibration_figure(res, path, title="") -> Path:
    """Left: the first two targets' outputs of every car, by wave, the nominal car and the
    accepted box. Right: per value (the SHOWN whose region shrank most) its span as [0, 1],
    the not-implausible extent, the accepted cars' extent and the nearest accepted car."""
    plt = _plt()
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(13.0, 6.2),
                                 gridspec_kw={"width_ratios": [1.0, 1.25]})
    specs = list(res.targets)
    tx, ty = specs[0], specs[1] if len(specs) > 1 else specs[0]
    cases = [c for c in res.cases if c.wave >= 0]
    waves = sorted({c.wave for c in cases})
    for w in waves:
        cs = [c for c in cases if c.wave == w]
        ax.scatter(_scaled(tx, [c.outputs[tx.name] for c in cs]),
                   _scaled(ty, [c.outputs[ty.name] for c in cs]), s=18, alpha=0.75,
                   label=f"wave {w} ({len(cs)} cars)")
    nom = res.nominal
    ax.scatter(_scaled(tx, [nom.outputs[tx.name]]), _scaled(ty, [nom.outputs[ty.name]]),
               marker="*", s=220, color="k", zorder=6, label="nominal car")
    if res.nearest is not None:
        ax.scatter(_scaled(tx, [res.nearest.outputs[tx.name]]),
                   _scaled(ty, [res.nearest.outputs[ty.name]]), marker="D", s=70,
                   facecolors="none", edgecolors="C3", linewidths=1.8, zorder=7,
                   label="nearest accepted car")
    _box(ax, tx, ty)
    ax.set_xlabel(_label(tx))
    ax.set_ylabel(_label(ty))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"{len(res.accepted)} of {len(cases)} cars accepted on their own runs",
                 fontsize=10)
    _spans(bx, res)
    fig.suptitle(title or "calibration by history matching", fontsize=10)
    return _save(fig, path)


def _label(t) -> str:
    """An axis' name: what the target is, in words, and its unit."""
    a = t.args or {}
    if t.kind == "limit":
        return (f"derailment limit at {float(a.get('frequency_hz', math.nan)):g} Hz, "
                f"artificial wave [mm]")
    if t.kind == "record_scale":
        rec = Path(str(a.get("record", "record"))).stem
        ver = f" + {Path(str(a['vertical'])).stem}" if a.get("vertical") else ""
        return f"critical scale of {rec}{ver} [-]"
    return f"{t.name} [-]"


def _box(ax, tx, ty) -> None:
    """The accepted region of the two targets (an open side drawn to the axes' edge)."""
    k = {t.name: 1e3 if t.kind == "limit" else 1.0 for t in (tx, ty)}
    x0, x1 = (v * k[tx.name] for v in (tx.target.low, tx.target.high))
    y0, y1 = (v * k[ty.name] for v in (ty.target.low, ty.target.high))
    xl, yl = ax.get_xlim(), ax.get_ylim()
    x0, y0 = (xl[0] if not math.isfinite(x0) else x0), (yl[0] if not math.isfinite(y0) else y0)
    ax.fill([x0, x1, x1, x0], [y0, y0, y1, y1], color="C2", alpha=0.15, lw=0,
            label="targets met")


def _spans(bx, res) -> None:
    """Per value (the SHOWN the accepted cars pull furthest from the design's mean) the
    accepted cars' places in its span as dots, over the span and the not-implausible
    extent."""
    names = list(res.parameters)

    def unit(k, v):
        lo, hi = res.span[k]
        if lo > 0 and hi > 3.0 * lo:
            return math.log(v / lo) / math.log(hi / lo)
        return (v - lo) / (hi - lo)

    design = [c for c in res.cases if c.wave >= 0]
    ok = list(res.accepted)

    def pull(k):
        if not ok:
            return 0.0
        return abs(np.mean([unit(k, c.values[k]) for c in ok])
                   - np.mean([unit(k, c.values[k]) for c in design]))

    shown = sorted(names, key=pull, reverse=True)[:SHOWN]
    for j, k in enumerate(shown):
        bx.plot([0, 1], [j, j], color="0.88", lw=9, solid_capstyle="butt")
        if k in res.nroy_extent:
            a, b = (unit(k, v) for v in res.nroy_extent[k])
            bx.plot([a, b], [j + 0.3, j + 0.3], color="C0", lw=1.5)
        if ok:
            us = [unit(k, c.values[k]) for c in ok]
            bx.scatter(us, [j] * len(us), s=14, color="C2", alpha=0.7, zorder=3)
            bx.scatter([np.mean(us)], [j], marker="s", s=30, color="C2", edgecolors="k",
                       zorder=4)
        bx.scatter([unit(k, res.nominal.values[k])], [j], marker="|", s=160, color="k",
                   zorder=5)
        if res.nearest is not None:
            bx.scatter([unit(k, res.nearest.values[k])], [j], marker="D", s=30,
                       facecolors="none", edgecolors="C3", zorder=6)
    bx.set_yticks(range(len(shown)), shown, fontsize=7)
    bx.set_xlim(-0.02, 1.02)
    bx.invert_yaxis()
    bx.set_xlabel("place in the span (0: low end, 1: high end; log where wider than x3)")
    n = len(shown)
    of = f"{n} of the {len(names)} values" if n < len(names) else f"the {n} values"
    if ok:
        bx.set_title(f"{of}, those the accepted cars pull furthest from the design's mean "
                     "first:\naccepted cars (dots; square: their mean), | nominal, diamond "
                     "nearest, blue line not-implausible extent", fontsize=8)
    else:
        bx.set_title(f"{of}: no car accepted; | nominal, blue line not-implausible extent",
                     fontsize=8)
