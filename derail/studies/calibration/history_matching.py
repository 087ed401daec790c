"""History matching (Craig et al. 1997; Vernon et al. 2010): which cars within the spans of
their values can give the observed outputs, found in waves.

The inputs live on the unit cube over the vehicle's free values (``sampling.from_unit``). A
target is an observed output with its own uncertainty (``Target``). After each wave of
direct runs an emulator per target (a Gaussian process) predicts the output and its
uncertainty at any point; a point is implausible when its predicted output lies more than
CUTOFF standard deviations (the emulator's and the target's together) from what was
observed. The not-implausible region (NROY) is kept on a fixed pool of points of the cube,
cut down by every wave's emulators; the next wave's cars are a space-filling subset of what
is left. A car is accepted only on its own direct runs, never on an emulator's word.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

#: a point is implausible beyond this many standard deviations (Pukelsheim's three-sigma
#: rule for unimodal distributions, the usual cutoff since Craig et al. 1997)
CUTOFF = 3.0


@dataclass(frozen=True)
class Target:
    """One observed output: ``name``, ``observed`` (z), the accepted interval
    [``low``, ``high``] (-inf/inf where open) and ``sigma``, the target's own standard
    deviation (observation and model discrepancy) in the output's unit."""

    name: str
    observed: float
    low: float
    high: float
    sigma: float

    @property
    def one_sided(self) -> bool:
        """An upper bound only ("at most"): implausible only above ``high``."""
        return self.low == -math.inf

    def accepts(self, y: float) -> bool:
        """A direct run's output meets the target."""
        return bool(self.low <= y <= self.high)

    def implausibility(self, mean, sd):
        """|z - E[f]| / sqrt(Var[f] + sigma^2); for an upper bound only the excess above
        ``high`` counts."""
        mean, sd = np.asarray(mean, float), np.asarray(sd, float)
        miss = np.maximum(mean - self.high, 0.0) if self.one_sided else np.abs(
            mean - self.observed)
        return miss / np.sqrt(sd ** 2 + self.sigma ** 2)


class Emulator:
    """A Gaussian process of one output over the unit cube: a constant times a squared
    exponential with a length per input (inputs that do not matter take long lengths) plus a
    white-noise term (the search's tolerance and what the inputs do not explain), fitted by
    maximum likelihood (scikit-learn); ``predict`` gives its mean and standard deviation."""

    def __init__(self, x, y, seed: int = 0, restarts: int = 2):
        from sklearn.gaussian_process import GaussianProcessRegressor
        from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

        x, y = np.asarray(x, float), np.asarray(y, float)
        d = x.shape[1]
        kernel = (ConstantKernel(1.0, (1e-3, 1e3))
                  * RBF(np.full(d, 0.5), (0.05, 100.0))
                  + WhiteKernel(1e-2, (1e-8, 1.0)))
        self.gp = GaussianProcessRegressor(kernel, normalize_y=True,
                                           n_restarts_optimizer=restarts, random_state=seed)
        with warnings.catch_warnings():  # a length at its bound: that input does not matter
            warnings.simplefilter("ignore")
            self.gp.fit(x, y)
        self.x, self.y = x, y

    def predict(self, x):
        """(mean, standard deviation) at the rows of ``x``."""
        m, s = self.gp.predict(np.asarray(x, float), return_std=True)
        return m, s

    def leave_one_out(self) -> np.ndarray:
        """The standardised leave-one-out errors (y_i - m_-i) / s_-i with the fitted
        hyperparameters (closed form: Rasmussen & Williams 2006, Eq. 5.12); an emulator to
        trust has about 95 % of them within 2 and none far beyond 3."""
        k = self.gp.kernel_(self.x)
        yn = (self.y - self.gp._y_train_mean) / self.gp._y_train_std
        kinv = np.linalg.inv(k + 1e-10 * np.eye(len(k)))
        d = np.diag(kinv)
        return (kinv @ yn) / d * np.sqrt(d)

    def important(self, names, n: int = 5) -> list:
        """The ``n`` inputs with the shortest fitted lengths (the output follows them most)."""
        lengths = np.atleast_1d(self.gp.kernel_.k1.k2.length_scale)
        order = np.argsort(lengths)[:n]
        return [(names[i], float(lengths[i])) for i in order]


def implausibility(emulators: dict, targets, x) -> np.ndarray:
    """The largest implausibility over the targets at the rows of ``x``."""
    worst = np.zeros(len(x))
    for t in targets:
        m, s = emulators[t.name].predict(x)
        worst = np.maximum(worst, t.implausibility(m, s))
    return worst


def maximin(points, n: int, seed: int) -> np.ndarray:
    """Indices of ``n`` rows of ``points`` spread over them: greedy maximin (each next row
    the one farthest from those taken), from a seeded first row."""
    points = np.asarray(points, float)
    if len(points) <= n:
        return np.arange(len(points))
    rng = np.random.default_rng(seed)
    take = [int(rng.integers(len(points)))]
    dist = np.linalg.norm(points - points[take[0]], axis=1)
    for _ in range(n - 1):
        j = int(np.argmax(dist))
        take.append(j)
        dist = np.minimum(dist, np.linalg.norm(points - points[j], axis=1))
    return np.array(take)


@dataclass
class Wave:
    """What a wave's emulators say: the pool's not-implausible mask after it, each target's
    emulator, its leave-one-out errors."""

    nroy: np.ndarray
    emulators: dict
    loo: dict


def refocus(x, outputs: dict, targets, pool, nroy, seed: int) -> Wave:
    """One wave of history matching: emulators fitted to the runs so far (``x`` the unit
    points, ``outputs`` {target: values}), the pool's NROY mask cut down by them."""
    ems = {t.name: Emulator(x, outputs[t.name], seed=seed) for t in targets}
    keep = np.array(nroy, bool)
    if keep.any():
        keep[keep] = implausibility(ems, targets, pool[keep]) < CUTOFF
    return Wave(nroy=keep, emulators=ems, loo={k: e.leave_one_out() for k, e in ems.items()})
