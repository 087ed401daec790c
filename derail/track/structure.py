"""A structure between the ground and the track: the deck of a viaduct as a linear
single-degree-of-freedom oscillator of natural period T and damping ratio zeta, driven at its
base by the ground motion. The track moves with the deck, so the vehicle sees the deck's
absolute motion.

Relative displacement u of the deck to the ground: u'' + 2 zeta w u' + w^2 u = -a_g(t),
w = 2 pi / T, from rest. It is integrated exactly for a ground acceleration linear between
samples (Nigam & Jennings 1969, "Calculation of response spectra from strong-motion
earthquake records", BSSA 59(2)): the state (u, u') advances by the exact transition of the
linear system over each sample, here taken from the matrix exponential of the system
augmented with the input and its slope (the same recurrence in matrix form). The deck's
absolute displacement and velocity are the ground's plus (u, u'); its absolute acceleration is
-(2 zeta w u' + w^2 u). T = 0 is a rigid deck: the ground motion itself.
"""

from __future__ import annotations

import math

import numpy as np

from derail.errors import InputError

#: no viaduct or embankment of a railway is stiffer than this; below it the deck is the ground
RIGID_PERIOD_S = 1e-3


def check_structure(period, damping, where="structure") -> tuple[float, float]:
    """(T, zeta) validated: T >= 0 s (0: no structure), 0 <= zeta < 1."""
    try:
        t, z = float(period), float(damping)
    except (TypeError, ValueError):
        raise InputError(f"{where}: period and damping must be numbers, got {period!r}, "
                         f"{damping!r}") from None
    if not (math.isfinite(t) and 0.0 <= t <= 20.0):
        raise InputError(f"{where}: the structure's period must be 0 (no structure) to 20 s, "
                         f"got {t:g}")
    if not (math.isfinite(z) and 0.0 <= z < 1.0):
        raise InputError(f"{where}: the damping ratio must be in [0, 1) (0.05 is 5 %), got "
                         f"{z:g}")
    return t, z


def transition(period: float, damping: float, dt: float):
    """(Phi, Gamma0, Gamma1): (u, u')_{k+1} = Phi (u, u')_k + Gamma0 a_k + Gamma1 (a_{k+1} -
    a_k) / dt, exact for a ground acceleration linear over the step."""
    from scipy.linalg import expm

    w = 2.0 * math.pi / period
    m = np.zeros((4, 4))
    m[0, 1] = 1.0
    m[1, 0] = -w * w
    m[1, 1] = -2.0 * damping * w
    m[1, 2] = -1.0  # the input -a_g
    m[2, 3] = 1.0  # a_g' = slope, constant over the step
    e = expm(m * dt)
    return e[:2, :2], e[:2, 2], e[:2, 3]


def sdof_response(acc, dt: float, period: float, damping: float):
    """Relative displacement u, velocity u' and absolute acceleration of the oscillator under
    the ground acceleration ``acc`` sampled every ``dt`` (from rest)."""
    acc = np.asarray(acc, dtype=float)
    phi, g0, g1 = transition(period, damping, dt)
    n = acc.size
    x = np.zeros((n, 2))
    slope = np.diff(acc, append=acc[-1]) / dt
    s = np.zeros(2)
    for k in range(n - 1):
        s = phi @ s + g0 * acc[k] + g1 * slope[k]
        x[k + 1] = s
    w = 2.0 * math.pi / period
    u, v = x[:, 0], x[:, 1]
    return u, v, -(2.0 * damping * w * v + w * w * u)


def deck_motion(ground, period: float, damping: float):
    """The deck's absolute motion (a TimeHistory) under the ground's TimeHistory; the ground
    itself when the period is below RIGID_PERIOD_S."""
    from derail.track.excitation import TimeHistory

    period, damping = check_structure(period, damping)
    if period < RIGID_PERIOD_S:
        return ground
    u, v, a_abs = sdof_response(ground.acc, ground.dt, period, damping)
    meta = dict(ground.meta or {})
    meta.update({"structure_period_s": period, "structure_damping": damping,
                 "ground_pga_m_s2": float(np.max(np.abs(ground.acc))),
                 "ground_pgd_m": float(np.max(np.abs(ground.disp)))})
    return TimeHistory(ground.disp + u, ground.vel + v, a_abs, ground.dt, ground.t0,
                       name=f"{ground.name} on a deck T = {period:g} s, zeta = {damping:g}",
                       meta=meta)


def pseudo_spectral_acceleration(acc, dt, period, damping) -> float:
    """w^2 max |u|: the pseudo-spectral acceleration of the record at (T, zeta)."""
    u, _, _ = sdof_response(acc, dt, period, damping)
    return (2.0 * math.pi / period) ** 2 * float(np.max(np.abs(u)))


def response_spectrum(acc, dt: float, periods, damping: float = 0.05):
    """The pseudo-spectral acceleration w^2 max|u| at each period: the recurrence of
    ``sdof_response`` run as a linear filter (its two-state system turned into transfer
    functions for the input and its slope, scipy.signal.lfilter), the same numbers to
    round-off at a fraction of the cost."""
    from scipy.signal import lfilter, ss2tf

    acc = np.asarray(acc, dtype=float)
    slope = np.diff(acc, append=acc[-1]) / dt
    out = []
    for period in periods:
        phi, g0, g1 = transition(float(period), damping, dt)
        b = np.column_stack([g0, g1])
        num, den = ss2tf(phi, b, np.array([[1.0, 0.0]]), np.zeros((1, 2)), input=0)
        u = lfilter(num[0], den, acc)
        num, den = ss2tf(phi, b, np.array([[1.0, 0.0]]), np.zeros((1, 2)), input=1)
        u = u + lfilter(num[0], den, slope)
        # lfilter gives x_k from the inputs up to k; the recurrence's x_(k+1): shift by one
        u = np.concatenate([[0.0], u[:-1]])
        out.append((2.0 * math.pi / float(period)) ** 2 * float(np.max(np.abs(u))))
    return np.array(out)
