"""Figures of the uncertainty study (derail.studies.uncertainty.uncertainty_study): the
band of the limit against frequency with the modes' shares, and the fragility curves."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from derail.plot.canvas import _plt, _save
from derail.plot.curve_figure import MODE_MARKS


def band_figure(band: dict, path, title="", paper_points=()) -> Path:
    """Top: the nominal curve, the samples' median and 5-95 % band, ``paper_points``
    ((frequency, amplitude [m], label)) marked as the paper's. Bottom: the share of the
    samples per mode at each frequency (stacked)."""
    plt = _plt()
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(11.5, 7.5), sharex=True,
                                 gridspec_kw={"height_ratios": [3, 1.2]})
    f = np.array(band["frequency_hz"], dtype=float)
    mm = {k: np.array(band[k], dtype=float) * 1e3 for k in ("nominal_m", "p05_m", "p50_m",
                                                             "p95_m")}
    ax.fill_between(f, mm["p05_m"], mm["p95_m"], color="C0", alpha=0.22, lw=0,
                    label=f"5-95 % of {band['samples']} samples")
    ax.plot(f, mm["p50_m"], color="C0", ls="--", lw=1.4, label="median of the samples")
    ax.plot(f, mm["nominal_m"], "k-", marker="o", ms=4, lw=1.5, label="nominal vehicle")
    for k, (fp, a, lab) in enumerate(paper_points):
        ax.scatter([fp], [a * 1e3], marker="*", s=160, color=("C3", "C1")[k % 2],
                   edgecolors="k", linewidths=0.6, zorder=6, label=f"paper: {lab}")
    finite = np.concatenate([v[np.isfinite(v)] for v in mm.values()]
                            + [np.array([a * 1e3 for _, a, _ in paper_points] + [1.0])])
    ax.set_ylim(0.0, 1.15 * float(finite.max()))
    ax.set_ylabel("limit amplitude (0-peak) [mm]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    ax.set_title(title or "derailment limit: nominal and the band of the uncertain values",
                 fontsize=10, wrap=True)
    width = 0.7 * (float(np.min(np.diff(f))) if f.size > 1 else 0.25)
    bottom = np.zeros_like(f)
    for m, share in band["mode_share"].items():
        s = np.nan_to_num(np.array(share, dtype=float))
        if not s.any():
            continue
        bx.bar(f, s, width, bottom=bottom, color=MODE_MARKS.get(m, ("o", "0.6"))[1]
               if m != "none" else "0.8", label=m, edgecolor="k", linewidth=0.4)
        bottom += s
    bx.set_ylim(0.0, 1.0)
    bx.set_ylabel("share of samples")
    bx.set_xlabel("frequency of the track's lateral shaking [Hz]")
    bx.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
              title="mode at the limit", title_fontsize=8)
    bx.grid(alpha=0.3, axis="y")
    return _save(fig, path)


def fragility_figure(band: dict, limits_m, path, frequencies=None, title="") -> Path:
    """P(derailment | amplitude) at each of ``frequencies`` (default: up to five spread over
    the study): the samples' empirical distribution of the limit (steps) and the lognormal
    fit (line) with its median theta and log standard deviation beta."""
    from scipy.stats import norm

    plt = _plt()
    fig, ax = plt.subplots(figsize=(10.5, 5.5))
    freqs = list(band["frequency_hz"])
    pick = [f for f in (frequencies or _spread(freqs)) if f in freqs]
    lim = np.asarray(limits_m, dtype=float)
    finite = lim[np.isfinite(lim)]
    top = 1.25 * float(finite.max()) * 1e3 if finite.size else 1.0
    a = np.linspace(1e-3, top, 400)
    for k, fq in enumerate(pick):
        j = freqs.index(fq)
        col = f"C{k}"
        x = np.sort(lim[:, j]) * 1e3
        n = x.size
        ax.step(np.concatenate([[0.0], x, [top]]), np.concatenate([np.arange(n + 1) / n,
                [1.0]]), where="post", color=col, lw=1.0, alpha=0.8)
        fit = band["fragility"][j]
        if math.isfinite(fit["theta_m"]) and fit["beta"] > 0:
            ax.plot(a, norm.cdf(np.log(a / (fit["theta_m"] * 1e3)) / fit["beta"]), color=col,
                    lw=1.8, label=f"{fq:g} Hz: theta = {fit['theta_m'] * 1e3:.0f} mm, "
                                  f"beta = {fit['beta']:.2f}")
        else:
            ax.plot([], [], color=col, label=f"{fq:g} Hz (no spread to fit)")
    ax.plot([], [], color="0.4", lw=1.0, label="samples (empirical)")
    ax.set_xlim(0.0, top)
    ax.set_ylim(0.0, 1.02)
    ax.set_xlabel("amplitude of the shaking (0-peak) [mm]")
    ax.set_ylabel("P(derailment | amplitude)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
              title="lognormal fit (maximum likelihood)", title_fontsize=8)
    ax.set_title(title or "fragility: probability of derailment over the uncertain values",
                 fontsize=10, wrap=True)
    return _save(fig, path)


def _spread(freqs, most=5) -> list:
    if len(freqs) <= most:
        return list(freqs)
    idx = np.unique(np.round(np.linspace(0, len(freqs) - 1, most)).astype(int))
    return [freqs[i] for i in idx]
