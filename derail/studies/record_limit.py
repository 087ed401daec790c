"""Seismic running-safety studies (docs/seismic.md).

* ``record_limit``: the smallest scale factor of a ground-motion record that derails the car,
  per polarity (the record's lateral component along +y or -y of the track).
* ``safety_diagram``: that critical scale against the natural period of a viaduct deck between
  the ground and the track (derail.track.structure), the running-safety diagram.
(``derail.studies.sensitivity`` holds the third seismic study: the limit at one frequency
against scaled vehicle values.)

Every limit is proven as the limit curve's are: a derailing run at the critical scale and a
safe run within ``tol`` below it (0 is safe: the vehicle at rest on ideal track does not
derail). A run that is interrupted or diverges is never a result. Runs share one model per
structure: the vehicle's static equilibrium does not depend on the shaking, so a run only
scales the track-motion table (lateral rows by polarity x scale, vertical rows by scale).
"""

from __future__ import annotations

import dataclasses
import json
import math
import threading
from pathlib import Path

import numpy as np

from derail.errors import InputError
from derail.kernels import layout as L
from derail.provenance import code_digest, digest, file_digest
from derail.run.scenario import scenario_inputs
from derail.studies.executor import WORKER_CACHE, Cache, Executor
from derail.studies.points import ScalePoint, ScaleRun
from derail.track.excitation import find_record

POLARITIES = (1, -1)


@dataclasses.dataclass
class RecordOptions:
    record: str
    vertical: str | None = None
    speed_kmh: float = 200.0
    duration: float | None = None  # None: to 5 s past the record's 95 % Arias time
    highpass_hz: float = 0.05
    scale_max: float = 4.0
    tol: float = 0.01
    structure_period: float = 0.0
    structure_damping: float = 0.05
    guard: bool = False
    scenario: dict = dataclasses.field(default_factory=dict)
    #: margin: the bracket search on the grid k x tol steered by the safe runs' margins
    #: (derail.studies.search); bisection: halve [0, scale_max] to tol
    search: str = "margin"

    def validated(self) -> RecordOptions:
        from derail.studies.options import check_types
        from derail.track.structure import check_structure

        check_types(self, {"guard": bool, "scenario": dict})

        files = {}
        for name in ("record", "vertical"):
            p = getattr(self, name)
            if p is not None:
                p = find_record(p)
                if not p.is_file():
                    raise InputError("is not a record file (give the .AT2, K-NET or CSV "
                                     "file)", path=str(p))
                files[name] = str(p)
        if not (0.0 < self.tol < self.scale_max <= 100.0):
            raise InputError(f"need 0 < --tol < --scale-max <= 100, got tol {self.tol:g}, "
                             f"scale max {self.scale_max:g}")
        if self.duration is not None and not 0.0 < self.duration < 1e4:
            raise InputError(f"--duration must be > 0 s, got {self.duration:g}")
        if not 0.0 < self.speed_kmh <= 600.0:
            raise InputError(f"--speed-kmh must be between 0 and 600, got {self.speed_kmh:g}")
        check_structure(self.structure_period, self.structure_damping, "--structure-period")
        if self.search not in ("margin", "bisection"):
            raise InputError(f"--search must be margin or bisection, got {self.search!r}")
        return dataclasses.replace(self, **files)  # a bundled record's name: its file

    def key(self) -> str:
        """A digest of the options (not of the files they name: ``provenance``)."""
        from derail import __version__

        return digest(json.dumps([dataclasses.asdict(self), __version__], sort_keys=True,
                                 default=str))

    def provenance(self) -> dict:
        """What the numbers depend on: the options, the record files, the vehicle, profiles
        and material, the package's code and version."""
        from derail import __version__

        out = {"options": self.key(), "record file": file_digest(self.record)}
        if self.vertical:
            out["vertical record file"] = file_digest(self.vertical)
        return {**out, **scenario_inputs(scenario_for(self)), "package code": code_digest(),
                "derail version": __version__}


def arias_end(acc, dt, share=0.95) -> float:
    """Time at which the record's Arias intensity (integral of a^2) reaches ``share``."""
    e = np.cumsum(np.asarray(acc) ** 2)
    return float(np.searchsorted(e, share * e[-1]) * dt)


def scenario_for(o: RecordOptions, period: float | None = None) -> dict:
    from derail.run.scenario import merge

    lat = {"type": "record", "file": str(Path(o.record).resolve()), "highpass_hz": o.highpass_hz}
    ex = {"lateral": lat, "vertical": {"type": "none"}}
    if o.vertical:
        ex["vertical"] = {"type": "record", "file": str(Path(o.vertical).resolve()),
                          "highpass_hz": o.highpass_hz}
    sc = {"name": f"record limit: {Path(o.record).name}", "duration": o.duration or 1.0,
          "speed_kmh": o.speed_kmh, "excitation": ex,
          "track": {"guard": {"enabled": bool(o.guard)}},
          "structure": {"period": o.structure_period if period is None else period,
                        "damping": o.structure_damping},
          "solver": {"output_dt": 5e-3, "stop_on_derailment": True}}
    return merge(sc, o.scenario or {})


class RecordEvaluator:
    """Runs of one record on one structure at any scale and polarity (thread-safe)."""

    def __init__(self, o: RecordOptions, period: float | None = None, stop=None):
        from derail.run.assembly import build_model, static_equilibrium
        from derail.run.scenario import load_scenario
        from derail.track import excitation as ex

        self.opts = o
        self.stop = stop or threading.Event()
        sc = load_scenario(scenario_for(o, period))
        if o.duration is None:
            rec = ex.read_record(o.record)
            sc.data["duration"] = min(arias_end(rec.acc, rec.dt) + 5.0, rec.dt * rec.npts)
        self.duration = float(sc.data["duration"])
        self.model = static_equilibrium(build_model(sc))

    def result(self, scale: float, polarity: int):
        """The whole run (a ``Result``) at ``scale`` and ``polarity``."""
        from derail.run.simulate import RunInterrupted, simulate

        if self.stop.is_set():
            raise RunInterrupted("the study is stopping")
        tt = self.model.ttab.copy()
        tt[[L.TT_LAT, L.TT_LAT_V]] *= polarity * scale
        tt[[L.TT_VER, L.TT_VER_V]] *= scale
        model = dataclasses.replace(self.model, ttab=np.ascontiguousarray(tt))
        return simulate(model.scenario, model=model, duration=self.duration, stop=self.stop)

    def __call__(self, scale: float, polarity: int) -> ScaleRun:
        res = self.result(scale, polarity)
        if res.status not in (0, 1):
            raise InputError(f"the run at scale {scale:g}, polarity {polarity:+d} diverged "
                             f"(status {res.status}): the model cannot follow this shaking "
                             "(a diverged run is never a point); lower --scale-max")
        return ScaleRun(scale=scale, polarity=polarity, derailed=bool(res.derailed),
                        mode=res.derail_mode, wheel=int(res.derail_wheel),
                        rocking=bool(res.derail_rocking),
                        time_s=float(res.derail_time) if res.derailed else float("nan"),
                        max_q_over_p=float(np.max(res.indices()["max_Q_over_P"])),
                        **{"margin_" + k: float(v) for k, v in res.info["margins"].items()})


def critical_scale(run, polarity: int, o: RecordOptions, on_run=None,
                   guess=None) -> ScalePoint:
    """The critical scale: a derailing run at it, a safe run within ``o.tol`` below (or 0),
    by the margin search on the grid k x tol (the limit curve's, derail.studies.search; its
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
                               "--scale-max)")

    if o.search == "margin":
        found = _margin_scale(go, o, guess)
        if found is None:
            return none_up_to_max()
        lo, hi, hi_r = found
    else:
        hi_r = go(o.scale_max)
        if not hi_r["derailed"]:
            return none_up_to_max()
        from derail.studies.search import bisect_edge

        lo, hi, hi_r = bisect_edge(go, 0.0, o.scale_max, hi_r, o.tol)
    return ScalePoint(polarity=polarity, critical_scale=hi, safe_scale=lo, mode=hi_r.mode,
                      rocking=hi_r.rocking, wheel=hi_r.wheel, time_s=hi_r.time_s, runs=runs)


def scale_unproven(p: ScalePoint, o: RecordOptions) -> str | None:
    """What is wrong with a stored critical scale, judged by its own runs (None: nothing): at
    the scale a derailing run whose mode, wheel, rocking and time the point has, a safe run
    within tol below it (or 0); no derailment: a safe run at the largest scale tried."""
    where = f"period {p.period_s:g} s, polarity {p.polarity:+d}" if math.isfinite(
        p.period_s) else f"polarity {p.polarity:+d}"
    eps = 1e-9 * max(o.scale_max, 1.0)
    if not math.isfinite(p.critical_scale):
        if any(r.derailed for r in p.runs) or not any(
                abs(r.scale - o.scale_max) <= eps for r in p.runs):
            return f"{where}: no derailment stored, but its runs do not show it"
        return None
    at = next((r for r in p.runs if r.derailed and abs(r.scale - p.critical_scale) <= eps),
              None)
    if at is None:
        return f"{where}: no derailing run at the stored critical scale"
    for name in ("mode", "wheel", "rocking", "time_s"):
        mine, its = p[name], at[name]
        if not (mine == its or (isinstance(mine, float) and math.isnan(mine)
                                and math.isnan(its))):
            return f"{where}: the stored {name} ({mine!r}) is not that of the run at the scale"
    below = max((r.scale for r in p.runs if not r.derailed and r.scale < p.critical_scale),
                default=0.0)
    if not p.critical_scale - below <= o.tol * (1.0 + 1e-6):
        return f"{where}: no safe run within tol below the stored critical scale"
    return None


class _SafeAtMax(Exception):
    pass


def _margin_scale(go, o: RecordOptions, guess=None):
    """(safe scale, critical scale, its run) on the grid k x tol, or None when scale_max is
    safe: the bracket search steered by the safe runs' margins (first run at ``guess``, else
    at half of scale_max; scale_max only if that half is safe)."""
    from derail.studies.search import bracket_point, margin_parts, margin_steer

    tol = o.tol
    k_max = int(math.floor(o.scale_max / tol + 1e-9))
    res = {}

    def at(k):
        if k not in res:
            res[k] = go(round(k * tol, 12))
        return res[k]

    def refuse(what):
        raise _SafeAtMax(what)

    criterion = ((o.scenario or {}).get("derailment") or {}).get("criterion", "direct")
    steer = margin_steer(res, margin_parts(criterion), tol, k_max, None)
    try:
        k = bracket_point(at, 0, k_max, guess, tol, refuse, steer)
    except _SafeAtMax:
        return None
    return round((k - 1) * tol, 12), round(k * tol, 12), res[k]


def asymmetry(o: RecordOptions) -> str:
    """What breaks the mirror symmetry of the runs ('' when nothing does): the car and its
    profiles are the same on both sides, the guard stands inside both rails, a deck moves
    the whole track and a vertical record both rails alike, so the run of the lateral
    record's other polarity is this one's mirror image, unless the track has an
    irregularity (its lateral and cross-level shapes are not mirrored with the shaking) or
    the scenario an external load."""
    from derail.run.scenario import load_scenario

    sc = load_scenario(scenario_for(o)).data
    irr = sc.get("irregularity") or {}
    if any(irr.get(k) for k in ("lateral", "vertical", "cross_level", "file")):
        return "a track irregularity"
    if sc.get("external"):
        return "an external load"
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


def record_limit(o: RecordOptions, polarities=POLARITIES, *, workers=None,
                 progress=None, mirror: bool = True) -> dict:
    """The critical scale per polarity; {"points": [...], "duration_s", "runs"}. With
    ``mirror`` and no ``asymmetry``, the second polarity is the first's mirror image (not
    run); ``runs``: the runs made."""
    o = o.validated()
    executor = Executor(workers)
    ev = RecordEvaluator(o, stop=executor.stop)
    pols = list(dict.fromkeys(polarities))
    run = pols[:1] if mirror and len(pols) == 2 and not asymmetry(o) else pols

    def one(p):
        return critical_scale(ev, p, o, progress)

    out = dict(executor.map(one, run))
    for p in pols:
        if p not in out:
            out[p] = mirrored(out[-p])
    return {"points": [out[p] for p in pols], "duration_s": ev.duration,
            "runs": sum(len(out[p].runs) for p in run)}


def critical_runs(o: RecordOptions, points, *, workers=None) -> dict:
    """The critical run of each point that derails (its run at the critical scale, run again
    whole for the vehicle's response): {polarity: (Result, the derailing wheel in it)}. A
    mirror image's is its original's run, read on the other side."""
    o = o.validated()
    executor = Executor(workers)
    ev = RecordEvaluator(o, stop=executor.stop)
    finite = [p for p in points if math.isfinite(p["critical_scale"])]
    images = {p["polarity"] for p in finite if "mirror image" in p["note"]}
    todo = [p for p in finite if p["polarity"] not in images]
    out = {p["polarity"]: (res, p["wheel"]) for p, res in executor.map(
        lambda p: ev.result(p["critical_scale"], p["polarity"]), todo)}
    for p in finite:  # the image's wheel i is its original's wheel i ^ 1: the one that
        if p["polarity"] in images and -p["polarity"] in out:  # derailed there
            out[p["polarity"]] = out[-p["polarity"]]
    return out


# ------------------------------------------------------------------------ safety diagram
def parse_periods(text: str) -> list:
    from derail.studies.options import parse_values

    return parse_values(text, "--periods", "seconds", lambda p: 0.0 <= p <= 20.0,
                        "from 0 (no structure) to 20 s")


#: the columns of a critical-scale point beside its scale: (field, units, long_name)
SCALE_POINT_COLUMNS = (
    ("mode", "", "derailment mode at the critical scale (jumping, mounting, overturning; "
                 "empty: none)"),
    ("wheel", "", "the derailing wheel, as the paper counts it (wheelset 1 at the front)"),
    ("time_s", "s", "time of the derailment in the critical run"),
    ("rocking", "1", "a whole side's lift preceded the derailment (1 yes, 0 no)"),
    ("ground_pga_m_s2", "m/s2", "the ground's peak acceleration at the critical scale"),
    ("deck_pga_m_s2", "m/s2", "the deck's peak acceleration at the critical scale"),
)


def scale_point_columns(h, points, axis, suffix: str = "", ground_pga=None) -> None:
    """The fields of critical-scale ``points`` other than the scale as datasets along
    ``axis`` (the wheel by its name, the flag as int8 with flag_values); ``ground_pga``: the
    unscaled record's PGA [m/s2], for points that do not carry theirs (a record limit on the
    ground: the deck's is the ground's)."""
    from derail.io import hdf5_column

    if ground_pga is not None:
        points = [dataclasses.replace(p, ground_pga_m_s2=ground_pga * p.critical_scale,
                                      deck_pga_m_s2=ground_pga * p.critical_scale)
                  if not math.isfinite(p.ground_pga_m_s2) and math.isfinite(p.critical_scale)
                  else p for p in points]
    for name, units, long_name in SCALE_POINT_COLUMNS:
        if name == "wheel":
            vals = [L.wheel_name(p["wheel"]) for p in points]
            hdf5_column(h, name + suffix, vals, axis, units, long_name)
        elif name == "mode":
            hdf5_column(h, name + suffix, [p["mode"] or "" for p in points], axis, units,
                        long_name)
        elif name == "rocking":
            hdf5_column(h, name + suffix, np.array([bool(p["rocking"]) for p in points],
                                                   dtype=np.int8), axis, units, long_name,
                        flag_values=np.array([0, 1], np.int8),
                        flag_meanings="not_rocking rocking")
        else:
            hdf5_column(h, name + suffix, np.array([p.get(name, math.nan) for p in points],
                                                   dtype=float), axis, units, long_name)


def _diagram_layout(h, pts) -> None:
    """The critical scales and the derailment at them as columns by period, one set per
    polarity (the points, with their runs, are in the store's JSON)."""
    rows = {}
    for p in pts:
        rows.setdefault(p["period_s"], {})[p["polarity"]] = p
    per = sorted(rows)
    from derail.io import hdf5_axis, hdf5_column

    axis = hdf5_axis(h, "period_s", np.asarray(per, dtype=float), "s",
                     "natural period of the viaduct deck (0: no structure)")
    for pol, name in ((1, "plus"), (-1, "minus")):
        side = "+y" if pol > 0 else "-y"
        have = [rows[t].get(pol) for t in per]
        hdf5_column(h, f"critical_scale_{name}",
                    np.asarray([p["critical_scale"] if p else math.nan for p in have]),
                    axis, "1", f"critical scale of the record, lateral component along {side}")
        if all(p is not None for p in have):
            scale_point_columns(h, have, axis, f"_{name}")


def diagram_point(o: RecordOptions, period: float, polarity: int, cache: Cache = WORKER_CACHE,
                  stop=None, guess=None) -> ScalePoint:
    """One point of the diagram on an evaluator made once per period (in ``cache``: the
    study's, or the Dask worker's); ``guess``: the neighbouring period's critical scale."""
    ev = cache.get(("record", o.key(), period),
                   lambda: RecordEvaluator(o, period=period, stop=stop))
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
    """The points of one chain of periods in order, each search starting from the previous
    period's critical scale (``known`` {period: point} read back seed their successors too);
    ``finished(point)`` after each new one. Returns the new points."""
    known = known or {}
    out, guess = [], None
    for t in chain:
        p = known.get(t)
        if p is None:
            p = diagram_point(o, t, polarity, cache, stop, guess)
            out.append(p)
            if finished is not None:
                finished(p)
        guess = p.critical_scale if math.isfinite(p.critical_scale) else None
    return out


def _diagram_task(opts_dict, chain, polarity, known):
    """One Dask task: a chain of periods on the worker's evaluators; returns its new points."""
    known = {float(t): ScalePoint.from_dict(p) for t, p in known.items()}
    return diagram_chain(RecordOptions(**opts_dict), chain, polarity, known)


def safety_diagram(o: RecordOptions, periods, out, *, workers=None, fresh=False,
                   progress=None, polarities=POLARITIES, scheduler=None,
                   mirror: bool = True) -> list:
    """The critical scale for every (period, polarity), saved as each finishes; the ground's
    and the deck's PGA at the critical scale. Threads on this machine, or Dask tasks
    (``scheduler`` "local" or tcp://HOST:PORT). With ``mirror`` and no ``asymmetry`` the
    second polarity is the first's mirror image. Returns the points sorted by period."""
    from derail.studies.store import Store

    o = o.validated()
    executor = Executor(workers, scheduler)
    prov = {**o.provenance(), "periods": digest(json.dumps([float(t) for t in periods]))}
    store = Store(out, "safety diagram", prov, key=lambda p: (p["period_s"], p["polarity"]),
                  options={**dataclasses.asdict(o), "periods": list(periods)},
                  layout=_diagram_layout, record=ScalePoint,
                  verify=lambda p: scale_unproven(p, o))
    with store:
        store.load(fresh)
        return _diagram(o, periods, polarities, executor, store, progress, mirror)


def _diagram(o, periods, polarities, executor, store, progress, mirror=True) -> list:
    pols = list(dict.fromkeys(polarities))
    # the other polarity is the mirror image where nothing breaks the symmetry (asymmetry)
    mirror = mirror and len(pols) == 2 and not asymmetry(o)
    for t in periods:  # a mirror image is complete when its original is read back
        for p in pols:
            if mirror and (t, p) not in store.points and (t, -p) in store.points:
                store.add(mirrored(store.points[(t, -p)]))
    from derail.studies.limit_curve import chains

    # chains of neighbouring periods (fixed by the periods alone: every engine and worker
    # count follows the same searches), the longest periods first: their runs are slowest
    tasks = [(tuple(c), p) for p in (pols[:1] if mirror else pols)
             for c in chains(periods, DIAGRAM_CHAIN)
             if any((t, p) not in store.points for t in c)]
    tasks.sort(key=lambda task: (-max(task[0]), -task[1]))
    cache = Cache()
    lock = threading.Lock()
    count = [len(store.points)]

    def finished(pt):
        with lock:
            store.add(pt)
            count[0] += 1
            if mirror:
                store.add(mirrored(pt))
                count[0] += 1
            if progress is not None:
                progress(count[0], len(periods) * len(pols),
                         f"T = {pt.period_s:g} s, polarity {pt.polarity:+d}: scale "
                         f"{pt.critical_scale:.3g}" + (" (and its mirror image)" if mirror
                                                        else ""))

    def known(task):
        return {t: store.points[(t, task[1])] for t in task[0] if (t, task[1]) in store.points}

    def one(task):
        return diagram_chain(o, task[0], task[1], known(task), cache, executor.stop, finished)

    def remote(task):
        return (_diagram_task, dataclasses.asdict(o), task[0], task[1],
                {t: p.to_dict() for t, p in known(task).items()})

    for _, new in executor.map(one, tasks, remote):
        if executor.remote:  # a Dask task's points come back when its chain is done
            for pt in new:
                finished(pt)
    if not tasks and not store.path.exists():
        raise InputError("no periods to compute")
    return sorted(store.points.values(), key=lambda p: (p["period_s"], -p["polarity"]))


def _finite(x):
    return x if math.isfinite(x) else math.nan


def _ground(o):
    """The processed ground record (read and integrated once per file and corner)."""
    from derail.track import excitation as ex

    key = (str(find_record(o.record).resolve()), o.highpass_hz)
    with _GROUND_LOCK:
        if key not in _GROUNDS:
            _GROUNDS[key] = ex.process_record(ex.read_record(o.record),
                                              highpass_hz=o.highpass_hz or None)
        return _GROUNDS[key]


_GROUNDS: dict = {}
_GROUND_LOCK = threading.Lock()


def _ground_pga(o) -> float:
    return float(np.max(np.abs(_ground(o).acc)))


def _deck_pga(o, period) -> float:
    from derail.track.structure import deck_motion

    return float(np.max(np.abs(deck_motion(_ground(o), period, o.structure_damping).acc)))
