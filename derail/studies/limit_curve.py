"""Derailment-limit curves: per frequency the smallest amplitude of the track's lateral
shaking that derails the vehicle (paper section 6(4), Fig. 14; MODEL section 13.4).

Per frequency the limit is proven by a derailing run at it and a safe run within ``tol``
below (0 by default: the vehicle at rest on ideal track does not derail). Three searches
(``derail.studies.search``):

* ``margin`` (default): the ``bracket`` search steered by the safe runs' safety margins (the
  largest share of each derailment threshold a run reached): the secant through the two
  highest safe runs predicts where the first margin reaches 1, and the grid points just
  below and at that prediction are tried first.
* ``bracket``: amplitudes on the grid k x tol. The frequencies, sorted, are cut into chains
  of ``chain`` neighbours; the first point of a chain halves [amp_min, amp_max], each next
  one grows its first bracket from the previous point's limit (steps of BRACKET_STEP of it,
  doubling), then bisects on the grid. For a response monotone in the amplitude the limit is
  the same grid point whatever the first bracket or the margins say, so seeding and steering
  change the cost, not the answer.
* ``bisection``: halves [amp_min, amp_max] down to ``tol`` for every point on its own.

Each point keeps the mode (jumping/mounting/overturning), the wheel and time of the
derailment, and the indirect indices of the run at the limit. After the search one run at
1.5 x the limit (if within ``amp_max``) checks that derailment persists above it; a safe run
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
import threading

import numpy as np

from derail.errors import InputError
from derail.kernels import layout as L
from derail.studies.curve_file import (  # noqa: F401  (the curve file's API)
    POINT_FROM_RUN,
    RUN_MARGINS,
    open_store,
    read_curve,
    to_csv,
)
from derail.studies.executor import WORKER_CACHE, Cache, Executor
from derail.studies.options import (  # noqa: F401  (the options' API)
    MODELS,
    SEARCHES,
    WAVE_DT,
    CurveOptions,
    _check_plane_options,
    base_scenario,
    parse_frequencies,
    parse_values,
)
from derail.studies.records import CurvePoint, CurveRun
from derail.studies.search import (  # noqa: F401  (BRACKET_STEP, bisect_edge: the searches' API)
    BRACKET_STEP,
    bisect_edge,
    bracket_point,
    margin_parts,
    margin_steer,
    relative_slope,
    scan_below,
)


class BracketError(InputError):
    """The bracket [amp_min, amp_max] does not hold the limit: ``safe_at_max`` when amp_max
    itself is safe (no derailment up to it), else amp_min already derails; ``runs``: the runs
    that showed it."""

    def __init__(self, message: str, *, runs, safe_at_max: bool):
        super().__init__(message)
        self.runs = list(runs)
        self.safe_at_max = safe_at_max


class Evaluator:
    """Runs one shaking case on a shared model (thread-safe: a task swaps in its own
    track-motion table)."""

    def __init__(self, opts: CurveOptions, stop: threading.Event | None = None):
        from derail.run.assembly import build_model, static_equilibrium

        self.opts = opts
        self.stop = stop or threading.Event()  # set: every run in flight ends (RunInterrupted)
        model = build_model(base_scenario(opts))
        if opts.model in ("3dof", "9dof"):
            from derail.vehicle.plane_models import build3, build9

            _check_plane_options(opts)
            build = build3 if opts.model == "3dof" else build9
            self.model = build(model, opts.qp_limit)
            return
        self.model = static_equilibrium(model)

    def __call__(self, f: float, a: float) -> CurveRun:
        from derail.run.simulate import RunInterrupted, simulate
        from derail.track import excitation as ex

        if self.stop.is_set():
            raise RunInterrupted("the sweep is stopping")
        o = self.opts
        dur = o.run_duration(f)
        make = ex.artificial_wave if o.wave == "artificial" else None
        if make is not None:
            lat = make(a, f, dt=WAVE_DT, t_start=o.t_start, duration=dur + 1.0)
            ver = (make(a * o.vertical_ratio, f, dt=WAVE_DT, t_start=o.t_start,
                        duration=dur + 1.0) if o.vertical_ratio else None)
        else:
            lat = ex.sine(a, f, dur + 1.0, WAVE_DT, o.t_start)
            ver = ex.sine(a * o.vertical_ratio, f, dur + 1.0, WAVE_DT, o.t_start) \
                if o.vertical_ratio else None
        t0, dt, ttab = ex.time_table(lat, ver, WAVE_DT, dur + 1.0)
        if o.model in ("3dof", "9dof"):
            from derail.vehicle.plane_models import simulate_plane

            r = simulate_plane(self.model, ttab, dur, t0=t0, dt_table=dt)
            return CurveRun(**{"frequency_hz": f, "amplitude_m": a, "derailed": r["derailed"],
                    "status": r["status"], "mode": r["mode"], "wheel": r["wheel"],
                    "time_s": r["time_s"], "max_q_over_p": r["max_q_over_p"],
                    "max_q_over_p_15ms": float("nan"),
                    "max_unloading": r["max_unloading"], "mode_load": float("nan"),
                    "max_lift_m": r["max_lift_m"], "max_y_wr_m": 0.0, "rocking": False,
                    "side_lift_m": float("nan"), "wall_s": 0.0,
                    **dict.fromkeys(RUN_MARGINS, float("nan"))})
        par = self.model.par.copy()
        par[L.P_T_T0] = t0
        par[L.P_T_DT] = dt
        model = dataclasses.replace(self.model, ttab=ttab, par=par)
        res = simulate(model.scenario, model=model, duration=dur, stop=self.stop)
        ind = res.indices()
        return CurveRun(**{"frequency_hz": f, "amplitude_m": a, "derailed": bool(res.derailed),
                "status": int(res.status), "mode": res.derail_mode,
                "wheel": int(res.derail_wheel),
                "time_s": float(res.derail_time) if res.derailed else float("nan"),
                "max_q_over_p": float(np.max(ind["max_Q_over_P"])),
                "max_q_over_p_15ms": float(np.max(ind["max_Q_over_P_15ms"])),
                "max_unloading": float(np.max(ind["max_unloading"])),
                "mode_load": float(res.info["mode_load"]) if res.derailed else float("nan"),
                "max_lift_m": float(np.max(ind["max_lift_m"])),
                "max_y_wr_m": float(np.max(ind["max_y_wr_m"])),
                "rocking": bool(res.info["rocking"]),
                "side_lift_m": float(max(res.info["side_lift_m"])),
                "wall_s": float(res.info["wall_s"]),
                **{"margin_" + k: float(v) for k, v in res.info["margins"].items()}})


def solve_point(evaluate, f: float, opts: CurveOptions, on_run=None, guess=None,
                slope=None) -> CurvePoint:
    """Bisection, the bracket or margin search (from ``guess``, a neighbour's limit, and
    ``slope``, its margin's relative slope) or the grid at one frequency; returns the point
    record with its runs. ``on_run(run record, runs so far)`` is called after every run."""
    runs = []

    def run(a):
        r = evaluate(f, a)
        if r["status"] not in (0, 1):
            raise InputError(f"the run at {f:g} Hz, {a * 1e3:g} mm diverged (status "
                             f"{r['status']}): the model cannot follow this shaking (a "
                             "diverged run is never a point); lower amp_max, or set a shorter "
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
    lo, hi = opts.amp_min, opts.amp_max
    if lo > 0.0 and run(lo)["derailed"]:
        raise BracketError(f"amplitude bracket [{lo * 1e3:g}, {hi * 1e3:g}] mm does not "
                           f"bracket the limit at {f:g} Hz: {lo * 1e3:g} mm already derails; "
                           "lower amp_min", runs=runs, safe_at_max=False)
    r_hi = run(hi)
    if not r_hi["derailed"]:
        raise BracketError(f"amplitude bracket [{lo * 1e3:g}, {hi * 1e3:g}] mm does not "
                           f"bracket the limit at {f:g} Hz: {hi * 1e3:g} mm does not derail; "
                           "raise amp_max", runs=runs, safe_at_max=True)
    lo, hi, r_hi = bisect_edge(run, lo, hi, r_hi, opts.tol)
    nonmono = False
    if opts.check_monotonic and 1.5 * hi < opts.amp_max:
        nonmono = not run(1.5 * hi)["derailed"]
    return _point(f, hi, r_hi, runs, nonmono, "bisection")


def _grid_point(run, runs, f, opts, guess, slope):
    """The bracket or margin search (``derail.studies.search``) on the grid k tol, then the
    monotonicity check at 1.5 x the limit."""
    tol = opts.tol
    k_lo = math.ceil(opts.amp_min / tol - 1e-9)  # safe by assumption (0) or by a run
    k_max = math.floor(opts.amp_max / tol + 1e-9)
    res = {}

    def at(k):
        if k not in res:
            res[k] = run(k * tol)
        return res[k]

    def refuse(what, safe_at_max=True):  # bracket_point refuses an amp_max that is safe
        raise BracketError(f"amplitude bracket [{opts.amp_min * 1e3:g}, "
                           f"{opts.amp_max * 1e3:g}] mm does not bracket the limit at {f:g} "
                           f"Hz: {what}", runs=runs, safe_at_max=safe_at_max)

    if k_lo > 0 and at(k_lo)["derailed"]:
        refuse(f"{k_lo * tol * 1e3:g} mm already derails; lower amp_min", safe_at_max=False)
    steer = (margin_steer(res, margin_parts(opts.criterion), tol, k_max, slope)
             if opts.search == "margin" else None)
    k_hi = bracket_point(at, k_lo, k_max, guess, tol, refuse, steer)
    scan_k = max(1, int(round(opts.scan_step / tol))) if opts.scan_step else 0
    k_hi, nonmono = scan_below(at, k_hi, k_lo, scan_k, opts.scan_margin, opts.criterion)
    k_check = int(round(1.5 * k_hi))
    if opts.check_monotonic and k_check <= k_max and not nonmono:
        if opts.search == "margin":  # a run the search made between 1.5 and 2 x will do
            k_check = min((k for k in res if k_check <= k <= 2 * k_hi), default=k_check)
        nonmono = not at(k_check)["derailed"]
    return _point(f, k_hi * tol, res[k_hi], runs, nonmono, opts.search)


#: a study is cut into at least this many chains (when it has as many points), so that a
#: small study still keeps several workers busy
MIN_CHAINS = 4


def chains(freqs, length: int) -> list:
    """The frequencies, sorted, cut into runs of at most ``length`` neighbours (and into at
    least MIN_CHAINS runs): within a chain each point's search starts from the previous
    point's limit. Fixed by the frequencies alone, so every engine and worker count follows
    the same paths."""
    fs = sorted(freqs)
    length = max(1, min(length, math.ceil(len(fs) / MIN_CHAINS)))
    return [fs[k:k + length] for k in range(0, len(fs), length)]


def solve_chain(evaluate, chain, opts, known=None, finished=None, on_run=None) -> list:
    """The points of one chain in order; ``known`` {f: point} already done (read back), whose
    limits still seed their successors; ``finished(point)`` after each new one."""
    known = known or {}
    out = []
    guess = slope = None
    for f in chain:
        if f in known:
            p = known[f]
        else:
            cb = (lambda r, n, f=f: on_run(f, r, n)) if on_run else None
            p = solve_point(evaluate, f, opts, cb, guess=guess, slope=slope)  # bisection
            out.append(p)                                                    # ignores them
            if finished is not None:
                finished(p)
        guess = p["limit_amplitude_m"]
        slope = relative_slope(p["runs"], margin_parts(opts.criterion))
    return out


def _point(f, lim, r, runs, nonmono, method):
    pt = {"frequency_hz": f, "limit_amplitude_m": lim,
          "mode": r["mode"] if r else "", "wheel": r["wheel"] if r else -1,
          "rocking": bool(r.get("rocking", False)) if r else False,
          "non_monotonic": bool(nonmono), "method": method, "runs": runs}
    pt.update({k: r.get(k, float("nan")) if r else float("nan") for k in POINT_FROM_RUN})
    return CurvePoint(**pt)


# ------------------------------------------------------------------------- driving
def limit_curve(opts: CurveOptions, out=None, *, workers: int | None = None,
                scheduler: str | None = None, progress=None, resume: bool = True) -> list:
    """Compute the curve; returns the points sorted by frequency (and writes ``out`` after
    every finished point). ``resume`` False (``--fresh``) starts over and replaces ``out``.
    ``progress(points done, points, note)`` is called as points and runs finish (from worker
    threads too: it is called under a lock)."""
    opts = opts.validated()
    executor = Executor(workers, scheduler)
    store = open_store(out, opts) if out is not None else None
    done = store.load(fresh=not resume) if store is not None else 0
    try:
        return _sweep(opts, executor, store, done, progress)
    finally:
        if store is not None:
            store.close()


def _sweep(opts, executor, store, done, progress) -> list:
    """The curve's points still to do, in chains on the executor, into the store."""
    points = {f: store.points[f] for f in opts.frequencies
              if store is not None and f in store.points}
    todo = [f for f in opts.frequencies if f not in points]
    lock = threading.RLock()  # a point is counted and reported in one step
    total = len(opts.frequencies)

    def report(note):
        if progress is not None:
            with lock:
                progress(len(points), total, note)

    report(f"{done} of {total} points read back" if done else "")

    def finished(p):
        if store is not None:
            store.add(p)  # saved before it is counted
        with lock:  # counted and reported together: a run's note cannot take its count
            points[p["frequency_hz"]] = p
            report(f"{p['frequency_hz']:g} Hz done: {p['limit_amplitude_m'] * 1e3:.1f} mm, "
                   f"{p['mode'] or 'no derailment'}{' (rocking)' if p['rocking'] else ''}, "
                   f"{len(p['runs'])} runs")

    def on_run(f, r, n):
        m = max((r.get("margin_" + k, math.nan) for k in margin_parts(opts.criterion)),
                default=math.nan)  # the largest share of a threshold the run reached
        how = "derails" if r["derailed"] else (
            f"safe (margin {m:.2f})" if math.isfinite(m) else "safe")
        report(f"{f:g} Hz, run {n}: {r['amplitude_m'] * 1e3:.1f} mm {how}")

    # tasks: chains of neighbouring frequencies (the bracket search seeds each point with
    # the previous one's limit; one point per task otherwise), the longest first (a run lasts
    # t_start + 5 / f + settle): the workers then finish together instead of one waiting on
    # the slowest at the end. The order changes nothing else: a chain is fixed by the
    # frequencies alone, and the result is sorted by frequency.
    length = (opts.chain if opts.search in ("bracket", "margin") and opts.grid_amplitudes is None
              else 1)
    tasks = [tuple(c) for c in chains(opts.frequencies, length) if any(f in todo for f in c)]
    tasks.sort(key=lambda c: -sum(opts.run_duration(f) for f in c))
    known = dict(points)
    cache = Cache()

    def solve(chain):  # on this machine: each point is saved as it finishes
        ev = cache.get("curve", lambda: Evaluator(opts, stop=executor.stop))
        return solve_chain(ev, chain, opts, known, finished, on_run)

    def remote(chain):
        return (_chain_task, dataclasses.asdict(opts), chain,
                {f: known[f] for f in chain if f in known})

    for _, new in executor.map(solve, tasks, remote):
        if executor.remote:  # a Dask task's points come back when its chain is done
            for p in new:
                finished(p)
    if store is not None and not todo:
        store.write()
    return [points[f] for f in sorted(points)]


def _chain_task(opts_dict, chain, known):
    """One Dask task: a chain of frequencies on the worker's model of these options; returns
    its new points (``known``: the chain's points read back, which seed their successors)."""
    opts = CurveOptions(**opts_dict)
    ev = WORKER_CACHE.get(("curve", opts.key()), lambda: Evaluator(opts))
    return solve_chain(ev, chain, opts, known)
