"""Figures of the seismic studies (derail.studies.records): the critical run of a record, the
running-safety diagram against the structure's period, the sensitivity tornado."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from derail.plot.canvas import _plt, _save

#: the zoom column of the record figure: this long before the derailment, and after it [s]
ZOOM_BEFORE_S = 1.5
ZOOM_AFTER_S = 0.3


def record_limit_figure(ground, points, path, title="", responses=None) -> Path:
    """Per polarity (a column each, and beside it a zoom on the last ZOOM_BEFORE_S seconds
    before the derailment): the ground's lateral acceleration at the critical scale (in the
    track's frame) and, from the critical run in ``responses`` ({polarity: (Result, the
    derailing wheel in it)}), that wheel's y_wr against the flange tip, its lift against the
    flange height and its load P/P_s; the derailment marked in every panel."""
    from derail.run.result import wheel_label

    responses = responses or {}
    images = [p for p in points if is_mirror_image(p)]  # not runs of their own: said once
    points = [p for p in points if not is_mirror_image(p)] or list(points)
    rows = 4 if responses else 1
    zooms = [bool(p["mode"]) and math.isfinite(p["time_s"]) for p in points]
    cols = [c for p, z in zip(points, zooms, strict=True)
            for c in ([(p, False), (p, True)] if z else [(p, False)])]
    plt = _plt()
    widths = [1.0 if not zoom else 0.55 for _, zoom in cols]
    fig, axes = plt.subplots(rows, len(cols), figsize=(5.6 * sum(widths) + 1.0,
                                                       2.0 * rows + 1.4),
                             sharex="col", squeeze=False, width_ratios=widths)
    for c, (p, zoom) in enumerate(cols):
        s = p["critical_scale"] if math.isfinite(p["critical_scale"]) else 1.0
        ax = axes[0, c]
        ax.plot(ground.time, p["polarity"] * s * ground.acc, lw=0.7, color="0.3")
        what = (f"{p['mode']}, {wheel_label(p['wheel'])}, t = {p['time_s']:.2f} s"
                if p["mode"] else p.get("note", ""))
        if zoom:
            ax.set_title(f"polarity {p['polarity']:+d}: the last {ZOOM_BEFORE_S:g} s",
                         fontsize=9)
        else:
            mirror = [q for q in images if q["polarity"] == -p["polarity"]]
            also = f" (polarity {-p['polarity']:+d}: its mirror image)" if mirror else ""
            ax.set_title(f"polarity {p['polarity']:+d}{also}: critical scale "
                         f"{p['critical_scale']:.3g}" + (f"\n{what}" if what else ""),
                         fontsize=9)
        res, wheel = responses.get(p["polarity"], (None, -1))
        if res is not None:
            _response(axes[1:, c], res, wheel)
            ax.set_xlim(float(res.time[0]), float(res.time[-1]))
        if zoom:
            ax.set_xlim(p["time_s"] - ZOOM_BEFORE_S, p["time_s"] + ZOOM_AFTER_S)
        for a in axes[:, c]:
            a.grid(alpha=0.3)
            if p["mode"]:
                a.axvline(p["time_s"], color="C3", lw=1.0)
        axes[-1, c].set_xlabel("time [s]")
    labels = ["lateral ground\nacc. [m/s$^2$]", "y_wr [mm]\n(outward +)", "lift [mm]",
              "load P/P_s [-]"]
    for r in range(rows):
        axes[r, 0].set_ylabel(labels[r])
    fig.suptitle(title or "critical run of the record", fontsize=10)
    return _save(fig, path)


def is_mirror_image(p) -> bool:
    """A point of the other polarity that was not run: the mirror image of its original
    (``derail.studies.records.record_limit.mirrored``)."""
    return "mirror image" in (p.get("note") or "")


def _marked_level(ax, y, ls, text) -> None:
    """A level line named just above its left end, with room for the name below the top of
    the axes (a name on the frame is unreadable)."""
    lo, hi = ax.get_ylim()
    span = max(hi, y) - min(lo, y)
    ax.set_ylim(min(lo, y), max(hi, y + 0.18 * span))
    ax.axhline(y, color="k", lw=0.8, ls=ls)
    ax.annotate(text, (0.01, y), xytext=(0, 2), xycoords=("axes fraction", "data"),
                textcoords="offset points", fontsize=7)


def _response(axes, res, wheel) -> None:
    """The derailing wheel's y_wr (with the flange tip), lift (with the flange height) and
    P/P_s in three panels."""
    w = int(wheel) if wheel is not None and wheel >= 0 else 0
    t = res.time
    par = res.parameters
    ind = res.indices()
    ax_y, ax_l, ax_p = axes
    ax_y.plot(t, res.wheel["y_wr"][:, w] * 1e3, color="C0", lw=0.8)
    _marked_level(ax_y, par["y_tip_m"] * 1e3, "-.", "flange tip y_tip")
    ax_l.plot(t, res.wheel["lift"][:, w] * 1e3, color="C0", lw=0.8)
    _marked_level(ax_l, float(ind["flange_height_m"]) * 1e3, ":", "flange height")
    ax_p.plot(t, res.wheel["P"][:, w] / res.static_wheel_load[w], color="C0", lw=0.8)
    ax_p.axhline(1.0, color="k", lw=0.6, ls=":")


def safety_diagram_figure(points, path, title="") -> Path:
    """Critical scale against the structure's period (both polarities), and the ground's and
    the deck's PGA at that scale."""
    plt = _plt()
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    pols = [pol for pol in (1, -1) if any(p["polarity"] == pol for p in points)]
    run = [pol for pol in pols if not all(is_mirror_image(p) for p in points
                                          if p["polarity"] == pol)] or pols
    for pol, style in zip(run, ("o-", "s--"), strict=False):
        ps = [p for p in points if p["polarity"] == pol]
        t = [p["period_s"] for p in ps]
        name = (f"polarity {pol:+d}" if len(run) > 1 or len(pols) < 2 else
                f"polarity {pol:+d} (and {-pol:+d}, its mirror image)")
        a1.plot(t, [p["critical_scale"] for p in ps], style, ms=4, label=name)
        a2.plot(t, [p["ground_pga_m_s2"] for p in ps], style, ms=4, color="C2",
                label=f"ground PGA, {name}")
        a2.plot(t, [p["deck_pga_m_s2"] for p in ps], style, ms=4, color="C3",
                label=f"deck PGA, {name}")
    a1.axhline(1.0, color="k", lw=0.8, ls=":", label="the record as recorded (scale 1)")
    finite = [p["critical_scale"] for p in points if np.isfinite(p["critical_scale"])]
    a1.set_ylim(0.0, 1.15 * max(finite + [1.0]))  # from 0: the scales' ratios read true
    a1.set_ylabel("critical scale of the record [-]")
    a2.set_ylim(bottom=0.0)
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
