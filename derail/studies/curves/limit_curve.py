"""Derailment-limit curves: per frequency the smallest amplitude of the track's lateral
shaking that derails the vehicle (paper section 6(4), Fig. 14; MODEL section 13.4).

Per frequency the limit is proven by a derailing run at it and a safe run within ``tol``
below (0 by default: the vehicle at rest on ideal track does not derail). Three searches
(``derail.studies.engine.search``):

* ``margin`` (default): the ``bracket`` search steered by the safe runs' safety margins (the
  largest share of each derailment threshold a run reached): the secant through the two
  highest safe runs predicts where the first margin reaches 1, and the grid points just
  below and at that prediction are tried first.
* ``bracket``: amplitudes on the grid k x tol. The frequencies, sorted, are cut into chains
  of ``chain`` neighbours; the first point of a chain halves [amp_min_m, amp_max_m], each next
  one grows its first bracket from the previous point's limit (steps of BRACKET_STEP of it,
  doubling), then bisects on the grid. For a response monotone in the amplitude the limit is
  the same grid point whatever the first bracket or the margins say, so seeding and steering
  change the cost, not the answer.
* ``bisection``: halves [amp_min_m, amp_max_m] down to ``tol`` for every point on its own.

Each point keeps the mode (jumping/mounting/overturning), the wheel and time of the
derailment, and the indirect indices of the run at the limit. After the search one run at
1.5 x the limit (if within ``amp_max_m``) checks that derailment persists above it; a safe run
there marks the point non-monotonic (reported, never hidden). The margin search takes a run
it already made between 1.5 and 2 x the limit instead, where it has one. The grid mode runs a
fixed set of amplitudes and draws the paper's safe/derailed diagram.

Runs share one model: the vehicle's static equilibrium does not depend on the shaking, so a
task only swaps the track-motion table and runs the compiled loop (which releases the GIL).
Parallel: threads over those runs on the local cores (default; measured faster than processes,
``benchmarks/bench_sweep.py``), or Dask distributed (``scheduler="tcp://HOST:PORT"`` or
``"local"``) with one task per chain. Chains are fixed by the frequencies alone, so results
are identical for any engine and number of workers.

Results are written after every finished point (atomically) to an HDF5 file, in every engine;
a rerun with the same inputs resumes from it. Ctrl-C stops every run in flight (they are
never counted or written) and keeps the finished points. The resume key covers everything that
changes a number (``provenance``): a file of other inputs is never resumed nor silently
replaced.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

from derail.errors import InputError
from derail.studies.curves.curve_file import (
    POINT_FROM_RUN,
    CurveResult,
    open_store,
)
from derail.studies.curves.curve_options import CurveOptions
from derail.studies.engine.driver import chains, open_study, runs_made, sweep, walk_chain
from derail.studies.engine.executor import WORKER_CACHE, Cache, Executor
from derail.studies.engine.fields import options
from derail.studies.engine.points import CurvePoint
from derail.studies.engine.runners import (
    DivergedRun,
    WaveRunner,
)
from derail.studies.engine.search import (
    bisect_edge,
    grid_search,
    margin_parts,
    relative_slope,
)


class BracketError(InputError):
    """The bracket [amp_min_m, amp_max_m] does not hold the limit: ``safe_at_max`` when amp_max_m
    itself is safe (no derailment up to it), else amp_min_m already derails; ``runs``: the runs
    that showed it."""

    def __init__(self, message: str, *, runs, safe_at_max: bool):
        super().__init__(message)
        self.runs = list(runs)
        self.safe_at_max = safe_at_max


def solve_point(evaluate, f: float, opts: CurveOptions, on_run=None, guess=None,
                slope=None) -> CurvePoint:
    """Bisection, the bracket or margin search (from ``guess``, a neighbour's limit, and
    ``slope``, its margin's relative slope) or the grid at one frequency; returns the point
    record with its runs. ``on_run(run record, runs so far)`` is called after every run."""
    runs = []

    def run(a):
        r = evaluate(f, a)
        if r["status"] not in (0, 1):
            raise DivergedRun(f"the run at {f:g} Hz, {a * 1e3:g} mm diverged (status "
                             f"{r['status']}): the model cannot follow this shaking (a "
                             "diverged run is never a point); lower `amp_max_m`, or set a shorter "
                             "solver.dt_tread in the scenario of CurveOptions")
        runs.append(r)
        if on_run is not None:
            on_run(r, len(runs))
        return r

    if opts.grid_amplitudes is not None:
        rs = [run(a) for a in opts.grid_amplitudes]
        der = [r for r in rs if r["derailed"]]
        lim = min((r["amplitude_m"] for r in der), default=float("nan"))
        first = next((r for r in rs if r["derailed"] and r["amplitude_m"] == lim), None)
        nonmono = any((not r["derailed"]) and r["amplitude_m"] > lim for r in rs)
        return _point(f, lim, first, runs, nonmono, "grid")
    if opts.search in ("bracket", "margin"):
        return _grid_point(run, runs, f, opts, guess, slope)
    lo, hi = opts.amp_min_m, opts.amp_max_m
    if lo > 0.0 and run(lo)["derailed"]:
        raise BracketError(f"amplitude bracket [{lo * 1e3:g}, {hi * 1e3:g}] mm does not "
                           f"bracket the limit at {f:g} Hz: {lo * 1e3:g} mm already derails; "
                           "lower `amp_min_m`", runs=runs, safe_at_max=False)
    r_hi = run(hi)
    if not r_hi["derailed"]:
        raise BracketError(f"amplitude bracket [{lo * 1e3:g}, {hi * 1e3:g}] mm does not "
                           f"bracket the limit at {f:g} Hz: {hi * 1e3:g} mm does not derail; "
                           "raise `amp_max_m`", runs=runs, safe_at_max=True)
    lo, hi, r_hi = bisect_edge(run, lo, hi, r_hi, opts.tol_m)
    nonmono = False
    if opts.check_monotonic and 1.5 * hi < opts.amp_max_m:
        nonmono = not run(1.5 * hi)["derailed"]
    return _point(f, hi, r_hi, runs, nonmono, "bisection")


def _grid_point(run, runs, f, opts, guess, slope):
    """The bracket or margin search on the grid k tol (``search.grid_search``), with the scan
    below the limit and the monotonicity check at 1.5 x the limit."""
    def refuse(what, safe_at_max=True):
        raise BracketError(f"amplitude bracket [{opts.amp_min_m * 1e3:g}, "
                           f"{opts.amp_max_m * 1e3:g}] mm does not bracket the limit at {f:g} "
                           f"Hz: {what}", runs=runs, safe_at_max=safe_at_max)

    tol = opts.tol_m
    k_hi, res, nonmono = grid_search(
        run, tol, math.ceil(opts.amp_min_m / tol - 1e-9), math.floor(opts.amp_max_m / tol + 1e-9),
        refuse, guess=guess, slope=slope,
        margins=margin_parts(opts.criterion) if opts.search == "margin" else None,
        scan_k=max(1, int(round(opts.scan_step_m / tol))) if opts.scan_step_m else 0,
        scan_margin=opts.scan_margin, check_monotonic=opts.check_monotonic,
        criterion=opts.criterion)
    return _point(f, k_hi * tol, res[k_hi], runs, nonmono, opts.search)


def solve_chain(evaluate, chain, opts, known=None, finished=None, on_run=None) -> list:
    """The points of one chain in order (``engine.walk_chain``): each search starts from the
    previous point's limit and margin slope; ``known`` {f: point} already done (read back)
    seed their successors too; ``finished(point)`` after each new one. Returns the new
    points."""
    def solve(f, seed):
        guess, slope = seed or (None, None)
        cb = (lambda r, n: on_run(f, r, n)) if on_run else None
        return solve_point(evaluate, f, opts, cb, guess=guess, slope=slope)  # bisection
                                                                             # ignores them
    def next_seed(p, _seed):
        return p["limit_amplitude_m"], relative_slope(p["runs"], margin_parts(opts.criterion))

    return walk_chain(chain, solve, next_seed, known=known, finished=finished)


def _point(f, lim, r, runs, nonmono, method):
    pt = {"frequency_hz": f, "limit_amplitude_m": lim,
          "mode": r["mode"] if r else "", "wheel": r["wheel"] if r else -1,
          "car": r.get("car", 0) if r else 0,
          "rocking": bool(r.get("rocking", False)) if r else False,
          "non_monotonic": bool(nonmono), "method": method, "runs": runs}
    pt.update({k: r.get(k, float("nan")) if r else float("nan") for k in POINT_FROM_RUN})
    return CurvePoint(**pt)


# ------------------------------------------------------------------------- driving
def limit_curve(opts: CurveOptions, out=None, *, workers: int | None = None,
                scheduler: str | None = None, progress=None, fresh: bool = False,
                resume: bool | None = None) -> CurveResult:
    """The derailment-limit curve: per frequency the smallest amplitude of the track's
    lateral shaking that derails the vehicle, proven by its own runs.

    Parameters
    ----------
    opts : CurveOptions
        The frequencies [Hz], the search, its tolerance ``tol_m`` [m] and bracket
        [``amp_min_m``, ``amp_max_m``] [m], the wave and the scenario.
    out : str or Path, optional
        The HDF5 file the points are kept in, rewritten after every finished point; a rerun
        with the same inputs resumes from it. None: nothing is kept.
    workers : int, optional
        Threads on this machine (default: one per core).
    scheduler : str, optional
        A Dask scheduler (``"tcp://HOST:PORT"``, or ``"local"`` for a cluster of one process
        per core); None runs on threads.
    progress : callable, optional
        ``progress(points done, points, note)``, called under a lock as points and runs
        finish.
    fresh : bool
        Start over: the points in ``out`` are not read back, and ``out`` is replaced.
    resume : bool, optional
        Deprecated (before 0.3): ``resume=False`` is ``fresh=True``; it warns.

    Returns
    -------
    CurveResult
        The points sorted by frequency (``result[0]``, ``len(result)``).

    Raises
    ------
    InputError
        Options out of range, ``out`` holding a study of other inputs, a bracket that does not
        hold the limit, a run that diverges.

    Examples
    --------
    >>> from derail import CurveOptions, limit_curve
    >>> opts = CurveOptions(frequencies=[2.5], tol_m=0.02)
    >>> curve = limit_curve(opts, workers=1)   # doctest: +SKIP
    >>> curve[0].limit_amplitude_m             # doctest: +SKIP
    """
    if resume is not None:
        fresh = fresh or not _deprecated_resume(resume)
    opts = options(opts, CurveOptions, "opts")
    executor = Executor(workers, scheduler)
    with open_study(open_store(out, opts) if out is not None else None, fresh) as store:
        read = dict(store.points) if store is not None else {}
        points = sweep_curve(opts, executor, store, progress)
        pts = tuple(points[f] for f in sorted(points))
        return CurveResult(points=pts, out=Path(out) if out is not None else None,
                           runs=runs_made(pts, read.values()), read_back=len(read),
                           options=opts)


def _deprecated_resume(resume: bool) -> bool:
    import warnings

    warnings.warn("limit_curve(resume=...) is deprecated: use fresh=True to start over",
                  DeprecationWarning, stacklevel=3)
    return resume


def sweep_curve(opts: CurveOptions, executor, store=None, progress=None) -> dict:
    """The curve's points still to do, in chains on the executor, into the store (None:
    kept in memory only); returns {frequency: point} of the whole curve."""
    done = {f: store.points[f] for f in opts.frequencies
            if store is not None and f in store.points}
    crit = margin_parts(opts.criterion)

    def describe(p):
        return (f"{p['frequency_hz']:g} Hz done: {p['limit_amplitude_m'] * 1e3:.1f} mm, "
                f"{p['mode'] or 'no derailment'}{' (rocking)' if p['rocking'] else ''}, "
                f"{len(p['runs'])} runs")

    def run_note(f, r, n):
        m = max((r.get("margin_" + k, math.nan) for k in crit), default=math.nan)
        how = "derails" if r["derailed"] else (
            f"safe (margin {m:.2f})" if math.isfinite(m) else "safe")
        return f"{f:g} Hz, run {n}: {r['amplitude_m'] * 1e3:.1f} mm {how}"

    # tasks: chains of neighbouring frequencies (the bracket search seeds each point with
    # the previous one's limit; one point per task otherwise), the longest first (a run lasts
    # t_start + 5 / f + settle): the workers then finish together instead of one waiting on
    # the slowest at the end. The order changes nothing else: a chain is fixed by the
    # frequencies alone, and the result is sorted by frequency.
    length = (opts.chain if opts.search in ("bracket", "margin") and opts.grid_amplitudes is None
              else 1)
    tasks = [tuple(c) for c in chains(opts.frequencies, length)
             if any(f not in done for f in c)]
    tasks.sort(key=lambda c: -sum(opts.run_duration(f) for f in c))
    cache = Cache()

    def solve(chain, finished, report):  # on this machine: each point saved as it finishes
        ev = cache.get("curve", lambda: WaveRunner(opts, stop=executor.stop))
        return solve_chain(ev, chain, opts, done, finished,
                           lambda f, r, n: report(run_note(f, r, n)))

    def remote(chain):
        return (_chain_task, dataclasses.asdict(opts), chain,
                {f: done[f] for f in chain if f in done})

    points = sweep(executor, tasks, solve, remote, store=store,
                   key=lambda p: p["frequency_hz"], total=len(opts.frequencies),
                   progress=progress, describe=describe, known=done,
                   read_back_note=(f"{len(done)} of {len(opts.frequencies)} points read back"
                                   if done else ""))
    if store is not None and not tasks:
        store.write()
    return points


def _chain_task(opts_dict, chain, known):
    """One Dask task: a chain of frequencies on the worker's model of these options; returns
    its new points (``known``: the chain's points read back, which seed their successors)."""
    opts = CurveOptions(**opts_dict)
    ev = WORKER_CACHE.get(("curve", opts.key()), lambda: WaveRunner(opts))
    return solve_chain(ev, chain, opts, known)
