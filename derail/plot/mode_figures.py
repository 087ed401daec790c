"""The figure of the vehicle's natural modes (end views) and their speed sweep."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from derail.plot.canvas import _plt, _save


def _end_view(ax, shape, scale, style):
    """The car body, the front truck and wheelset in an end view (y left, z up), moved by a
    mode's real shape times ``scale`` (lateral y - h roll at height h above each CG)."""
    from derail.kernels import layout as L

    boxes = ((L.CB0, 1.6, 3.4, 2.8), (L.TR0, 0.6, 2.5, 0.5), (L.WS0, 0.43, 1.5, 0.1))
    for slot, zc, width, height in boxes:
        y = (shape[slot] * scale).real
        z = (shape[slot + 1] * scale).real
        phi = (shape[slot + 2] * scale).real
        w, h = width / 2, height / 2
        cs = np.array([[-w, -h], [w, -h], [w, h], [-w, h], [-w, -h]])
        py = y + cs[:, 0] * np.cos(phi) - cs[:, 1] * np.sin(phi)
        pz = zc + z + cs[:, 0] * np.sin(phi) + cs[:, 1] * np.cos(phi)
        ax.plot(py, pz, **style)


def modes_figure(modes, path, sweep=None, n_lateral=4) -> Path:
    """The lowest car-body sway/roll modes in an end view (rest outline grey, the shape in
    colour, the roll centre marked), and with a speed sweep the least-damped mode's damping
    ratio against speed."""
    from derail.kernels import layout as L

    plt = _plt()
    picks = [k for k, n in enumerate(modes.name)
             if n.startswith(("lower sway", "upper sway"))][:n_lateral]
    cols = max(1, len(picks)) + (1 if sweep else 0)
    fig, axes = plt.subplots(1, cols, figsize=(3.2 * cols + 0.6, 4.2), squeeze=False)
    axes = axes[0]
    zero = np.zeros(L.N_DOF)
    for ax, k in zip(axes, picks, strict=False):
        shape = modes.shapes[k]
        lat = max(abs(shape[L.CB0 + L.CB_Y]), abs(shape[L.CB0 + L.CB_ROLL]) * 1.5, 1e-12)
        scale = 0.35 / lat
        _end_view(ax, zero, 0.0, {"color": "0.7", "lw": 1})
        _end_view(ax, shape, scale, {"color": "C0", "lw": 1.5})
        phi = shape[L.CB0 + L.CB_ROLL]
        if abs(phi) > 1e-12:
            hc = 1.6 + (shape[L.CB0 + L.CB_Y] / phi).real
            if -1.0 < hc < 6.0:
                ax.plot([0.0], [hc], "x", color="C3", label=f"roll centre {hc:.2f} m")
                ax.legend(loc="lower center", fontsize=7, frameon=False)
        ax.set_title(f"{modes.name[k]}\n{modes.frequency_hz[k]:.2f} Hz, "
                     f"zeta {modes.damping_ratio[k]:.2f}", fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlim(-2.8, 2.8)
        ax.set_ylim(-1.2, 3.6)
        ax.set_xlabel("y [m] (left +)")
    axes[0].set_ylabel("height above rail [m]")
    if sweep:
        ax = axes[-1]
        v = [r["speed_kmh"] for r in sweep["speeds"]]
        ax.plot(v, [r["damping_ratio"] for r in sweep["speeds"]], "o-")
        ax.axhline(0.0, color="k", lw=0.8)
        crit = sweep["critical_speed_kmh"]
        if crit is not None:
            ax.axvline(crit, color="C3", ls="--", label=f"critical {crit:.0f} km/h")
            ax.legend(fontsize=8)
        ax.set_xlabel("speed [km/h]")
        ax.set_ylabel("least damping ratio [-]")
        ax.set_title("least-damped mode against speed", fontsize=9)
        ax.grid(alpha=0.3)
    fig.suptitle(f"natural modes at {modes.speed_kmh:g} km/h (shapes scaled)", fontsize=10)
    return _save(fig, path)
