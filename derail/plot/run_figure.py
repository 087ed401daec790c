"""The figure of one run: the wheelsets' and the body's response against time."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from derail.constants import GRAVITY
from derail.plot.canvas import _plt, _save

RUN_PANELS = ("lateral", "acceleration", "y_wr", "load", "qp", "lift", "roll", "offset")
DEFAULT_RUN_PANELS = ("lateral", "y_wr", "load", "qp", "lift", "roll")
#: the wheels' names, colours and widths: the right wheel's line the wider, so that it shows
#: around the left one where the two coincide (a car at rest)
SIDES = (("right", "C0", 1.6), ("left", "C3", 0.9))


def _excitation_text(sc: dict) -> str:
    """The lateral input as it ran (after any override): its kind and values."""
    ex = (sc.get("excitation") or {}).get("lateral") or {}
    kind = ex.get("type", "none")
    if kind in ("sine", "artificial"):
        return (f"{kind} lateral wave {float(ex.get('amplitude', 0)) * 1e3:g} mm at "
                f"{float(ex.get('frequency', 0)):g} Hz")
    if kind == "record":
        factor = float(ex.get("factor", 1.0))
        return (f"record {Path(str(ex.get('file', ''))).name}"
                + (f" x {factor:g}" if factor != 1.0 else ""))
    return "irregularity" if sc.get("irregularity") else "no shaking"


#: the derailment instant's mark: a colour no wheel, wheelset or limit line of the figure has
DERAIL_MARK = {"color": "m", "lw": 1.2, "ls": "-"}


def _run_title(result) -> str:
    """Two lines: the scenario's name and what ran (vehicle, speed, input: the values of the
    run, not those of the file it came from), then the outcome in short (the whole message
    is the command's)."""
    from derail.contact.profiles import profile_label
    from derail.run.result import wheel_label

    sc = result.scenario
    veh = profile_label((sc.get("vehicle") or {}).get("name", ""))
    name = sc.get("name") or "run"
    head = (f"{name}: {veh} car at {float(sc.get('speed_kmh', 0)):g} km/h, "
            f"{_excitation_text(sc)}")
    if result.derailed:
        from derail.run.simulate import outcome_name

        what = (f"derailed: {outcome_name(result.derail_mode, result.derail_rocking)} of "
                f"{wheel_label(result.derail_wheel)} at {result.derail_time:.3f} s")
        post = result.info.get("post_derailment")
        if post:
            j = post["largest_offset_wheelset"]
            what += (f"; then wheelset {j} {post['wheelset_offset_m'][j - 1] * 1e3:.0f} mm "
                     "off its track" + ("; the car overturned" if post["overturned"] else ""))
    else:
        what = result.message.split(";")[0]
    return head + "\n" + what


def trajectory_figure(result, path, wheelset: int | None = None, panels=None,
                      paper_axis_s: float | None = None) -> Path:
    """A run at a glance, like the paper's Figs. 11-13, for one wheelset (right and left
    wheel in each panel): the lateral motion of the wheelset and the rails, the car body's
    lateral acceleration over the wheelset's truck, y_wr against the flange (y_J) and tip
    (y_tip) lines fitted to the data, the wheel load P/P_s, Q/P with Nadal's limit, the wheel
    lift with the flange height, the car body's roll with the overturning roll; the
    derailment instant marked in every panel. ``wheelset`` is the array index 0..3 (labels
    count from 1, front first, as the paper does); ``panels`` a choice of RUN_PANELS;
    ``paper_axis_s``: a second time axis on top, the run's time less this (the paper's own
    axis for a record it plots from another start)."""
    from derail.kernels.layout import STATE_NAMES

    post = result.info.get("post_derailment")
    panels = list(panels or (DEFAULT_RUN_PANELS + (("offset",) if post else ())))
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
        for side, (label, color, width) in enumerate(SIDES):
            ax.plot(t, values(2 * j + side) * unit_scale, color=color, lw=width,
                    label=f"wheelset {j + 1} {label}")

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
                ax.plot(t, np.gradient(vy, t) / GRAVITY, color="k", lw=0.8,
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
            ax.axhline(float(ind["nadal_q_over_p"]), color="k", lw=0.8, ls="--",
                       label=f"Nadal's limit {float(ind['nadal_q_over_p']):.2f}")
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
        elif name == "offset":
            _offset_panel(ax, result, post)
        ax.grid(alpha=0.3)
        if result.derailed:
            ax.axvline(result.derail_time, label="derailment", **DERAIL_MARK)
        mark_transitions(ax, result.info)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8)
    axes[-1].set_xlabel("time [s]")
    if paper_axis_s is not None:
        _paper_axis(axes[0], paper_axis_s)
    fig.suptitle(_run_title(result), fontsize=9)
    return _save(fig, path, dpi=100)


def mark_transitions(ax, info: dict) -> None:
    """Shade the curve's transitions (info["curve"]["transitions_s"]: the times the car's
    centre passes their ends) on ``ax``, once labelled."""
    spans = (info.get("curve") or {}).get("transitions_s") or []
    for k, (t0, t1) in enumerate(spans):
        ax.axvspan(t0, t1, color="tab:orange", alpha=0.12, lw=0,
                   label="curve's transition" if k == 0 else None)


def _paper_axis(ax, offset: float) -> None:
    """A second time axis on top of ``ax``: the run's time less ``offset``."""
    top = ax.secondary_xaxis("top", functions=(lambda x: x - offset, lambda x: x + offset))
    top.set_xlabel(f"time on the paper's axis [s] (the record's less {offset:g} s)",
                   fontsize=8)


def _offset_panel(ax, result, post) -> None:
    """Every wheelset's lateral offset from its track position (and the car body's, from the
    mean of theirs) against the scenario's containment offset, if it gives one."""
    t = result.time
    off = result.wheel["offset"][:, 0::2]
    n = off.shape[1]
    for k in range(n):  # the wheelsets often move as one: wider lines first, each seen
        ax.plot(t, off[:, k] * 1e3, lw=0.9 + 1.3 * (n - 1 - k), alpha=0.8,
                label=f"wheelset {k + 1}")
    ws = [f"wheelset{k + 1}_y" for k in range(off.shape[1])]
    from derail.kernels.layout import STATE_NAMES

    track = np.mean([result.state[:, STATE_NAMES.index(n)] - off[:, k]
                     for k, n in enumerate(ws)], axis=0)
    ax.plot(t, (result.state[:, STATE_NAMES.index("body_y")] - track) * 1e3, color="k", lw=0.9,
            ls="--", label="car body")
    limit = (post or {}).get("containment_offset_m") or 0.0
    if limit > 0.0:
        for sign in (1, -1):
            ax.axhline(sign * limit * 1e3, color="C3", lw=0.8, ls=":",
                       label=f"containment {limit * 1e3:.0f} mm" if sign > 0 else None)
    ax.set_ylabel("offset from track\n[mm] (left +)")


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
