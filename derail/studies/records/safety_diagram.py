"""The running-safety diagram (docs/seismic.md): the critical scale of a record against the
natural period of a viaduct deck between the ground and the track (derail.track.structure),
per polarity, with the ground's and the deck's PGA at it. Each point is a record limit on its
deck (``derail.studies.records.record_limit``), proven by its own runs; neighbouring periods form a
chain whose searches start from the previous period's critical scale; the study is kept
point by point and resumes (``derail.studies.engine.driver``).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from derail.errors import InputError
from derail.kernels import layout as L
from derail.studies.engine.driver import (
    StudyResult,
    chains,
    open_study,
    runs_made,
    sweep,
    walk_chain,
)
from derail.studies.engine.executor import WORKER_CACHE, Cache, Executor
from derail.studies.engine.fields import options, parse_values, polarities_of
from derail.studies.engine.points import ScalePoint
from derail.studies.engine.runners import RecordRunner
from derail.studies.records.record_file import (
    _deck_pga,
    _finite,
    _ground_pga,
    diagram_store,
)
from derail.studies.records.record_limit import asymmetry, critical_scale, mirrored
from derail.studies.records.record_options import POLARITIES, RecordOptions


def parse_periods(text: str) -> list:
    return parse_values(text, "`periods`", "seconds", lambda t: 0.0 <= t <= 20.0,
                        "from 0 (no structure) to 20 s")


def diagram_point(o: RecordOptions, period: float, polarity: int, cache: Cache = WORKER_CACHE,
                  stop=None, guess=None) -> ScalePoint:
    """One point of the diagram on an evaluator made once per period (in ``cache``: the
    study's, or the Dask worker's); ``guess``: the neighbouring period's critical scale."""
    ev = cache.get(("record", o.key(), period),
                   lambda: RecordRunner(o, period=period, stop=stop))
    pt = critical_scale(ev, polarity, o, guess=guess)
    s = _finite(pt.critical_scale)
    return dataclasses.replace(pt, period_s=period, ground_pga_m_s2=_ground_pga(o) * s,
                               deck_pgd_m=float(np.max(np.abs(ev.model.ttab[L.TT_LAT]))) * s,
                               deck_pga_m_s2=_deck_pga(o, period) * s)


#: neighbouring periods per chain of the safety diagram (and at least MIN_CHAINS chains):
#: three, as the limit curve's frequencies (CurveOptions.chain); measured against none, two
#: and five (benchmarks/RESULTS.md): a longer chain saves runs, fewer chains than about
#: three per worker leave a worker idle at the end
DIAGRAM_CHAIN = 3


def diagram_chain(o: RecordOptions, chain, polarity: int, known=None, cache=WORKER_CACHE,
                  stop=None, finished=None) -> list:
    """The points of one chain of periods in order (``engine.walk_chain``), each search
    starting from the previous period's critical scale (``known`` {period: point} read back
    seed their successors too); ``finished(point)`` after each new one. Returns the new
    points."""
    def solve(t, guess):
        return diagram_point(o, t, polarity, cache, stop, guess)

    def next_seed(pt, _guess):
        return pt.critical_scale if math.isfinite(pt.critical_scale) else None

    return walk_chain(chain, solve, next_seed, known=known, finished=finished)


def _diagram_task(opts_dict, chain, polarity, known):
    """One Dask task: a chain of periods on the worker's runners; returns its new points."""
    known = {float(t): ScalePoint.from_dict(pt) for t, pt in known.items()}
    return diagram_chain(RecordOptions(**opts_dict), chain, polarity, known)


def safety_diagram(o: RecordOptions, periods, out, *, workers=None, fresh=False,
                   progress=None, polarities=POLARITIES, scheduler=None,
                   mirror: bool = True) -> StudyResult:
    """The running-safety diagram: the critical scale of the record per deck period and
    polarity, saved as each finishes.

    Parameters
    ----------
    o : RecordOptions
        The record and the runs' options (``structure_damping``: the deck's damping ratio).
    periods : sequence of float
        The deck's natural periods [s] (0: the track on the ground).
    out : str or Path
        The study's HDF5 file; a rerun with the same inputs resumes from it.
    workers, scheduler, progress, fresh
        As for ``limit_curve``.
    polarities : sequence of int
        +1 and/or -1.
    mirror : bool
        The second polarity as the first's mirror image where nothing breaks the symmetry.

    Returns
    -------
    StudyResult
        ``ScalePoint`` per (period, polarity), sorted by period (+ first), with the ground's
        and the deck's PGA [m/s2] at the critical scale.

    Raises
    ------
    InputError
        A record that cannot be read, no periods, ``out`` of other inputs.

    Examples
    --------
    >>> from derail.studies.records.safety_diagram import parse_periods
    >>> parse_periods("0.5:1.5:0.5")
    [0.5, 1.0, 1.5]
    """
    o = options(o, RecordOptions, "o")
    polarities = polarities_of(polarities)
    executor = Executor(workers, scheduler)
    with open_study(diagram_store(out, o, periods), fresh) as store:
        read = dict(store.points)
        pts = _diagram(o, periods, polarities, executor, store, progress, mirror)
        return StudyResult(points=tuple(pts), out=store.path,
                           runs=runs_made(pts, read.values()), read_back=len(read))


def _diagram(o, periods, polarities, executor, store, progress, mirror=True) -> list:
    pols = list(dict.fromkeys(polarities))
    # the other polarity is the mirror image where nothing breaks the symmetry (asymmetry)
    mirror = mirror and len(pols) == 2 and not asymmetry(o)
    for t in periods:  # a mirror image is complete when its original is read back
        for pol in pols:
            if mirror and (t, pol) not in store.points and (t, -pol) in store.points:
                store.add(mirrored(store.points[(t, -pol)]))
    # chains of neighbouring periods (fixed by the periods alone: every engine and worker
    # count follows the same searches), the longest periods first: their runs are slowest
    tasks = [(tuple(c), pol) for pol in (pols[:1] if mirror else pols)
             for c in chains(periods, DIAGRAM_CHAIN)
             if any((t, pol) not in store.points for t in c)]
    tasks.sort(key=lambda task: (-max(task[0]), -task[1]))
    cache = Cache()

    def known(task):
        return {t: store.points[(t, task[1])] for t in task[0] if (t, task[1]) in store.points}

    def solve(task, finished, report):
        return diagram_chain(o, task[0], task[1], known(task), cache, executor.stop, finished)

    def remote(task):
        return (_diagram_task, dataclasses.asdict(o), task[0], task[1],
                {t: pt.to_dict() for t, pt in known(task).items()})

    done = sweep(executor, tasks, solve, remote, store=store, total=len(periods) * len(pols),
                 progress=progress,
                 expand=(lambda pt: (pt, mirrored(pt))) if mirror else None,
                 describe=lambda pt: (f"T = {pt.period_s:g} s, polarity {pt.polarity:+d}: "
                                      f"scale {pt.critical_scale:.3g}"
                                      + (" (and its mirror image)" if mirror else "")),
                 read_back_note="")
    if not tasks and not store.path.exists():
        raise InputError("no periods to compute")
    return sorted(done.values(), key=lambda pt: (pt["period_s"], -pt["polarity"]))
