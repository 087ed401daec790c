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
    amplitude [mm] against frequency. A containment point with no limit up to its search's
    top (``contained_to_m``) is an upward arrow at that top, set a little apart per device; a
    device whose derailment curve is another's (the guides') is drawn once, under both
    names."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(11.5, 5.5))
    finite = [v * 1e3 for pts in curves.values() for p in pts
              for v in (p["limit_amplitude_m"], p.get("contained_to_m", np.nan))
              if np.isfinite(v)]
    top = 1.15 * max(finite + [1.0])
    devices = list(dict.fromkeys(d for d, _ in curves))
    drawn = {}  # derailment curves drawn: their values -> the devices under that line
    for device in devices:
        pts = curves.get((device, "derailment"))
        if pts is None:
            continue
        key = tuple((p["frequency_hz"], p["limit_amplitude_m"]) for p in pts)
        drawn.setdefault(key, []).append(device)
    for key, names in drawn.items():
        f = np.array([k[0] for k in key])
        a = np.array([k[1] for k in key]) * 1e3
        ax.plot(f, a, ls="-", marker="o", color=DEVICE_COLOURS.get(names[0], "C2"), lw=1.3,
                ms=5, label=f"{', '.join(names)}: derailment limit")
    span = max([p["frequency_hz"] for pts in curves.values() for p in pts] + [1.0])
    for k, device in enumerate(devices):
        pts = curves.get((device, "containment"))
        if pts is None:
            continue
        c = DEVICE_COLOURS.get(device, "C2")
        f = np.array([p["frequency_hz"] for p in pts])
        a = np.array([p["limit_amplitude_m"] for p in pts]) * 1e3
        ax.plot(f, a, ls="--", marker="s", color=c, lw=1.3, ms=5,
                label=f"{device}: containment limit")
        up = np.array([p.get("contained_to_m", np.nan) for p in pts]) * 1e3
        gone = np.isfinite(up)
        if np.any(gone):  # contained up to the search's top: an arrow there, apart per device
            dx = 0.012 * span * (k - 0.5 * (len(devices) - 1))
            ax.scatter(f[gone] + dx, up[gone], marker="^", s=45, color=c,
                       label=f"{device}: contained up to the search's top")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("amplitude of the artificial wave [mm]")
    ax.set_ylim(0, top)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    ax.set_title(title or "derailment and containment limits", fontsize=9)
    return _save(fig, path)
