"""Figures (matplotlib, Agg backend: files only, no screen needed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

G = 9.80665  # standard gravity [m/s^2]


class _Figures:
    """Figures without pyplot: a ``matplotlib.figure.Figure`` drawn by Agg when saved (no
    global figure manager to import, no window, nothing to close)."""

    @staticmethod
    def subplots(*args, figsize=None, **kw):
        from matplotlib.figure import Figure

        fig = Figure(figsize=figsize)
        return fig, fig.subplots(*args, **kw)


def _plt():
    return _Figures


def _save(fig, path, dpi=110) -> Path:
    """Lay out and write a figure."""
    from derail.io import atomic_write

    fig.tight_layout()
    path = Path(path)
    with atomic_write(path, binary=True) as f:  # a rewrite keeps the old figure on failure
        fig.savefig(f, dpi=dpi, format=path.suffix.lstrip(".") or "png")
    return path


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
RUN_PANELS = ("lateral", "acceleration", "y_wr", "load", "qp", "lift", "roll")
DEFAULT_RUN_PANELS = ("lateral", "y_wr", "load", "qp", "lift", "roll")
SIDES = (("right", "C0"), ("left", "C3"))


def _excitation_text(sc: dict) -> str:
    ex = (sc.get("excitation") or {}).get("lateral") or {}
    kind = ex.get("type", "none")
    if kind in ("sine", "artificial"):
        return (f"{kind} lateral wave {float(ex.get('amplitude', 0)) * 1e3:g} mm at "
                f"{float(ex.get('frequency', 0)):g} Hz")
    if kind == "record":
        return f"record {Path(str(ex.get('file', ''))).name}"
    return "irregularity" if sc.get("irregularity") else "no shaking"


def _run_title(result) -> str:
    """Two or three lines: what ran (scenario, vehicle, speed, input), then the outcome."""
    import textwrap

    from derail.contact.profiles import profile_label

    sc = result.scenario
    veh = profile_label((sc.get("vehicle") or {}).get("name", ""))
    name = sc.get("name") or "run"
    speed = "" if "km/h" in name else f" at {float(sc.get('speed_kmh', 0)):g} km/h"
    what = _excitation_text(sc)
    shaking = "" if what.startswith(("sine", "artificial")) and "Hz" in name else f", {what}"
    head = f"{name}: {veh} car{speed}{shaking}"  # what the name says, said once
    return head + "\n" + textwrap.fill(result.message, 110)


def trajectory_figure(result, path, wheelset: int | None = None, panels=None) -> Path:
    """A run at a glance, like the paper's Figs. 11-13, for one wheelset (right and left
    wheel in each panel): the lateral motion of the wheelset and the rails, the car body's
    lateral acceleration over the wheelset's truck, y_wr against the flange (y_J) and tip
    (y_tip) lines fitted to the data, the wheel load P/P_s, Q/P with Nadal's limit, the wheel
    lift with the flange height, the car body's roll with the overturning roll; the
    derailment instant marked in every panel. ``wheelset`` is the array index 0..3 (labels
    count from 1, front first, as the paper does); ``panels`` a choice of RUN_PANELS."""
    from derail.vehicle.parameters import STATE_NAMES

    panels = list(panels or DEFAULT_RUN_PANELS)
    bad = [x for x in panels if x not in RUN_PANELS]
    if bad:
        from derail.errors import InputError

        raise InputError(f"no panel {bad[0]!r}; choose from {', '.join(RUN_PANELS)}")
    plt = _plt()
    t = result.time
    if wheelset is None:
        wheelset = result.derail_wheel // 2 if result.derailed else 1
    j = int(wheelset)
    par = result.parameters
    ind = result.indices()
    fig, axes = plt.subplots(len(panels), 1, figsize=(10, 1.9 * len(panels) + 1.2),
                             sharex=True, squeeze=False)
    axes = axes[:, 0]

    def col(name):
        return result.state[:, STATE_NAMES.index(name)]

    def wheels(ax, values, unit_scale=1.0):
        for side, (label, color) in enumerate(SIDES):
            ax.plot(t, values(2 * j + side) * unit_scale, color=color, lw=0.9,
                    label=f"{label} wheel")

    for ax, name in zip(axes, panels, strict=True):
        if name == "lateral":
            ax.plot(t, col(f"wheelset{j + 1}_y") * 1e3, color="k", lw=0.9,
                    label=f"wheelset {j + 1}")
            rails = 0.5 * (col(f"rail{2 * j + 2}_y") - col(f"rail{2 * j + 1}_y"))
            ax.plot(t, rails * 1e3, color="0.5", lw=0.8, label="its rails (mean, left +)")
            ax.set_ylabel("lateral [mm]\n(left +)")
        elif name == "acceleration":
            if t.size > 2:  # over the truck of the wheelset shown (truck 1 at +x, front)
                truck = j // 2
                half = par["vehicle"]["truck.half_centre_distance"] * (1 - 2 * truck)
                vy = col("body_y_dot") + half * col("body_yaw_dot")
                ax.plot(t, np.gradient(vy, t) / G, color="k", lw=0.8,
                        label=f"over truck {truck + 1}")
            ax.set_ylabel("car body lateral\nacceleration [g]")
        elif name == "y_wr":
            wheels(ax, lambda i: result.wheel["y_wr"][:, i], 1e3)
            data = result.wheel["y_wr"][:, 2 * j:2 * j + 2] * 1e3
            lo = float(np.nanmin(data)) if data.size else -1.0
            hi = float(np.nanmax(data)) if data.size else 1.0
            for y, ls, lab in ((par["y_jump_m"] * 1e3, ":", "flange y_J"),
                               (par["y_tip_m"] * 1e3, "-.", "flange tip y_tip")):
                if y <= hi + 0.3 * (hi - lo) + 1.0:  # only a line the data comes near
                    ax.axhline(y, color="k", lw=0.8, ls=ls, label=lab)
                    hi = max(hi, y)
            pad = 0.08 * (hi - lo) + 0.2
            ax.set_ylim(lo - pad, hi + pad)
            ax.set_ylabel("y_wr [mm]\n(outward +)")
        elif name == "load":
            wheels(ax, lambda i: result.wheel["P"][:, i] / result.static_wheel_load[i])
            ax.axhline(1.0, color="k", lw=0.6, ls=":", label="static load")
            ax.set_ylabel("wheel load P/P_s [-]")
        elif name == "qp":
            with np.errstate(divide="ignore", invalid="ignore"):
                wheels(ax, lambda i: np.where(result.wheel["P"][:, i] > 1.0,
                                              result.wheel["Q"][:, i] / result.wheel["P"][:, i],
                                              np.nan))
            ax.axhline(float(ind["nadal_Q_over_P"]), color="k", lw=0.8, ls="--",
                       label=f"Nadal's limit {float(ind['nadal_Q_over_P']):.2f}")
            ax.axhline(0.8, color="k", lw=0.6, ls=":", label="Q/P 0.8 (Japanese limit)")
            ax.set_ylabel("Q/P [-]\n(gaps: wheel in the air)")
        elif name == "lift":
            wheels(ax, lambda i: result.wheel["lift"][:, i], 1e3)
            ax.axhline(float(ind["flange_height_m"]) * 1e3, color="k", lw=0.8, ls=":",
                       label="flange height")
            ax.set_ylabel("wheel lift [mm]")
        elif name == "roll":
            _roll_panel(ax, t, np.degrees(col("body_roll")),
                        np.degrees(float(par["par"].get("roll_limit", np.nan))))
        ax.grid(alpha=0.3)
        if result.derailed:
            ax.axvline(result.derail_time, color="r", lw=0.8, label="derailment")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(_run_title(result), fontsize=9)
    return _save(fig, path, dpi=100)


def _roll_panel(ax, t, roll_deg, limit_deg) -> None:
    """The car body's roll against its overturning roll: the limit as a line where the roll
    comes near it, else named in the panel (a legend line off the axis helps no one)."""
    ax.plot(t, roll_deg, color="k", lw=0.9, label="car body")
    if np.isfinite(limit_deg):
        r = float(np.nanmax(np.abs(roll_deg))) if t.size else 1.0
        if r > 0.5 * limit_deg:
            ax.axhline(limit_deg, color="C1", lw=0.8, ls="--",
                       label=f"overturning roll {limit_deg:.1f} deg")
            ax.axhline(-limit_deg, color="C1", lw=0.8, ls="--")
            top = limit_deg
        else:
            top = 2.0 * max(r, 0.1)
            ax.text(0.99, 0.04, f"overturning roll {limit_deg:.1f} deg, off this scale",
                    transform=ax.transAxes, ha="right", va="bottom", fontsize=7, color="C1")
        ax.set_ylim(-1.1 * top, 1.1 * top)
    ax.set_ylabel("car body roll [deg]")


#: markers and colours of the derailment modes (also readable in greyscale by the marker)
MODE_MARKS = {"jumping": ("^", "C3"), "mounting": ("s", "C0"), "overturning": ("D", "C1"),
              "lift": ("v", "C4"), "unloading": ("x", "C5"), "Q/P": ("P", "C6"),
              "": ("o", "C2")}
#: line styles of the --compare curves: told apart in greyscale print
COMPARE_STYLES = ("--", "-.", (0, (5, 1, 1, 1, 1, 1)), (0, (6, 2)), (0, (1, 3)))
#: the limit's peak-acceleration line: a style no compared curve has
ACCELERATION_STYLE = (0, (2, 2))


def limit_curve_figure(points, path, title="", others=None, paper_points=()) -> Path:
    """Limit amplitude against frequency like the paper's Fig. 14: the limit as a line with
    its points as filled markers by mode (rocking ringed), the search's runs faint (those above
    the plot as arrows at its top edge), comparison curves in greyscale-safe styles, and the
    limit's peak acceleration (2 pi f)^2 A in g on a second axis; ``paper_points``
    ((frequency, amplitude [m], what)) marked as the paper's."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(11.5, 6))
    f = np.array([p["frequency_hz"] for p in points])
    lim = np.array([p["limit_amplitude_m"] for p in points]) * 1000
    curves = [lim] + [np.array([q["limit_amplitude_m"] for q in pts]) * 1000
                      for pts in (others or {}).values()]
    finite = np.concatenate([c[np.isfinite(c)] for c in curves] + [np.zeros(1)])
    top = 1.3 * max(float(finite.max()), 1.0,
                    max((a * 1000 for _, a, _ in paper_points), default=0.0))
    ax.plot(f, lim, "k-", lw=1.5, label="derailment limit (this run)", zorder=4)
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
            ax.annotate("non-monotonic", (p["frequency_hz"], y), xytext=(4, -10),
                        textcoords="offset points", fontsize=7, color="C1")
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
        ax.plot([q["frequency_hz"] for q in pts], [q["limit_amplitude_m"] * 1000 for q in pts],
                color="0.3", ls=COMPARE_STYLES[k % len(COMPARE_STYLES)], lw=1.3, label=name,
                zorder=3)
    for k, (fp, a, what) in enumerate(paper_points):
        ax.scatter([fp], [a * 1000], marker="*", s=170, color=("C3", "C1")[k % 2],
                   edgecolors="k", linewidths=0.6, zorder=6, label=f"paper: {what}")
    ax.set_ylim(0.0, top)
    ax.set_xlabel("frequency of the track's lateral shaking [Hz]")
    ax.set_ylabel("amplitude of the shaking (0-peak) [mm]")
    ax.grid(alpha=0.3)
    if f.size:  # the limit's peak acceleration (2 pi f)^2 A, in g
        acc = (2 * np.pi * f) ** 2 * lim / 1000 / G
        ax2 = ax.twinx()
        ax2.plot(f, acc, color="C7", lw=0.9, ls=ACCELERATION_STYLE,
                 label="peak acceleration at the limit")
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


def mounting_figures(recs, folder) -> list:
    """Figs. 8-10 of the paper: Q/P in time (contact state marked), Q/P against the lateral
    displacement for three attack angles, and the mounting-limit Q/P against attack angle with
    Nadal's value."""
    plt = _plt()
    folder = Path(folder)
    paths = []
    # Fig. 8: the zero-angle case of the largest mu (else the first)
    mus = sorted({r["mu"] for r in recs})
    pick = min(recs, key=lambda r: (abs(r["attack_angle_rad"]), -r["mu"]))
    fig, ax = plt.subplots(figsize=(9, 4.5))
    t, qp, c = pick["time"], pick["q_over_p"], pick["contact"]
    ax.plot(t, qp, "k-", lw=0.8, label="Q/P, right wheel")
    for code, col, lab in ((2, "C1", "two-point contact"), (3, "C3", "flange contact")):
        m = c == code
        if m.any():
            ax.scatter(t[m], np.full(m.sum(), -0.15), marker="|", color=col, s=30, label=lab)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("Q/P [-]")
    import textwrap

    ax.set_title(textwrap.fill(f"Q/P in time, attack angle {pick['attack_angle_rad']:g} rad, "
                               f"mu {pick['mu']:g}: {pick['message']}", 80), fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    paths.append(_save(fig, folder / "mounting_q_over_p_time.png"))
    # Fig. 9
    fig, ax = plt.subplots(figsize=(7, 5))
    for target in (-0.03, 0.0, 0.03):
        cand = [r for r in recs if abs(r["attack_angle_rad"] - target) < 1e-9]
        if not cand:
            continue
        r = max(cand, key=lambda r: r["mu"])
        ax.plot(-r["lateral_m"] * 1000, r["q_over_p"], lw=0.9,
                label=f"attack angle {target:+.2f} rad, mu {r['mu']:g}")
    ax.set_xlabel("lateral displacement of the wheelset toward the right rail [mm]")
    ax.set_ylabel("Q/P, right wheel [-]")
    ax.set_title(f"single wheelset: Q/P against lateral displacement (Fig. 9), "
                 f"{_method(recs)}", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    paths.append(_save(fig, folder / "mounting_q_over_p_displacement.png"))
    # Fig. 10
    fig, ax = plt.subplots(figsize=(7, 5))
    for k, mu in enumerate(mus):
        rs = sorted((r for r in recs if r["mu"] == mu), key=lambda r: r["attack_angle_rad"])
        ax.plot([r["attack_angle_rad"] for r in rs], [r["limit_q_over_p"] for r in rs], "o-",
                color=f"C{k}", label=f"mounting limit, mu = {mu:g}")
        ax.axhline(rs[0]["nadal_q_over_p"], color=f"C{k}", ls="--", lw=0.8,
                   label=f"Nadal, mu = {mu:g}")
    ax.set_xlabel("attack angle [rad]")
    ax.set_ylabel("mounting-limit Q/P [-]")
    ax.set_title(f"single wheelset: mounting-limit Q/P against attack angle (Fig. 10), "
                 f"{_method(recs)}", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    paths.append(_save(fig, folder / "mounting_limit.png"))
    return paths


def _method(recs) -> str:
    """The creep method of a set of mounting cases, for a title."""
    methods = sorted({r.get("creep_method", "fastsim") for r in recs})
    return ", ".join(methods) + " creep"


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
    picks = [k for k, n in enumerate(modes.name) if n in ("lower sway", "upper sway")][:n_lateral]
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
