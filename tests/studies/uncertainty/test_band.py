"""The band's statistics against independent references: the rank influence (PRCC) and the
lognormal fragility fit."""

import math

import numpy as np
import pytest

from derail.studies.curves.curve_options import CurveOptions
from derail.studies.engine.points import SampleCurve
from derail.studies.uncertainty import band


def test_prcc_ranks_the_parameter_the_limit_follows_first():
    """y depends on a (monotone, nonlinear) and weakly on b, not on c: PRCC ranks a first and
    near 1 (a monotone relation has rank correlation 1 once the others are removed), c
    last and near 0."""
    rng = np.random.default_rng(0)
    n = 60
    x = rng.random((n, 3))
    y = np.exp(3 * x[:, 0]) + 0.3 * x[:, 1]
    ranked = band.influence(_fake_result(x, y, ["a", "b", "c"]))[1.0]
    assert [r[0] for r in ranked][0] == "a" and ranked[0][1] > 0.95
    assert ranked[-1][0] == "c" and abs(ranked[-1][1]) < 0.3 and ranked[-1][2] > 0.01


def test_fragility_fit_is_the_lognormal_maximum_likelihood():
    from scipy import stats

    rng = np.random.default_rng(1)
    a = np.exp(rng.normal(math.log(0.12), 0.25, 200))
    fit = band.fragility(np.concatenate([a, [math.inf]]))
    shape, _, scale = stats.lognorm.fit(a, floc=0.0)
    assert fit["theta_m"] == pytest.approx(scale, rel=1e-6)
    assert fit["beta"] == pytest.approx(shape, rel=1e-6)
    assert fit["n"] == 200 and fit["censored"] == 1


def _fake_result(x, y, names):
    from derail.studies.engine.points import CurvePoint

    def point(a):
        return CurvePoint(frequency_hz=1.0, limit_amplitude_m=float(a), mode="jumping",
                          wheel=0, rocking=False, non_monotonic=False, method="margin")

    samples = [SampleCurve(sample=i, values=dict(zip(names, map(float, row), strict=True)),
                              points=[point(a)]) for i, (row, a) in enumerate(zip(x, y,
                                                                                  strict=True))]
    return {"samples": samples, "parameters": names, "options": _Fake([1.0]),
            "nominal": [point(np.median(y))]}


# ------------------------------------------------------------------------ the statistics
class _Fake:
    def __init__(self, freqs):
        self.curve = CurveOptions(frequencies=freqs)


def test_a_percentile_reaching_a_censored_sample_is_inf_without_a_warning():
    import warnings

    x = np.linspace(0.0, 1.0, 10)[:, None]
    y = np.array([0.1 * (k + 1) for k in range(8)] + [math.inf, math.inf])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # inf - inf in the interpolation would warn
        b = band.band(_fake_result(x, y, ["a"]))
    # 10 samples: p50 between the 5th and 6th (0.5, 0.6), p95 among the censored ones
    assert b["p50_m"] == [pytest.approx(0.55)] and b["p95_m"] == [math.inf]
    assert b["p05_m"] == [pytest.approx(0.1 + 0.45 * 0.1)]
