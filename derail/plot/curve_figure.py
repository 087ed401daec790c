"""The figure of a derailment-limit curve (the paper's Fig. 14), with compared curves."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from derail.constants import GRAVITY
from derail.plot.canvas import _plt, _save

#: markers and colours of the derailment modes (also readable in greyscale by the marker)
MODE_MARKS = {"jumping": ("^", "C3"), "mounting": ("s", "C0"), "overturning": ("D", "C1"),
              "lift": ("v", "C4"), "unloading": ("x", "C5"), "Q/P": ("P", "C6"),
              "": ("o", "C2")}
#: line styles, colours and markers of the --compare curves: told apart by colour on a screen
#: and by dashes and markers in greyscale print (colours no mode's marker has)
COMPARE_STYLES = ("--", "-.", (0, (5, 1, 1, 1, 1, 1)), (0, (6, 2)), (0, (1, 3)))
COMPARE_COLOURS = ("C9", "C8", "C5", "C6", "0.35")
COMPARE_MARKERS = ("v", "<", ">", "d", "p")
#: the limit's peak-acceleration line: a style no compared curve has
ACCELERATION_STYLE = (0, (2, 2))


def limit_curve_figure(points, path, title="", others=None, paper_points=(),
                       label="this run", top_m=None) -> Path:
    """Limit amplitude against frequency like the paper's Fig. 14: the limit (``label``) as a
    line with its points as filled markers by mode (rocking ringed, non-monotonic boxed), the
    search's runs faint (those above the plot as arrows at its top edge), comparison curves
    each in its colour, dashes and marker, and the limit's peak acceleration (2 pi f)^2 A in g
    on a second axis; ``paper_points`` ((frequency, amplitude [m], what)) marked as the
    paper's. ``top_m``: the amplitude axis' top [m] (default: above every curve); a compared
    curve's point above it is named at the top edge."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(11.5, 6))
    f = np.array([p["frequency_hz"] for p in points])
    lim = np.array([p["limit_amplitude_m"] for p in points]) * 1000
    curves = [lim] + [np.array([q["limit_amplitude_m"] for q in pts]) * 1000
                      for pts in (others or {}).values()]
    finite = np.concatenate([c[np.isfinite(c)] for c in curves] + [np.zeros(1)])
    top = 1.3 * max(float(finite.max()), 1.0,
                    max((a * 1000 for _, a, _ in paper_points), default=0.0))
    if top_m is not None:
        top = top_m * 1000
    one = np.isfinite(lim).sum() < 2  # a lone point: its legend entry a marker, not a line
    ax.plot(f, lim, "k-", lw=1.5, marker="_" if one else None, ms=14,
            label=f"derailment limit ({label})", zorder=4)
    seen = set()
    for p in points:
        m, c = MODE_MARKS.get(p["mode"], ("x", "k"))
        lab = f"limit: {p['mode'] or 'none'}" if ("limit", p["mode"]) not in seen else None
        seen.add(("limit", p["mode"]))
        y = p["limit_amplitude_m"] * 1000
        edge = {} if m in ("x", "+", "|", "_") else {"edgecolors": "k"}  # unfilled: no edge
        ax.scatter(p["frequency_hz"], y, marker=m, color=c, s=55, linewidths=0.6, label=lab,
                   zorder=5, **edge)
        if p.get("rocking"):
            lab = "rocked before it derailed" if "rocking" not in seen else None
            seen.add("rocking")
            ax.scatter(p["frequency_hz"], y, marker="o", s=170, facecolors="none",
                       edgecolors="C4", linewidths=1.0, label=lab, zorder=5)
        if p["non_monotonic"]:
            lab = ("non-monotonic: a run above the limit was safe" if "nonmono" not in seen
                   else None)
            seen.add("nonmono")
            ax.scatter(p["frequency_hz"], y, marker="s", s=240, facecolors="none",
                       edgecolors="C1", linewidths=1.0, label=lab, zorder=5)
        for r in p["runs"]:
            fr, am = r["frequency_hz"], r["amplitude_m"] * 1000
            if am > top:  # a probe above the plot: an arrow at its top edge
                lab = "run above the plot" if "above" not in seen else None
                seen.add("above")
                ax.scatter(fr, top * 0.985, marker="^", s=16, color="0.6", label=lab,
                           zorder=2, clip_on=False)
                continue
            key = "run derailed" if r["derailed"] else "run safe"
            lab = f"{key} (search)" if key not in seen else None
            seen.add(key)
            ax.scatter(fr, am, marker="o", s=14, zorder=2, label=lab, alpha=0.5,
                       facecolors="0.55" if r["derailed"] else "none", edgecolors="0.55")
    for k, (name, pts) in enumerate((others or {}).items()):
        fq = np.array([q["frequency_hz"] for q in pts])
        am = np.array([q["limit_amplitude_m"] * 1000 for q in pts])
        colour = COMPARE_COLOURS[k % len(COMPARE_COLOURS)]
        ax.plot(fq, np.where(am <= top, am, np.nan), color=colour,
                ls=COMPARE_STYLES[k % len(COMPARE_STYLES)], lw=1.3, label=name, zorder=3,
                marker=COMPARE_MARKERS[k % len(COMPARE_MARKERS)], ms=5)
        for x, a in zip(fq, am, strict=True):
            if np.isfinite(a) and a > top:  # off the scale: said where it leaves
                ax.annotate(f"{name.split(' (')[0]}: {a:.0f} mm", (x, top), xytext=(4, -18),
                            textcoords="offset points", fontsize=7, color=colour)
    for k, (fp, a, what) in enumerate(paper_points):
        ax.scatter([fp], [a * 1000], marker="*", s=170, color=("C3", "C1")[k % 2],
                   edgecolors="k", linewidths=0.6, zorder=6, label=f"paper: {what}")
    ax.set_ylim(0.0, top)
    every = np.concatenate([f] + [np.array([q["frequency_hz"] for q in pts])
                                  for pts in (others or {}).values()])
    if every.size:  # every frequency of every curve, drawn or off the scale, at least 1 Hz
        lo, hi = float(every.min()), float(every.max())
        pad = max(0.05 * (hi - lo), 0.5 * (1.0 - (hi - lo)))
        ax.set_xlim(max(0.0, lo - pad), hi + pad)
    ax.set_xlabel("frequency of the track's lateral shaking [Hz]")
    ax.set_ylabel("amplitude of the shaking (0-peak) [mm]")
    ax.grid(alpha=0.3)
    if f.size:  # the limit's peak acceleration (2 pi f)^2 A, in g
        acc = (2 * np.pi * f) ** 2 * lim / 1000 / GRAVITY
        ax2 = ax.twinx()
        ax2.plot(f, acc, color="C7", lw=0.9, ls=ACCELERATION_STYLE,
                 marker="_" if one else None, ms=14,
                 label=f"peak acceleration at the limit ({label}) [g]")
        ax2.set_ylabel("peak acceleration at the limit [g]", color="C7")
        ax2.set_ylim(0.0, 1.3 * max(float(np.nanmax(acc)) if np.isfinite(acc).any() else 1.0,
                                    1e-3))
        ax2.tick_params(axis="y", colors="C7")
        h1, l1 = ax.get_legend_handles_labels()
        h2, l2 = ax2.get_legend_handles_labels()
        handles, labels = h1 + h2, l1 + l2
    else:
        handles, labels = ax.get_legend_handles_labels()
    # beside the axes (and the second axis' labels), so that it hides no point
    ax.legend(handles, labels, fontsize=8, loc="upper left", bbox_to_anchor=(1.1, 1.0),
              borderaxespad=0.0)
    ax.set_title(title or "derailment limit", fontsize=10, wrap=True)
    return _save(fig, path)
