"""The figures of the single-wheelset mounting study (the paper's Figs. 8-10)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from derail.plot.canvas import _plt, _save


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
