"""The searches that find one frequency's limit amplitude (``derail.studies.curves.limit_curve``
drives them).

Each search proves its limit the same way: a derailing run at it and a safe run within ``tol``
below. What differs is how many runs they take to get there.

* ``bisection`` halves [amp_min_m, amp_max_m] down to ``tol`` (``bisect_edge``).
* ``bracket`` tries amplitudes on the grid k x tol only: a first bracket grown from a
  neighbouring frequency's limit, then bisection on the grid (``bracket_point``).
* ``margin`` (default) is the bracket search steered by what a safe run measured on the way:
  its safety margins (``kernels.layout.MARGIN_NAMES``), the largest share of each derailment
  threshold the run reached (y_wr / y_tip, the body's roll over its overturning roll; and with
  the lift criterion the largest lift; the side lift is an index, never a threshold). A safe
  run has all of them at or below 1 and a derailing run one above it, so the limit is where the
  first of them reaches 1. The secant through the two highest safe runs' values of each margin
  predicts that crossing (``predict``); the search tries the grid point just below it (a safe
  run there is one of the pair that proves the limit, and its margins sharpen the next
  prediction), then the one at it. With a single safe run the margin is taken to grow like
  the neighbouring point's (its relative slope, d margin / d ln amplitude), or, for the first
  point of a chain, at FIRST_SLOPE. A prediction is only used inside the current bracket;
  after two predicted runs in a row with the same outcome, or where no margin rises, the
  step is the bracket search's (grow, or halve on the grid): a margin that is not monotone,
  or one that jumps (a wheel that suddenly climbs), costs runs, never the answer. A chain's
  first point starts at half of amp_max_m and runs amp_max_m only if that half is safe.

For a response monotone in the amplitude every search on the grid finds the same grid point,
whatever its path: the margins change the cost, not the result. Where the response is not
monotone (a window of derailing amplitudes below safe ones: flange climbing near the limit is
erratic), a search from a neighbour's limit may land on an upper edge. ``scan_below`` then
checks below every grid limit: the fixed grid k x scan_step under the limit, downward, as long
as the safe runs there come close to a wheel-climb threshold (climb margin at least
scan_margin). Its lowest derailing point's edge is the limit; where that is below the search's,
the point is non-monotonic. The scan grid is fixed by scan_step alone, so the limit does not
depend on where the search started (the other frequencies asked for).
"""

from __future__ import annotations

import math

#: first step of a bracket grown from a neighbour's limit, as a share of that limit (the
#: default curve's limits change by 0 to 12 % between frequencies 0.25 Hz apart, except below
#: 0.75 Hz); it doubles until the bracket closes
BRACKET_STEP = 0.04
#: a prediction is dropped after this many predicted runs in a row with the same outcome
MAX_STREAK = 2
#: the relative slope (d margin / d ln amplitude) a single safe run's margin is taken to grow
#: at on the first point of a chain, where no neighbour has measured one: about the middle of
#: those measured at the limits of the default curve (3 to 13); it steers, never decides
FIRST_SLOPE = 6.0


def bisect_edge(run, lo, hi, r_hi, tol):
    """Halve [lo, hi] (lo safe, hi derailing with run record r_hi) until it is no wider than
    ``tol``; ``run(x)`` -> run record. Returns (lo, hi, the record at hi)."""
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        r = run(mid)
        if r["derailed"]:
            hi, r_hi = mid, r
        else:
            lo = mid
    return lo, hi, r_hi


def margin_parts(criterion: str) -> tuple:
    """The margins the criterion derails on (run records hold them as ``margin_<name>``)."""
    return ("climb", "roll") + (("lift",) if criterion == "lift" else ())


def _value(r, part):
    v = r.get("margin_" + part, float("nan"))
    return v if math.isfinite(v) else 0.0


def _rising(safe, part):
    """(amplitude, value) of the safe runs (sorted by amplitude) where ``part`` is above 0,
    and the secant crossing of 1 through the two highest, or None if they do not rise to
    it (a margin at 1 or falling)."""
    pts = [(r["amplitude_m"], _value(r, part)) for r in safe if _value(r, part) > 0.0]
    if len(pts) < 2 or pts[-1][1] >= 1.0 or not pts[-1][1] > pts[-2][1]:
        return pts, None
    (a1, v1), (a2, v2) = pts[-2], pts[-1]
    return pts, a2 + (1.0 - v2) * (a2 - a1) / (v2 - v1)


def predict(safe, parts, slope=None):
    """The amplitude at which the first margin is predicted to reach 1, from the safe runs
    ``safe`` (records, sorted by amplitude): per margin the secant through the two highest
    runs where it is above 0; with one such run, growth at the relative ``slope`` (d margin /
    d ln amplitude; None: FIRST_SLOPE). None where no margin rises."""
    best = math.inf
    for part in parts:
        pts, x = _rising(safe, part)
        if len(pts) == 1 and pts[0][1] < 1.0:
            s = slope if slope is not None and slope > 0.0 else FIRST_SLOPE
            x = pts[0][0] * math.exp((1.0 - pts[0][1]) / s)
        if x is not None:
            best = min(best, x)
    return best if math.isfinite(best) else None


def relative_slope(runs, parts):
    """d margin / d ln amplitude of the margin that reaches 1 first, from the two highest safe
    runs of a finished point (None if they do not show one): the next point's prior."""
    safe = sorted((r for r in runs if not r["derailed"] and r["amplitude_m"] > 0.0),
                  key=lambda r: r["amplitude_m"])
    best = None
    for part in parts:
        pts, x = _rising(safe, part)
        if x is not None and (best is None or x < best[0]):
            (a1, v1), (a2, v2) = pts[-2], pts[-1]
            best = (x, (v2 - v1) / math.log(a2 / a1))
    return best[1] if best is not None else None


def bracket_point(at, k_lo, k_max, guess, tol, refuse, steer=None):
    """Grid search for the limit: returns k such that ``at(k - 1)`` is safe (or k - 1 is
    ``k_lo``, safe by assumption) and ``at(k)`` derails; ``at(k)`` -> the record of the run at
    k x tol (memoized by the caller). The bracket search when ``steer`` is None: without a
    guess it first checks that ``k_max`` derails. Else ``steer(k_lo, k_hi)`` -> the grid point
    a prediction proposes (or None), tried first; and without a guess the halving starts at
    once, ``k_max`` being run only if the first half's run is safe (then at once: an amp_max_m
    that does not derail is refused after two runs)."""
    k_hi = None
    streak = [None, 0]  # outcome of the last predicted runs, and how many in a row

    def steered(lo, hi):  # after MAX_STREAK alike predicted runs, one unsteered step
        return None if steer is None or streak[1] >= MAX_STREAK else steer(lo, hi)

    def none_derails():
        refuse(f"{k_max * tol * 1e3:g} mm does not derail; raise `amp_max_m`")

    def record(r, predicted):
        if not predicted:
            streak[:] = [None, 0]
        elif streak[0] == r["derailed"]:
            streak[1] += 1
        else:
            streak[:] = [r["derailed"], 1]

    step = None
    if guess is not None and math.isfinite(guess):
        g = min(max(int(round(guess / tol)), k_lo + 1), k_max)
        step = max(1, int(round(BRACKET_STEP * g)))
        r = at(g)
        if r["derailed"]:
            k_hi = g
            while True:  # grow down until a safe run (no margins to steer by until then)
                k = max(k_hi - step, k_lo)
                if k == k_lo or not at(k)["derailed"]:
                    k_lo = k
                    break
                k_hi, step = k, 2 * step
        else:
            k_lo = g
    else:
        k_hi = k_max
        mid = (k_lo + k_max) // 2
        if steer is None or mid <= k_lo:
            if not at(k_hi)["derailed"]:
                none_derails()
        elif at(mid)["derailed"]:  # the usual case: k_max itself is never needed
            k_hi = mid
        else:  # the limit is in the upper half, if there is one: check k_max at once
            k_lo = mid
            if not at(k_max)["derailed"]:
                none_derails()
    while k_hi is None or k_hi - k_lo > 1:
        k = steered(k_lo, k_hi)
        predicted = k is not None
        if k is None:
            if k_hi is None:  # grow up from a safe guess
                k = min(k_lo + step, k_max)
                step *= 2
            else:
                k = (k_lo + k_hi) // 2
        r = at(k)
        record(r, predicted)
        if r["derailed"]:
            k_hi = k
        elif k == k_max:
            none_derails()
        else:
            k_lo = k
    return k_hi


def margin_steer(res, parts, tol, k_max, slope):
    """``steer`` for bracket_point: the grid point a prediction from the safe runs in ``res``
    ({k: record}) proposes inside (k_lo, k_hi): the one just below the predicted limit, else
    the predicted limit itself, else None."""

    def steer(k_lo, k_hi):
        safe = [res[k] for k in sorted(res) if k <= k_lo and not res[k]["derailed"]]
        x = predict(safe, parts, slope)
        if x is None:
            return None
        hi = k_hi if k_hi is not None else k_max + 1
        kp = math.ceil(x / tol - 1e-9)  # the first grid point at or past the crossing
        for k in (kp - 1, kp):
            if k_lo < k < hi:
                return k
        return None

    return steer


def climb_margin(r, criterion: str = "direct") -> float:
    """The largest share of a wheel-climb threshold a run reached (y_wr / y_tip; with the lift
    criterion also lift / flange height): the margins whose derailments come in windows. The
    body's roll (overturning) is left out: it grows smoothly with the amplitude."""
    parts = ("climb",) + (("lift",) if criterion == "lift" else ())
    return max(_value(r, part) for part in parts)


def scan_below(at, k_hi, k_lo, scan_k, margin, criterion="direct"):
    """Check below the grid limit ``k_hi`` (``at(k_hi)`` derails, ``at(k_hi - 1)`` is safe or
    k_lo): while the highest safe run below has a climb margin of at least ``margin``, run the
    scan grid (multiples of ``scan_k`` below k_hi) downward, to the first safe run with a
    smaller margin or to k_lo. If a scan point derails, the lowest one's edge (bisection on the
    grid between it and the scan point below, which is safe) is the limit. Returns (limit k,
    True if it is below k_hi: a window below safe amplitudes)."""
    if scan_k <= 0 or k_hi - 1 <= k_lo or climb_margin(at(k_hi - 1), criterion) < margin:
        return k_hi, False
    lowest = None
    k = ((k_hi - 1) // scan_k) * scan_k
    if k == k_hi - 1:
        k -= scan_k
    while k > k_lo:
        r = at(k)
        if r["derailed"]:
            lowest = k
        elif climb_margin(r, criterion) < margin:
            break
        k -= scan_k
    if lowest is None:
        return k_hi, False
    lo, hi = max(lowest - scan_k, k_lo), lowest
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if at(mid)["derailed"]:
            hi = mid
        else:
            lo = mid
    return hi, hi < k_hi


def grid_search(run, tol, k_lo, k_max, refuse, *, guess=None, margins=None, slope=None,
                scan_k=0, scan_margin=0.5, check_monotonic=False, criterion="direct",
                at_grid=None):
    """The one grid search of every study: the limit on the grid k x ``tol`` between ``k_lo``
    (safe by assumption when 0, else by a run) and ``k_max``, proven by a derailing run at it
    and a safe run one grid step below.

    ``run(x)`` -> run record at abscissa x (``at_grid(k)``, default k x tol); ``refuse(what,
    safe_at_max=True)`` raises when the bracket does not hold the limit; ``guess`` a
    neighbour's limit (the first bracket grows from it); ``margins`` the margin names that
    steer the search (None: the unsteered bracket search) and ``slope`` the neighbour's
    relative margin slope; ``scan_k`` > 0 runs ``scan_below`` with ``scan_margin``;
    ``check_monotonic`` runs 1.5 x the limit (or takes a steered run between 1.5 and 2 x).
    Returns (k of the limit, {k: run record}, True if the response is not monotone)."""
    at_grid = at_grid or (lambda k: k * tol)
    res = {}

    def at(k):
        if k not in res:
            res[k] = run(at_grid(k))
        return res[k]

    if k_lo > 0 and at(k_lo)["derailed"]:
        refuse(f"{k_lo * tol * 1e3:g} mm already derails; lower `amp_min_m`", safe_at_max=False)
    steer = margin_steer(res, margins, tol, k_max, slope) if margins is not None else None
    k_hi = bracket_point(at, k_lo, k_max, guess, tol, refuse, steer)
    k_hi, nonmono = scan_below(at, k_hi, k_lo, scan_k, scan_margin, criterion)
    k_check = int(round(1.5 * k_hi))
    if check_monotonic and k_check <= k_max and not nonmono:
        if margins is not None:  # a run the search made between 1.5 and 2 x will do
            k_check = min((k for k in res if k_check <= k <= 2 * k_hi), default=k_check)
        nonmono = not at(k_check)["derailed"]
    return k_hi, res, nonmono
