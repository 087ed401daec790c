"""The band and fragility figures of the uncertainty study: readable text."""

import numpy as np

from derail.plot import curve_figure as curve

from .figure_text import _check, text_problems  # noqa: F401


def test_uncertainty_figures(drawn, tmp_path, monkeypatch):
    from derail.plot import band_figures
    from derail.studies.uncertainty.band import fragility
    from derail.studies.uncertainty.uncertainty_file import PAPER_POINTS

    f = [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0]
    rng = np.random.default_rng(2)
    nominal = np.array([0.37, 0.22, 0.16, 0.12, 0.13, 0.12, 0.07, 0.07, 0.06, 0.06, 0.06])
    lim = nominal * np.exp(rng.normal(0.0, 0.2, (64, len(f))))
    b = {"frequency_hz": f, "nominal_m": list(nominal), "samples": 64,
         **{f"p{q:02d}_m": list(np.percentile(lim, q, axis=0)) for q in (5, 50, 95)},
         "mode_share": {"jumping": [1.0] * 4 + [0.4] + [0.1] * 6,
                        "mounting": [0.0] * 4 + [0.6] + [0.9] * 6,
                        "overturning": [0.0] * 11},
         "fragility": [fragility(lim[:, j]) for j in range(len(f))]}
    what = "shinkansen car, 64 samples of 31 uncertain values (seed 1), 39dof, 200 km/h"
    band_figures.band_figure(b, tmp_path / "b.png", paper_points=PAPER_POINTS,
                             title=f"derailment limit, nominal and band: {what}")
    band_figures.fragility_figure(b, lim, tmp_path / "f.png", frequencies=[1.0, 1.5, 2.5],
                                  title=f"fragility: {what}")
    pts = [figures_point(fq, a) for fq, a in zip(f, nominal, strict=True)]
    curve.limit_curve_figure(pts, tmp_path / "c.png", paper_points=PAPER_POINTS,
                               title="derailment limit: 39-DOF model, guard, 9DOF and 3DOF")
    _check(drawn)


def figures_point(f, lim):
    from derail.studies.engine.points import CurvePoint

    return CurvePoint(frequency_hz=f, limit_amplitude_m=lim, mode="mounting", wheel=2,
                      rocking=False, non_monotonic=False, method="margin")
