"""The viaduct deck (derail.track.structure): the piecewise-exact SDOF recurrence against the
closed-form steady state of a harmonic ground motion, against an independent integrator
(Newmark's average acceleration on a 20 times finer grid) on the Kobe record's response
spectrum, and the rigid limit T -> 0."""

import math

import numpy as np
import pytest

from derail.errors import InputError
from derail.run.scenario import SCENARIO_DIR
from derail.track import excitation as ex
from derail.track.structure import (
    check_structure,
    deck_motion,
    pseudo_spectral_acceleration,
    sdof_response,
)

KOBE_NS = SCENARIO_DIR.parent / "records" / "kobe_kjma_rsn1106" / "RSN1106_KOBE_KJM000.AT2"


@pytest.mark.parametrize("ratio", [0.5, 0.9, 1.0, 1.6, 3.0])
@pytest.mark.parametrize("zeta", [0.02, 0.05, 0.2])
def test_harmonic_steady_state_is_the_closed_form(ratio, zeta):
    """Absolute acceleration of the deck under a_g = A sin(W t): transmissibility
    sqrt(1 + (2 zeta r)^2) / sqrt((1 - r^2)^2 + (2 zeta r)^2), r = W / w."""
    period, amp = 0.8, 2.0
    w = 2 * math.pi / period
    big_w = ratio * w
    dt = period / 200
    t = dt * np.arange(int((6.0 / zeta + 30) * period / dt))
    _, _, a_abs = sdof_response(amp * np.sin(big_w * t), dt, period, zeta)
    last = t > t[-1] - 5 * 2 * math.pi / big_w
    r = ratio
    expected = amp * math.sqrt(1 + (2 * zeta * r) ** 2) / math.sqrt((1 - r * r) ** 2
                                                                     + (2 * zeta * r) ** 2)
    assert np.max(np.abs(a_abs[last])) == pytest.approx(expected, rel=0.01)


def _newmark_psa(acc, dt, period, zeta, sub=20):
    """Pseudo-spectral acceleration by Newmark's average acceleration method on the record
    linearly interpolated to dt / sub (an integrator independent of the exact recurrence)."""
    h = dt / sub
    t = dt * np.arange(acc.size)
    tf = np.arange(0.0, t[-1], h)
    p = -np.interp(tf, t, acc)
    w = 2 * math.pi / period
    k, c = w * w, 2 * zeta * w
    keff = k + 2 * c / h + 4 / h**2
    u = v = 0.0
    a = p[0]
    peak = 0.0
    for i in range(1, tf.size):
        rhs = p[i] + (4 / h**2) * u + (4 / h) * v + a + c * (2 / h * u + v)
        un = rhs / keff
        vn = 2 / h * (un - u) - v
        a = 4 / h**2 * (un - u) - 4 / h * v - a
        u, v = un, vn
        peak = max(peak, abs(u))
    return w * w * peak


@pytest.mark.parametrize("period", [0.3, 1.0, 2.0])
def test_kobe_spectrum_matches_an_independent_integrator(period):
    rec = ex.read_record(KOBE_NS)
    acc = rec.acc[: int(20.0 / rec.dt)]  # the strong motion: the first 20 s
    ours = pseudo_spectral_acceleration(acc, rec.dt, period, 0.05)
    assert ours == pytest.approx(_newmark_psa(acc, rec.dt, period, 0.05), rel=0.05)
    assert ours > 2.0  # the Kobe record's spectrum is in m/s^2 and strong at these periods


def test_rigid_deck_is_the_ground():
    rec = ex.read_record(KOBE_NS)
    ground = ex.process_record(rec)
    assert deck_motion(ground, 0.0, 0.05) is ground
    near = deck_motion(ground, 0.02, 0.05)  # 50 Hz: far above the record's content
    assert np.max(np.abs(near.disp - ground.disp)) < 1e-3 * np.max(np.abs(ground.disp))
    assert np.max(np.abs(near.acc - ground.acc)) < 0.05 * np.max(np.abs(ground.acc))


def test_bad_structure_values_are_refused():
    with pytest.raises(InputError, match="period"):
        check_structure(-1.0, 0.05)
    with pytest.raises(InputError, match="damping ratio"):
        check_structure(1.0, 5.0)


def test_response_spectrum_is_the_recurrence_and_tends_to_the_pga():
    """The filter form gives the recurrence's numbers; a stiff oscillator (T -> 0) follows
    the ground, so its pseudo-spectral acceleration tends to the PGA (a rigid body's limit)."""
    from derail.track.structure import pseudo_spectral_acceleration, response_spectrum

    rec = ex.process_record(ex.read_record(KOBE_NS), highpass_hz=0.05)
    periods = [0.3, 1.0, 3.0]
    fast = response_spectrum(rec.acc, rec.dt, periods, 0.05)
    slow = [pseudo_spectral_acceleration(rec.acc, rec.dt, t, 0.05) for t in periods]
    np.testing.assert_allclose(fast, slow, rtol=1e-9)
    pga = float(np.max(np.abs(rec.acc)))
    assert abs(response_spectrum(rec.acc, rec.dt, [0.005], 0.05)[0] - pga) < 0.01 * pga
