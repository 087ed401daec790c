"""Figures of a run's inputs: the contact geometry (the paper's Figs. 2-3), a track
excitation with its spectrum, an irregularity."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from derail.plot.canvas import _plt, _save


def geometry_figure(tables, path) -> Path:
    """Contact geometry like the paper's Figs. 2-3: Delta R, contact points, contact angle and
    ellipse ratio a/b against y_wr for both branches, with y_jump and y_tip marked."""
    plt = _plt()
    y = tables.y_wr * 1e3
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True)
    styles = {"tread": dict(color="C0", label="tread"), "flange": dict(color="C3",
                                                                     label="flange")}
    for b, st in styles.items():
        br = tables.branches[b]
        ok = br["valid"] > 0
        yy = np.where(ok, y, np.nan)
        axes[0, 0].plot(yy, br["delta_r"] * 1e3, **st)
        axes[0, 1].plot(yy, br["y_cr"] * 1e3, **st)
        axes[0, 1].plot(yy, br["y_cw"] * 1e3, ls="--", color=st["color"])
        axes[1, 0].plot(yy, np.degrees(br["gamma"]), **st)
        axes[1, 1].plot(yy, br["ka"] / br["kb"], **st)
    axes[0, 0].set_ylabel("rolling-radius increment ΔR [mm]")
    axes[0, 1].set_ylabel("contact point y [mm]\n(solid: on rail, dashed: on wheel)")
    axes[1, 0].set_ylabel("contact angle γ [deg]")
    axes[1, 1].set_ylabel("ellipse ratio a/b [-]")
    axes[1, 1].set_yscale("log")
    for k, ax in enumerate(axes.flat):  # the lines named once, in the legend
        ax.axvline(tables.y_jump * 1e3, color="k", ls=":", lw=1,
                   label="flange take-over y_J" if k == 0 else None)
        ax.axvline(tables.y_tip * 1e3, color="k", ls="-.", lw=1,
                   label="flange tip over the crown y_tip" if k == 0 else None)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("wheel/rail lateral displacement y_wr [mm] (outward +)")
    axes[0, 0].legend(loc="center right", fontsize=8)
    from derail.contact.profiles import profile_label

    s = tables.setup
    fig.suptitle(f"{profile_label(s['wheel'])} wheel on {profile_label(s['rail'])} rail, "
                 f"inclination {s['inclination']:g}, gauge {s['gauge'] * 1e3:g} mm, "
                 f"back-to-back {s['back_to_back'] * 1e3:g} mm\n"
                 f"flange take-over y_J = {tables.y_jump * 1e3:.2f} mm, flange tip over the "
                 f"crown y_tip = {tables.y_tip * 1e3:.2f} mm")
    return _save(fig, path)


#: the periods of the response-spectrum panel [s]


SPECTRUM_PERIODS = np.geomspace(0.05, 5.0, 60)


def _motion_window(th) -> tuple[float, float]:
    """From 5 % to 95 % of the Arias intensity (integral of a^2), widened by a quarter of
    that span and 2 s each way, within the record."""
    e = np.cumsum(np.asarray(th.acc, dtype=float) ** 2)
    t = th.time
    if t.size < 2 or e[-1] <= 0:
        return (float(t[0]) if t.size else 0.0, float(t[-1]) if t.size else 1.0)
    lo, hi = (float(t[np.searchsorted(e, s * e[-1])]) for s in (0.05, 0.95))
    pad = 0.25 * (hi - lo) + 2.0
    return max(float(t[0]), lo - pad), min(float(t[-1]), hi + pad)


def excitation_figure(th, path, title="") -> Path:
    """Time history (acceleration, velocity, displacement, SI units) over the strong motion
    (5-95 % of the Arias intensity, with margins), and the 5 % damped pseudo-acceleration
    response spectrum, the deck's period marked when the motion is a deck's."""
    from derail.track.structure import response_spectrum

    plt = _plt()
    t = th.time
    fig, axes = plt.subplots(4, 1, figsize=(10, 10))
    lo, hi = _motion_window(th)
    for ax, v, lab in zip(axes[:3], (th.acc, th.vel, th.disp),
                          ("acceleration [m/s²]", "velocity [m/s]", "displacement [m]"),
                          strict=True):
        ax.plot(t, v, lw=0.8, color="k")
        ax.set_ylabel(lab)
        ax.set_xlim(lo, hi)
        ax.grid(alpha=0.3)
    axes[2].set_xlabel("time [s] (the strong motion: 5-95 % of the Arias intensity, with "
                       "margins)")
    ax = axes[3]
    if th.acc.size > 1:
        psa = response_spectrum(th.acc, th.dt, SPECTRUM_PERIODS, 0.05)
        ax.plot(SPECTRUM_PERIODS, psa, color="k", lw=1.0, label="5 % damping")
    period = (th.meta or {}).get("structure_period_s")
    if period:
        ax.axvline(period, color="C3", lw=0.9, ls="--", label=f"deck period {period:g} s")
    ax.set_xscale("log")
    ax.set_xlabel("period [s]")
    ax.set_ylabel("pseudo-spectral\nacceleration [m/s²]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="upper right")
    s = th.summary()
    fig.suptitle(title or f"{th.name}: PGA {s['pga_m_s2']:.3g} m/s², PGV "
                 f"{s.get('pgv_m_s', float('nan')):.3g} m/s, PGD {s['pgd_m']:.3g} m",
                 fontsize=10)
    return _save(fig, path)


def irregularity_figure(irr, spectra: dict, path) -> Path:
    """Irregularity against distance and its Welch PSD beside the target spectra."""
    from scipy import signal

    from derail.track.irregularity import target_psd

    plt = _plt()
    x = irr.x
    fig, axes = plt.subplots(2, 1, figsize=(10, 7.5))
    series = {"lateral": irr.lateral, "vertical (left rail)": irr.vertical_left,
              "vertical (right rail)": irr.vertical_right}
    for lab, v in series.items():
        if np.any(v):
            axes[0].plot(x, v * 1000, lw=0.7, label=lab)
    axes[0].set_xlabel("distance x [m]")
    axes[0].set_ylabel("irregularity [mm]")
    axes[0].legend()
    axes[0].grid(alpha=0.3)
    ax = axes[1]
    for k, (lab, (name, v)) in enumerate(spectra.items()):
        f, p = signal.welch(v, fs=1.0 / irr.dx, nperseg=min(v.size, 4096))
        ax.loglog(f[1:], p[1:], color=f"C{k}", lw=0.8, label=f"{lab} (synthesised)")
        ax.loglog(f[1:], target_psd(name, f[1:]), color=f"C{k}", ls="--", label=f"{name}")
    ax.set_xlabel("spatial frequency [1/m]")
    ax.set_ylabel("PSD [m²/(1/m)]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return _save(fig, path)


#: the run figure's panels, in their order (``derail plot --panels``)
