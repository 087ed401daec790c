"""Runge-Kutta-Gill (MODEL section 12) is fourth order: on the linear oscillator x'' = -w^2 x
the global error of the state after a fixed time falls 16-fold per halving of the step
(analytic solution x = cos(w t), x' = -w sin(w t)). The state's norm is measured: after whole
periods the position alone would show the amplitude error, of fifth order, and hide the phase
error, of fourth."""

import math

import numpy as np

from derail.kernels.rk_gill import (
    GILL_A,
    GILL_B,
    GILL_C,
    GILL_D,
    GILL_W2,
    GILL_W3,
    gill_stage2,
    gill_stage3,
    gill_stage4,
    gill_update,
)

W = 2 * math.pi


def _f(x, out):
    out[0] = x[1]
    out[1] = -W * W * x[0]


def _error(h, t_end=1.0):
    x = np.array([1.0, 0.0])
    f1, f2, f3, f4, tmp = (np.empty(2) for _ in range(5))
    for _ in range(int(round(t_end / h))):
        _f(x, f1)
        gill_stage2(x, h, f1, tmp)
        _f(tmp, f2)
        gill_stage3(x, h, f1, f2, tmp)
        _f(tmp, f3)
        gill_stage4(x, h, f2, f3, tmp)
        _f(tmp, f4)
        gill_update(x, h, f1, f2, f3, f4)
    return math.hypot(x[0] - math.cos(W * t_end), (x[1] + W * math.sin(W * t_end)) / W)


def test_fourth_order_on_a_linear_oscillator():
    errs = [_error(h) for h in (1 / 50, 1 / 100, 1 / 200, 1 / 400)]
    orders = [math.log2(a / b) for a, b in zip(errs, errs[1:], strict=False)]
    assert all(3.8 < p < 4.2 for p in orders), orders


def test_gill_coefficients():
    """Gill (1951): the weights sum to 6 and the stage-3/4 combinations are consistent
    (a + b = 1/2 and d - c = 1 for the stage arguments at t + h/2 and t + h)."""
    r2 = math.sqrt(2)
    assert math.isclose(GILL_A + GILL_B, 0.5)
    assert math.isclose(GILL_D - GILL_C, 1.0)
    assert 1 + GILL_W2 + GILL_W3 + 1 == 6.0
    assert math.isclose(GILL_W2, 2 - r2) and math.isclose(GILL_W3, 2 + r2)
