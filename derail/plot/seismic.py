"""Figures of the seismic studies (derail.studies.seismic): the critical run of a record, the
running-safety diagram against the structure's period, the sensitivity tornado."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from derail.plot.figures import _plt, _save


def record_limit_figure(ground, points, path, title="") -> Path:
    """Per polarity: the ground's lateral acceleration at the critical scale (in the track's
    frame), the derailment marked with its mode and wheel."""
    from derail.run.result import wheel_label

    plt = _plt()
    fig, axes = plt.subplots(len(points), 1, figsize=(10, 2.8 * len(points)), sharex=True,
                             squeeze=False)
    for ax, p in zip(axes[:, 0], points, strict=True):
        s = p["critical_scale"] if math.isfinite(p["critical_scale"]) else 1.0
        ax.plot(ground.time, p["polarity"] * s * ground.acc, lw=0.7, color="0.3")
        ax.set_ylabel("lateral acc. [m/s$^2$]")
        if p["mode"]:
            ax.axvline(p["time_s"], color="C3", lw=1.2)
            ax.annotate(f"{p['mode']}, {wheel_label(p['wheel'])}, t = {p['time_s']:.2f} s",
                        (p["time_s"], 0.9), xycoords=("data", "axes fraction"), fontsize=8,
                        color="C3", xytext=(4, 0), textcoords="offset points")
        ax.set_title(f"polarity {p['polarity']:+d}: critical scale {p['critical_scale']:.3g}"
                     + (f" ({p['note']})" if p.get("note") else ""), fontsize=9)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(title or "critical run of the record", fontsize=10)
    return _save(fig, path)


def safety_diagram_figure(points, path, title="") -> Path:
    """Critical scale against the structure's period (both polarities), and the ground's and
    the deck's PGA at that scale."""
    plt = _plt()
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    for pol, style in ((1, "o-"), (-1, "s--")):
        ps = [p for p in points if p["polarity"] == pol]
        t = [p["period_s"] for p in ps]
        a1.plot(t, [p["critical_scale"] for p in ps], style, ms=4,
                label=f"polarity {pol:+d}")
        a2.plot(t, [p["ground_pga_m_s2"] for p in ps], style, ms=4, color="C2",
                label=f"ground PGA, polarity {pol:+d}")
        a2.plot(t, [p["deck_pga_m_s2"] for p in ps], style, ms=4, color="C3",
                label=f"deck PGA, polarity {pol:+d}")
    a1.set_ylabel("critical scale of the record [-]")
    a2.set_ylabel("PGA at the critical scale [m/s$^2$]")
    a2.set_xlabel("natural period of the structure T [s] (0: track on the ground)")
    for a in (a1, a2):
        a.grid(alpha=0.3)
        a.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    a1.set_title(title or "running-safety diagram", fontsize=10)
    return _save(fig, path)


def tornado_figure(result, path) -> Path:
    """Change of the limit from the base for each parameter's factors, sorted by effect: one
    bar per factor (side by side in a parameter's row), its value beside its end inside the
    axes, the legend outside them."""
    plt = _plt()
    base = result["base_limit_m"] * 1e3
    rows = []
    for name, by_f in result["parameters"].items():
        d = {f: v * 1e3 - base for f, v in by_f.items()}
        rows.append((max(abs(x) for x in d.values()), name, d))
    rows.sort()
    n_f = max((len(r[2]) for r in rows), default=1)
    h = 0.8 / n_f
    fig, ax = plt.subplots(figsize=(10, 1.2 + 0.6 * len(rows) * max(1, n_f / 2)))
    span = max((abs(x) for r in rows for x in r[2].values()), default=1.0) or 1.0
    seen = set()
    for k, (_, _name, d) in enumerate(rows):
        for j, (f, x) in enumerate(sorted(d.items(), key=lambda kv: float(kv[0]))):
            y = k + (j - (n_f - 1) / 2) * h
            lowered = float(f) < 1.0
            kind = "value lowered (factor < 1)" if lowered else "value raised (factor > 1)"
            ax.barh(y, x, color="C0" if lowered else "C1", height=h * 0.9, alpha=0.8,
                    label=kind if kind not in seen else None)
            seen.add(kind)
            ax.annotate(f"x{f}: {x:+.1f}", (x, y), fontsize=7, va="center",
                        xytext=(3 if x >= 0 else -3, 0), textcoords="offset points",
                        ha="left" if x >= 0 else "right")
    ax.set_xlim(-1.6 * span, 1.6 * span)  # room for the values beside the bars
    ax.set_ylim(-0.6, len(rows) - 0.4)
    ax.set_yticks(np.arange(len(rows)), [r[1] for r in rows], fontsize=8)
    ax.axvline(0, color="k", lw=0.8)
    ax.set_xlabel(f"change of the derailment limit at {result['frequency_hz']:g} Hz [mm] "
                  f"(base {base:.1f} mm)")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    ax.grid(alpha=0.3, axis="x")
    ax.set_title("which estimate the limit hangs on", fontsize=10)
    return _save(fig, path)
