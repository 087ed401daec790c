"""The margin search: whatever the safety margins say, the limit is the first derailing grid
amplitude of a monotone response, proven by a derailing run at it and a safe run one grid step
below; the margins only change how many runs it takes."""

import math
import random

import pytest

from derail.errors import InputError
from derail.studies.curves import limit_curve as lc
from derail.studies.curves.curve_file import POINT_FROM_RUN
from derail.studies.curves.curve_options import CurveOptions
from derail.studies.engine import search as sr
from derail.studies.engine.runners import WaveRunner

TOL = 1e-3


def _shapes(lim):
    """Margin laws below the limit (a run derails iff a >= lim): smooth with a threshold and
    any convexity, a wheel that jumps (no warning), one that is not monotone, one that says
    "nearly there" far too early, and one that never rises."""
    def threshold(p, a0=0.6):
        return lambda a: 0.0 if a < a0 * lim else min(0.999, ((a - a0 * lim) / (lim - a0 * lim))
                                                      ** p)
    return {
        "threshold p=0.5": threshold(0.5), "threshold p=1": threshold(1.0),
        "threshold p=2": threshold(2.0), "threshold p=3": threshold(3.0, 0.3),
        "jump": lambda a: 0.2 * a / lim,
        "wavy": lambda a: min(0.999, max(0.0, (a / lim) ** 2 + 0.1 * math.sin(60 * a / lim))),
        "early": lambda a: min(0.999, 3.0 * a / lim),
        "flat": lambda a: 0.0,
    }


def _fake(limits, law, derails=None):
    """A stand-in for the vehicle whose climb margin follows ``law(a)`` below the limit
    (and passes 1 at it); ``derails(f, a)`` overrides the monotone outcome."""
    def evaluate(f, a):
        d = derails(f, a) if derails else a >= limits[f] - 1e-12
        m = 1.0 + 1e-3 if d else law(a)
        return {"frequency_hz": f, "amplitude_m": a, "derailed": d, "status": int(d),
                "mode": "mounting" if d else "", "wheel": 2 if d else -1,
                **{k: 0.0 for k in POINT_FROM_RUN if k not in ("mode", "wheel")},
                "margin_climb": m, "margin_roll": 0.2 * a / limits[f],
                "margin_lift": 0.0}
    return evaluate


def _proof(p):
    """The limit is a derailing run and a run one grid step below it is safe (or is 0)."""
    k = round(p["limit_amplitude_m"] / TOL)
    by_k = {round(r["amplitude_m"] / TOL): r for r in p["runs"]}
    return by_k[k]["derailed"] and (k == 1 or not by_k[k - 1]["derailed"])


@pytest.mark.parametrize("lim", [0.0123, 0.0551, 0.1302, 0.2634, 0.7])
def test_any_margin_law_gives_the_first_derailing_grid_point(lim):
    expect = math.ceil(lim / TOL - 1e-9) * TOL
    opts = CurveOptions(frequencies=[1.0], tol_m=TOL).validated()
    for name, law in _shapes(lim).items():
        ev = _fake({1.0: lim}, law)
        for guess in (None, lim, 0.9 * lim, 1.2 * lim, 0.01, 0.9):
            for slope in (None, 0.5, 6.0, 100.0):
                p = lc.solve_point(ev, 1.0, opts, guess=guess, slope=slope)
                assert p["limit_amplitude_m"] == pytest.approx(expect, abs=1e-12), (
                    name, guess, slope)
                assert _proof(p), (name, guess, slope)


def test_a_window_below_the_searched_edge_is_the_limit_whatever_the_seed():
    """Issue 36's case, as the default guard curve has it at 1.5 Hz: derailing from 148 mm,
    safe from 160 to 172 mm, derailing again from 173 mm, with the climb margin near 1 all
    through (0.17 below 130 mm). From a neighbour's limit above the window the search lands on
    173 mm; the scan below it finds the window, and the limit is 148 mm from every seed,
    flagged non-monotonic where the search had found the upper edge."""
    def derails(f, a):
        return 0.148 - 1e-9 <= a < 0.160 or a >= 0.173 - 1e-9

    def law(a):
        return 0.17 if a < 0.130 else 0.9

    ev = _fake({1.0: 0.148}, law, derails)
    opts = CurveOptions(frequencies=[1.0], tol_m=TOL).validated()
    for search in ("margin", "bracket"):
        opts.search = search
        for guess in (None, 0.15, 0.173, 0.195, 0.25):
            p = lc.solve_point(ev, 1.0, opts, guess=guess)
            assert p["limit_amplitude_m"] == pytest.approx(0.148), (search, guess)
            assert _proof(p)
    opts.scan_step_m = 0.0  # without the check, the upper edge: what the scan is for
    p = lc.solve_point(ev, 1.0, opts, guess=0.195)
    assert p["limit_amplitude_m"] == pytest.approx(0.173)
    opts.scan_step_m = 0.005
    p = lc.solve_point(ev, 1.0, opts, guess=0.195)
    assert p["limit_amplitude_m"] == pytest.approx(0.148) and p["non_monotonic"]


def test_the_scan_stops_where_the_climb_margin_is_low():
    """No run below the limit beyond the proof's safe one where that run's climb margin is
    under scan_margin (the default curve's points: 0.16 to 0.41 one millimetre below)."""
    ev = _fake({1.0: 0.1}, lambda a: 0.3)
    opts = CurveOptions(frequencies=[1.0], tol_m=TOL).validated()
    with_scan = lc.solve_point(ev, 1.0, opts, guess=0.1)
    opts.scan_step_m = 0.0
    without = lc.solve_point(ev, 1.0, opts, guess=0.1)
    assert [r["amplitude_m"] for r in with_scan["runs"]] == [
        r["amplitude_m"] for r in without["runs"]]


def test_a_non_monotone_response_still_gives_a_proven_edge():
    """Derailing only in bands: the margin search returns some edge, proven like any other."""
    def derails(f, a):
        return 0.10 <= a <= 0.2 or a >= 0.35

    for law in _shapes(0.1).values():
        ev = _fake({1.0: 0.1}, law, derails)
        for guess in (None, 0.1, 0.25, 0.3, 0.5):
            p = lc.solve_point(ev, 1.0, CurveOptions(frequencies=[1.0], tol_m=TOL), guess=guess)
            assert _proof(p)
            assert p["limit_amplitude_m"] in (pytest.approx(0.1), pytest.approx(0.35))


def test_the_margin_search_takes_fewer_runs_than_the_bracket_search():
    """Over random limits with a threshold-like margin, from a neighbour's limit 0-15 % off,
    the margins save at least 15 % of the runs (the reason the search exists); where
    the climb margin stays at 0 and only the roll rises (to 0.2 at the limit, so that it
    predicts far too low), it costs at most 5 % more than the bracket search."""
    rng = random.Random(7)
    runs = {"margin": 0, "bracket": 0, "flat": 0}
    for _ in range(60):
        lim = rng.uniform(0.03, 0.4)
        guess = lim * rng.uniform(0.85, 1.15)
        p_exp = rng.choice([0.7, 1.0, 1.5, 2.5])
        law = _shapes(lim)[f"threshold p={p_exp:g}"] if p_exp in (0.5, 1.0, 2.0) else (
            lambda a, lim=lim, q=p_exp: 0.0 if a < 0.5 * lim else min(
                0.999, ((a - 0.5 * lim) / (0.5 * lim)) ** q))
        for search, lw in (("margin", law), ("bracket", law), ("flat", lambda a: 0.0)):
            opts = CurveOptions(frequencies=[1.0], tol_m=TOL, scan_step_m=0.0,  # the search
                                   search="bracket" if search == "bracket" else "margin")
            p = lc.solve_point(_fake({1.0: lim}, lw), 1.0, opts, guess=guess)
            runs[search] += len(p["runs"])
    assert runs["margin"] < 0.85 * runs["bracket"], runs
    assert runs["flat"] <= 1.05 * runs["bracket"], runs


def test_refusals():
    """An amp_max that does not derail is refused after two runs (its half, then itself),
    an amp_min that derails after one."""
    calls = []
    fake = _fake({1.0: 5.0}, lambda a: 0.5 * a)  # nothing derails below 1 m

    def ev(f, a):
        calls.append(a)
        return fake(f, a)

    with pytest.raises(InputError, match="1000 mm does not derail"):
        lc.solve_point(ev, 1.0, CurveOptions(frequencies=[1.0], tol_m=TOL))
    assert calls == [0.5, 1.0]
    with pytest.raises(InputError, match="1000 mm does not derail"):
        lc.solve_point(ev, 1.0, CurveOptions(frequencies=[1.0], tol_m=TOL), guess=0.5)
    ev = _fake({1.0: 0.01}, lambda a: 0.0)
    with pytest.raises(InputError, match="already derails"):
        lc.solve_point(ev, 1.0, CurveOptions(frequencies=[1.0], tol_m=TOL, amp_min_m=0.02))


def test_predict_and_relative_slope():
    """The secant through two safe runs' margins meets 1 where a straight line does; one run
    grows at the relative slope given; margins that do not rise predict nothing."""
    def rec(a, roll, climb=0.0):
        return {"amplitude_m": a, "derailed": False, "margin_roll": roll,
                "margin_climb": climb}

    parts = ("climb", "roll")
    assert sr.predict([rec(0.10, 0.2), rec(0.12, 0.6)], parts) == pytest.approx(0.14)
    assert sr.predict([rec(0.10, 0.5)], parts, slope=2.0) == pytest.approx(
        0.10 * math.exp(0.25))
    assert sr.predict([rec(0.10, 0.6), rec(0.12, 0.5)], parts) is None  # falling
    assert sr.predict([rec(0.10, 0.0), rec(0.12, 0.0)], parts) is None
    # the nearest crossing wins: climb is predicted to reach 1 first
    assert sr.predict([rec(0.10, 0.2, 0.5), rec(0.12, 0.6, 0.9)], parts) == pytest.approx(
        0.125)
    runs = [rec(0.10, 0.2), rec(0.12, 0.6), {"amplitude_m": 0.13, "derailed": True}]
    assert sr.relative_slope(runs, parts) == pytest.approx(0.4 / math.log(1.2))
    assert sr.relative_slope(runs[2:], parts) is None


def test_a_runs_margins_say_its_outcome():
    """The kernel's margins are the shares of the derailment thresholds: a safe run keeps all
    of them at or below 1, a derailing run has the one of its mode above 1 (the roll for
    overturning, y_wr for a climb); the side lift is no margin (a side may lift above the
    flange height and land: rocking, MODEL section 12). Three runs of the default curve's
    wave at 2.5 Hz: no shaking (the car at rest does not derail: the curve's premise), near
    the limit, and the default amp_max of 1 m (which every default point must derail at)."""
    ev = WaveRunner(CurveOptions(frequencies=[2.5]).validated())
    amps = (0.0, 0.053, 1.0)
    rs = [ev(2.5, a) for a in amps]
    for a, r in zip(amps, rs, strict=True):
        assert "margin_side" not in r
        m = {k: r["margin_" + k] for k in ("climb", "roll")}
        assert all(0.0 <= v < 5.0 for v in m.values()), m
        if not r["derailed"]:
            assert max(m.values()) <= 1.0, (a, m)
        elif r["mode"] == "overturning":
            assert m["roll"] > 1.0, (a, m)
        else:
            assert m["climb"] > 1.0, (a, r["mode"], m)
    assert not rs[0]["derailed"] and rs[2]["derailed"]
