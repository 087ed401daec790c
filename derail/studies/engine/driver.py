"""The one sweep driver of every study.

A study is a set of points (a frequency's limit, a period's and polarity's critical scale, a
sample's curve, a scaled vehicle value's limit, a mounting case), each found by its own runs.
The driver does what every study needs alike:

* the store is opened first (``open_study``): the finished points of the same inputs are read
  back and only the others are computed, so every study resumes after an interrupt;
* the points still to do are cut into tasks (``chains``: neighbours, fixed by the points
  alone, so that every engine and worker count follows the same searches), the longest first;
* the tasks run on the executor (one thread, the local cores, or Dask), each point is saved
  before it is counted and reported under one lock (``sweep``);
* within a task, ``walk_chain`` solves the points in order, each search seeded by its
  predecessor (a point read back seeds its successor as a new one would).

On Ctrl-C or an error the executor stops every run in flight (never counted) and the finished
points stay in the store.
"""

from __future__ import annotations

import contextlib
import math
import threading
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

#: a study is cut into at least this many chains (when it has as many points), so that a
#: small study still keeps several workers busy
MIN_CHAINS = 4


def chains(keys, length: int) -> list:
    """The keys, sorted, cut into runs of at most ``length`` neighbours (and into at least
    MIN_CHAINS runs). Fixed by the keys alone, so every engine and worker count follows the
    same paths."""
    ks = sorted(keys)
    length = max(1, min(length, math.ceil(len(ks) / MIN_CHAINS)))
    return [ks[k:k + length] for k in range(0, len(ks), length)]


def walk_chain(chain, solve, next_seed, *, known=None, finished=None, seed=None) -> list:
    """The points of one chain in order; returns the new ones.

    ``solve(key, seed)`` finds the point at ``key`` from ``seed`` (None for the first);
    ``next_seed(point, seed)`` is the seed of its successor. ``known`` {key: point} are
    already done (read back) and seed their successors as well; ``finished(point)`` is called
    after each new one.
    """
    known = known or {}
    out = []
    for key in chain:
        p = known.get(key)
        if p is None:
            p = solve(key, seed)
            out.append(p)
            if finished is not None:
                finished(p)
        seed = next_seed(p, seed)
    return out


@contextlib.contextmanager
def open_study(store, fresh: bool = False):
    """The study's store, taken and read back before anything runs (``fresh``: start over),
    given back when the study ends, finished or not. ``store`` None: nothing is kept."""
    if store is None:
        yield None
        return
    with store:
        store.load(fresh)
        yield store


def sweep(executor, tasks, solve, remote=None, *, store=None, key=None, total: int,
          progress=None, describe=str, expand=None, known=None, read_back_note=None) -> dict:
    """Run the tasks on ``executor`` and keep their points; returns {key: point} of the whole
    study (the points read back from ``store`` and the new ones).

    ``solve(task, finished, report)`` computes a task on this machine and calls
    ``finished(point)`` for each new point (``report(note)`` says how a run went);
    ``remote(task)`` = (module-level function, *args) for a Dask task, whose new points come
    back when it is done. ``key(point)`` is a point's place (default: the store's); ``total``
    the number of points of the study; ``progress(done, total, note)`` is called under a lock
    as points and runs finish; ``describe(point)`` is a finished point's note; ``expand(point)``
    the points it stands for (a mirror image as well: default itself). ``known``: the points
    of this study read back (default: all of the store's).
    """
    key = key or store.key
    points = dict(known if known is not None else (store.points if store is not None else {}))
    lock = threading.RLock()  # a point is counted and reported in one step

    def report(note):
        if progress is not None:
            with lock:
                progress(len(points), total, note)

    if read_back_note is None:
        read_back_note = f"{len(points)} of {total} points read back" if points else ""
    report(read_back_note)

    def finished(p):
        with lock:  # saved before it is counted; counted and reported together
            for q in (expand(p) if expand is not None else (p,)):
                if store is not None:
                    store.add(q)
                points[key(q)] = q
            report(describe(p))

    def local(task):
        return solve(task, finished, report)

    for _, new in executor.map(local, tasks, remote):
        if executor.remote:  # a Dask task's points come back when it is done
            for p in new:
                finished(p)
    return points


@dataclass(frozen=True)
class StudyResult(Sequence):
    """What every study returns: its points, sorted (``result[0]``, ``len(result)``, ``for p
    in result`` read them), where they are kept (``out``, None when nowhere), how many runs
    this call made and how many points it read back instead.

    ``result["name"]`` reads an attribute by name as well (the mapping form earlier versions
    returned)."""

    points: tuple = ()
    out: Path | None = None
    runs: int = 0
    read_back: int = 0

    def __getitem__(self, i):
        if isinstance(i, str):
            try:
                return getattr(self, i)
            except AttributeError:
                raise KeyError(i) from None
        return self.points[i]

    def __len__(self) -> int:
        return len(self.points)

    def __eq__(self, other):
        if isinstance(other, list | tuple):
            return list(self.points) == list(other)
        return NotImplemented

    __hash__ = None


def runs_made(points, read_back=()) -> int:
    """The runs of ``points`` other than those of the points read back."""
    old = {id(p) for p in read_back}
    return sum(len(getattr(p, "runs", ()) or ()) for p in points if id(p) not in old)
