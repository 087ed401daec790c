"""The record limit (docs/seismic.md): the smallest scale factor of a ground-motion record
that derails the car, per polarity (the record's lateral component along +y or -y of the
track). ``derail.studies.records.safety_diagram`` holds that critical scale against the natural
period of a viaduct deck, ``derail.studies.curves.sensitivity`` the limit at one frequency against
scaled vehicle values.

Every limit is proven as the limit curve's are: a derailing run at the critical scale and a
safe run within ``tol`` below it (0 is safe: the vehicle at rest on ideal track does not
derail). A run that is interrupted or diverges is never a result. Runs share one model per
structure: the vehicle's static equilibrium does not depend on the shaking, so a run only
scales the track-motion table (lateral rows by polarity x scale, vertical rows by scale).
The study is kept point by point in its store and resumes (``derail.studies.engine.driver``).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

from derail.studies.engine.driver import StudyResult, open_study, runs_made, sweep
from derail.studies.engine.executor import WORKER_CACHE, Cache, Executor
from derail.studies.engine.fields import options, polarities_of
from derail.studies.engine.points import ScalePoint
from derail.studies.engine.runners import RecordRunner
from derail.studies.engine.search import bisect_edge, grid_search, margin_parts
from derail.studies.records.record_file import (
    limit_store,
)
from derail.studies.records.record_options import (
    POLARITIES,
    RecordOptions,
    record_duration,
    scenario_for,
)


def critical_scale(run, polarity: int, o: RecordOptions, on_run=None,
                   guess=None) -> ScalePoint:
    """The critical scale: a derailing run at it, a safe run within ``o.tol`` below (or 0),
    by the margin search on the grid k x tol (the limit curve's, derail.studies.engine.search; its
    first run at ``guess``, a neighbour's critical scale, when given) or by bisection of
    [0, scale_max]. ``run(scale, polarity)`` -> run record."""
    runs = []

    def go(s):
        r = run(s, polarity)
        runs.append(r)
        if on_run is not None:
            on_run(r)
        return r

    def none_up_to_max():
        return ScalePoint(polarity=polarity, critical_scale=float("inf"), mode="",
                          rocking=False, wheel=-1, time_s=float("nan"), runs=runs,
                          note=f"no derailment up to scale {o.scale_max:g} (raise "
                               "`scale_max`)")

    if o.search == "margin":
        found = _margin_scale(go, o, guess)
        if found is None:
            return none_up_to_max()
        lo, hi, hi_r = found
    else:
        hi_r = go(o.scale_max)
        if not hi_r["derailed"]:
            return none_up_to_max()

        lo, hi, hi_r = bisect_edge(go, 0.0, o.scale_max, hi_r, o.tol)
    return ScalePoint(polarity=polarity, critical_scale=hi, safe_scale=lo, mode=hi_r.mode,
                      rocking=hi_r.rocking, wheel=hi_r.wheel, car=hi_r.car, time_s=hi_r.time_s,
                      runs=runs)


class _SafeAtMax(Exception):
    pass


def _margin_scale(go, o: RecordOptions, guess=None):
    """(safe scale, critical scale, its run) on the grid k x tol (``search.grid_search``), or
    None when scale_max is safe (first run at ``guess``, else at half of scale_max; scale_max
    only if that half is safe)."""
    def refuse(what, safe_at_max=True):
        raise _SafeAtMax(what)

    tol = o.tol
    criterion = ((o.scenario or {}).get("derailment") or {}).get("criterion", "direct")
    try:
        k, res, _ = grid_search(lambda s: go(s), tol, 0, int(math.floor(o.scale_max / tol + 1e-9)),
                                refuse, guess=guess, margins=margin_parts(criterion),
                                at_grid=lambda k: round(k * tol, 12))
    except _SafeAtMax:
        return None
    return round((k - 1) * tol, 12), round(k * tol, 12), res[k]


def asymmetry(o: RecordOptions) -> str:
    """What breaks the mirror symmetry of the runs ('' when nothing does): the car and its
    profiles are the same on both sides, the guard stands inside both rails, a deck moves
    the whole track and a vertical record both rails alike, so the run of the lateral
    record's other polarity is this one's mirror image, unless the track has an
    irregularity (its lateral and cross-level shapes are not mirrored with the shaking), the
    scenario an external load or the track a curve."""
    from derail.run.scenario import load_scenario

    sc = load_scenario(scenario_for(o)).data
    irr = sc.get("irregularity") or {}
    if any(irr.get(k) for k in ("lateral", "vertical", "cross_level", "file")):
        return "a track irregularity"
    if sc.get("external"):
        return "an external load"
    from derail.track.curve import curve_of

    if curve_of(sc["track"]) is not None:
        return "a curve (its outer rail is on one side)"
    return ""


def mirrored(pt: ScalePoint) -> ScalePoint:
    """The point of the other polarity as the mirror image of ``pt``: the same scales and
    outcomes, every wheel on the other side (wheel index i <-> i ^ 1)."""
    def side(w):
        return w ^ 1 if w >= 0 else w

    runs = [dataclasses.replace(r, polarity=-r.polarity, wheel=side(r.wheel)) for r in pt.runs]
    note = "; ".join(x for x in (pt.note, f"mirror image of polarity {pt.polarity:+d} (car "
                                 "and track mirror-symmetric)") if x)
    return dataclasses.replace(pt, polarity=-pt.polarity, wheel=side(pt.wheel), runs=runs,
                               note=note)


@dataclasses.dataclass(frozen=True, eq=False)
class RecordLimitResult(StudyResult):
    """A record limit: a point per polarity (``ScalePoint``, in the order asked for), the
    run length ``duration_s`` [s]."""

    duration_s: float = math.nan


def record_limit(o: RecordOptions, polarities=POLARITIES, out=None, *, workers=None,
                 scheduler=None, progress=None, fresh: bool = False,
                 mirror: bool = True) -> RecordLimitResult:
    """The smallest scale of a ground-motion record that derails the car, per polarity.

    Parameters
    ----------
    o : RecordOptions
        The record (a file or a bundled record's name), the vertical record, the speed
        ``speed_kmh`` [km/h], the run length ``duration_s`` [s], the largest scale tried
        ``scale_max`` and the tolerance ``tol`` on the scale [1].
    polarities : sequence of int
        +1 and/or -1: the record's lateral component along +y or -y of the track.
    out : str or Path, optional
        The study's HDF5 file, rewritten after every finished point; a rerun with the same
        inputs resumes from it. None: nothing is kept.
    workers, scheduler, progress, fresh
        As for ``limit_curve``.
    mirror : bool
        With car and track mirror-symmetric (no ``asymmetry``), the second polarity is the
        first's mirror image (not run).

    Returns
    -------
    RecordLimitResult
        A ``ScalePoint`` per polarity (``critical_scale`` inf: no derailment up to
        ``scale_max``).

    Raises
    ------
    InputError
        A record that cannot be read, options out of range, ``out`` of other inputs.

    Examples
    --------
    >>> from derail import RecordOptions
    >>> RecordOptions("kobe-ns", scale_max=2.0).validated().scale_max
    2.0
    """
    o = options(o, RecordOptions, "o")
    executor = Executor(workers, scheduler)
    pols = polarities_of(polarities)
    run = pols[:1] if mirror and len(pols) == 2 and not asymmetry(o) else pols
    cache = Cache()
    with open_study(limit_store(out, o) if out is not None else None, fresh) as store:
        read = dict(store.points) if store is not None else {}
        have = {pt.polarity: pt for pt in read.values()}
        todo = [pol for pol in run if pol not in have]

        def solve(pol, finished, report):
            ev = cache.get("record", lambda: RecordRunner(o, stop=executor.stop))
            pt = critical_scale(ev, pol, o, lambda r: report(
                f"polarity {pol:+d}: scale {r.scale:.3g} "
                f"{'derails' if r.derailed else 'safe'}"))
            finished(pt)
            return [pt]

        def remote(pol):
            return (_record_task, dataclasses.asdict(o), pol)

        def expand(pt):
            if len(run) < len(pols):
                return (pt, mirrored(pt))
            return (pt,)

        done = sweep(executor, todo, solve, remote, store=store,
                     key=lambda pt: POLARITIES.index(pt.polarity), total=len(pols),
                     progress=progress, expand=expand,
                     describe=lambda pt: f"polarity {pt.polarity:+d}: critical scale "
                                         f"{pt.critical_scale:.3g}",
                     known={POLARITIES.index(k): v for k, v in have.items()})
        by = {pt.polarity: pt for pt in done.values()}
        for pol in pols:  # a mirror image is complete when its original is read back
            if pol not in by:
                by[pol] = mirrored(by[-pol])
                if store is not None:
                    store.add(by[pol])
        pts = tuple(by[pol] for pol in pols)
        duration = cache.get("record", lambda: RecordRunner(o, stop=executor.stop)).duration \
            if todo else record_duration(o)
        return RecordLimitResult(points=pts, out=Path(out) if out is not None else None,
                                 runs=runs_made([by[pol] for pol in run], read.values()),
                                 read_back=len(read), duration_s=duration)


def _record_task(opts_dict, polarity):
    """One Dask task: the critical scale of one polarity on the worker's runner."""
    o = RecordOptions(**opts_dict)
    ev = WORKER_CACHE.get(("record", o.key(), None), lambda: RecordRunner(o))
    return [critical_scale(ev, polarity, o)]


def critical_runs(o: RecordOptions, points, *, workers=None) -> dict:
    """The critical run of each point that derails (its run at the critical scale, run again
    whole for the vehicle's response): {polarity: (Result, the derailing wheel in it)}. A
    mirror image's is its original's run, read on the other side."""
    o = o.validated()
    executor = Executor(workers)
    ev = RecordRunner(o, stop=executor.stop)
    finite = [pt for pt in points if math.isfinite(pt["critical_scale"])]
    images = {pt["polarity"] for pt in finite if "mirror image" in pt["note"]}
    todo = [pt for pt in finite if pt["polarity"] not in images]
    def solve(pt, finished, report):
        run = (pt["polarity"], ev.result(pt["critical_scale"], pt["polarity"]), pt["wheel"])
        finished(run)
        return [run]

    runs = sweep(executor, todo, solve, key=lambda run: run[0], total=len(todo))
    out = {pol: (res, wheel) for pol, res, wheel in runs.values()}
    for pt in finite:  # the image's wheel i is its original's wheel i ^ 1: the one that
        if pt["polarity"] in images and -pt["polarity"] in out:  # derailed there
            out[pt["polarity"]] = out[-pt["polarity"]]
    return out
