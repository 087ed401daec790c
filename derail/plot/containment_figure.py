"""The containment study's figure: per device its derailment limit and its containment limit
against frequency (docs/post-derailment.md)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from derail.plot.canvas import _plt, _save

#: a colour per device; derailment solid, containment dashed (told apart in greyscale too)
DEVICE_COLOURS = {"none": "k", "guides": "C0", "guard": "C3"}


def containment_figure(curves: dict, path, title="") -> Path:
    """``curves`` {(device, "derailment" | "containment"): points}: each device's two limits,
    amplitude [mm] against frequency; a containment point with no limit up to the bracket's
    top (NaN) is marked at the top edge."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(10, 5.5))
    finite = [p["limit_amplitude_m"] * 1e3 for pts in curves.values() for p in pts
              if np.isfinite(p["limit_amplitude_m"])]
    top = 1.2 * max(finite + [1.0])
    for (device, limit), pts in sorted(curves.items()):
        f = np.array([p["frequency_hz"] for p in pts])
        a = np.array([p["limit_amplitude_m"] for p in pts]) * 1e3
        c = DEVICE_COLOURS.get(device, "C2")
        ls, mk = ("-", "o") if limit == "derailment" else ("--", "s")
        ax.plot(f, a, ls=ls, marker=mk, color=c, lw=1.3, ms=5,
                label=f"{device}: {limit} limit")
        gone = ~np.isfinite(a)
        if np.any(gone):
            ax.scatter(f[gone], np.full(gone.sum(), top * 0.98), marker="^", color=c,
                       label=f"{device}: {limit} not reached", clip_on=False)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("amplitude of the artificial wave [mm]")
    ax.set_ylim(0, top)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(title or "derailment and containment limits", fontsize=9)
    return _save(fig, path)
