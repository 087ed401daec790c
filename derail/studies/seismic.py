"""Seismic running-safety studies (docs/seismic.md).

* ``record_limit``: the smallest scale factor of a ground-motion record that derails the car,
  per polarity (the record's lateral component along +y or -y of the track).
* ``safety_diagram``: that critical scale against the natural period of a viaduct deck between
  the ground and the track (derail.track.structure), the running-safety diagram.
* ``sensitivity``: the limit amplitude of the artificial wave at one frequency when one value
  of the vehicle file is scaled by each factor: which estimate the answer hangs on.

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
import os
import threading
from pathlib import Path

import numpy as np

from derail.errors import InputError
from derail.kernels import layout as L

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

    def validated(self) -> RecordOptions:
        from derail.track.structure import check_structure

        for name in ("record", "vertical"):
            p = getattr(self, name)
            if p is not None and not Path(p).is_file():
                raise InputError("no such record file", path=str(p))
        if not (0.0 < self.tol < self.scale_max <= 100.0):
            raise InputError(f"need 0 < --tol < --scale-max <= 100, got tol {self.tol:g}, "
                             f"scale max {self.scale_max:g}")
        if self.duration is not None and not 0.0 < self.duration < 1e4:
            raise InputError(f"--duration must be > 0 s, got {self.duration:g}")
        if not 0.0 < self.speed_kmh <= 600.0:
            raise InputError(f"--speed-kmh must be between 0 and 600, got {self.speed_kmh:g}")
        check_structure(self.structure_period, self.structure_damping, "--structure-period")
        return self

    def key(self) -> str:
        from derail import __version__
        from derail.studies.store import _digest, _file_digest, code_digest

        files = [_file_digest(p) for p in (self.record, self.vertical) if p]
        return _digest(json.dumps([dataclasses.asdict(self), files, code_digest(),
                                   __version__], sort_keys=True, default=str))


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

    def __call__(self, scale: float, polarity: int) -> dict:
        from derail.run.simulate import RunInterrupted, simulate

        if self.stop.is_set():
            raise RunInterrupted("the study is stopping")
        tt = self.model.ttab.copy()
        tt[[L.TT_LAT, L.TT_LAT_V]] *= polarity * scale
        tt[[L.TT_VER, L.TT_VER_V]] *= scale
        model = dataclasses.replace(self.model, ttab=np.ascontiguousarray(tt))
        res = simulate(model.scenario, model=model, duration=self.duration, stop=self.stop)
        if res.status not in (0, 1):
            raise InputError(f"the run at scale {scale:g}, polarity {polarity:+d} diverged "
                             f"(status {res.status}); reduce solver.dt_tread")
        return {"scale": scale, "polarity": polarity, "derailed": bool(res.derailed),
                "mode": res.derail_mode, "wheel": int(res.derail_wheel),
                "rocking": bool(res.derail_rocking),
                "time_s": float(res.derail_time) if res.derailed else float("nan"),
                "max_q_over_p": float(np.max(res.indices()["max_Q_over_P"]))}


def critical_scale(run, polarity: int, o: RecordOptions, on_run=None) -> dict:
    """Bisection on the scale factor: a derailing run at the result, a safe run within
    ``o.tol`` below (or 0). ``run(scale, polarity)`` -> run record."""
    runs = []

    def go(s):
        r = run(s, polarity)
        runs.append(r)
        if on_run is not None:
            on_run(r)
        return r

    hi_r = go(o.scale_max)
    if not hi_r["derailed"]:
        return {"polarity": polarity, "critical_scale": float("inf"), "mode": "",
                "rocking": False, "wheel": -1, "time_s": float("nan"), "runs": runs,
                "note": f"no derailment up to scale {o.scale_max:g} (raise --scale-max)"}
    from derail.studies.limit_curve import bisect_edge

    lo, hi, hi_r = bisect_edge(go, 0.0, o.scale_max, hi_r, o.tol)
    return {"polarity": polarity, "critical_scale": hi, "safe_scale": lo,
            "mode": hi_r["mode"], "rocking": hi_r["rocking"], "wheel": hi_r["wheel"],
            "time_s": hi_r["time_s"],
            "runs": runs, "note": ""}


def _threads(tasks, fn, workers, stop):
    """fn(task) for every task in threads; on an error or Ctrl-C every run in flight stops."""
    from concurrent.futures import ThreadPoolExecutor, as_completed, wait

    n = max(1, min(workers or os.cpu_count() or 1, len(tasks)))
    with ThreadPoolExecutor(max_workers=n) as pool:
        futs = {pool.submit(fn, t): t for t in tasks}
        try:
            for fu in as_completed(futs):
                yield futs[fu], fu.result()
        except BaseException:
            stop.set()
            for fu in futs:
                fu.cancel()
            wait(list(futs))
            raise


def record_limit(o: RecordOptions, polarities=POLARITIES, *, workers=None,
                 progress=None) -> dict:
    """The critical scale per polarity; {"polarity": {...}, "duration_s", "ground": th}."""
    o = o.validated()
    ev = RecordEvaluator(o)

    def one(p):
        return critical_scale(ev, p, o, progress)

    out = dict(_threads(list(polarities), one, workers, ev.stop))
    return {"points": [out[p] for p in polarities], "duration_s": ev.duration}


# ------------------------------------------------------------------------ safety diagram
class PointStore:
    """Finished points of a study in an HDF5 file, rewritten atomically after each one and
    read back by a rerun with the same key; a file of another key is never resumed nor
    replaced (``fresh`` replaces it)."""

    def __init__(self, path, key: str, kind: str):
        self.path, self.key, self.kind = Path(path), key, kind
        self.points: dict = {}

    def load(self, fresh: bool) -> int:
        import h5py

        if fresh or not self.path.exists():
            return 0
        try:
            with h5py.File(self.path, "r") as h:
                kind, key = h.attrs.get("format"), h.attrs.get("key")
                pts = json.loads(h.attrs["points"])
        except (OSError, KeyError, ValueError):
            raise InputError("cannot read this file to resume it (damaged?); use --fresh",
                             path=str(self.path)) from None
        if kind != self.kind or key != self.key:
            raise InputError(f"holds a {kind} of other inputs; not resumed nor replaced "
                             "(use --fresh or another --out)", path=str(self.path))
        self.points = {tuple(p["task"]): p for p in pts}
        return len(self.points)

    def add(self, task, point, arrays=None) -> None:
        from derail.io import atomic_hdf5

        self.points[tuple(task)] = {**point, "task": list(task)}
        pts = [self.points[k] for k in sorted(self.points)]
        with atomic_hdf5(self.path) as h:
            h.attrs["format"] = self.kind
            h.attrs["key"] = self.key
            h.attrs["points"] = json.dumps(pts, default=float)
            for name, col in (arrays or (lambda p: {}))(pts).items():
                h.create_dataset(name, data=np.asarray(col, dtype=float))


def parse_periods(text: str) -> list:
    from derail.studies.limit_curve import parse_values

    return parse_values(text, "--periods", "seconds", lambda p: 0.0 <= p <= 20.0,
                        "from 0 (no structure) to 20 s")


def _diagram_arrays(pts):
    rows = {}
    for p in pts:
        rows.setdefault(p["period_s"], {})[p["polarity"]] = p
    per = sorted(rows)
    col = {"period_s": per}
    for pol, name in ((1, "plus"), (-1, "minus")):
        col[f"critical_scale_{name}"] = [rows[t].get(pol, {}).get("critical_scale", math.nan)
                                         for t in per]
    return col


_WORKER_RECORDS: dict = {}


def diagram_point(o: RecordOptions, period: float, polarity: int, evs=None, lock=None,
                  stop=None) -> dict:
    """One point of the diagram on an evaluator cached per period (in ``evs``, or per Dask
    worker process)."""
    from contextlib import nullcontext

    evs = _WORKER_RECORDS if evs is None else evs
    key = (o.key(), period)
    with lock or nullcontext():
        ev = evs.get(key)
    if ev is None:
        ev = RecordEvaluator(o, period=period, stop=stop)
        with lock or nullcontext():
            evs[key] = ev
    pt = critical_scale(ev, polarity, o)
    s = _finite(pt["critical_scale"])
    pt.update(period_s=period, ground_pga_m_s2=_ground_pga(o) * s,
              deck_pgd_m=float(np.max(np.abs(ev.model.ttab[L.TT_LAT]))) * s,
              deck_pga_m_s2=_deck_pga(o, period) * s)
    return pt


def _diagram_task(opts_dict, period, polarity):
    """One Dask task: one (period, polarity) on a worker-cached evaluator."""
    return diagram_point(RecordOptions(**opts_dict), period, polarity)


def _dask_points(o, tasks, scheduler):
    """(task, point) as the cluster finishes them; Ctrl-C drops the tasks in flight."""
    from derail.studies.executor import dask_client, dask_results

    with dask_client(scheduler) as client:
        od = dataclasses.asdict(o)
        futs = {client.submit(_diagram_task, od, t, p, pure=False): (t, p) for t, p in tasks}
        for fu, pt in dask_results(client, futs):
            yield futs[fu], pt


def safety_diagram(o: RecordOptions, periods, out, *, workers=None, fresh=False,
                   progress=None, polarities=POLARITIES, scheduler=None) -> list:
    """The critical scale for every (period, polarity), saved as each finishes; the ground's
    and the deck's PGA at the critical scale. Threads on this machine, or Dask tasks
    (``scheduler`` "local" or tcp://HOST:PORT). Returns the points sorted by period."""
    o = o.validated()
    store = PointStore(out, _digest_of(o, periods), "derail safety diagram")
    store.load(fresh)
    tasks = [(t, p) for t in periods for p in polarities if (t, p) not in store.points]
    stop = threading.Event()
    evs, lock = {}, threading.Lock()
    # the longest structure period first: the slowest runs start first
    tasks.sort(key=lambda tp: (-tp[0], -tp[1]))

    def one(task):
        return diagram_point(o, task[0], task[1], evs, lock, stop)

    done = len(store.points)
    results = (_dask_points(o, tasks, scheduler) if scheduler and tasks
               else _threads(tasks, one, workers, stop))
    for task, pt in results:
        store.add(task, pt, _diagram_arrays)
        done += 1
        if progress is not None:
            progress(done, len(periods) * len(polarities),
                     f"T = {task[0]:g} s, polarity {task[1]:+d}: scale "
                     f"{pt['critical_scale']:.3g}")
    if not tasks and not store.path.exists():
        raise InputError("no periods to compute")
    return sorted(store.points.values(), key=lambda p: (p["period_s"], -p["polarity"]))


def _finite(x):
    return x if math.isfinite(x) else math.nan


def _digest_of(o, periods):
    from derail.studies.store import _digest

    return _digest(json.dumps([o.key(), list(periods)]))


def _ground(o):
    """The processed ground record (read and integrated once per file and corner)."""
    from derail.track import excitation as ex

    key = (str(Path(o.record).resolve()), o.highpass_hz)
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


# ------------------------------------------------------------------------ sensitivity
def base_value(name: str, vehicle: str = "shinkansen") -> float:
    from derail.vehicle.parameters import load_vehicle

    veh = load_vehicle(vehicle)
    if name not in veh.values:
        close = sorted(k for k in veh.values if k.split(".")[-1] == name.split(".")[-1])
        raise InputError(f"the vehicle has no value {name!r}"
                         + (f"; did you mean {', '.join(close)}?" if close else
                            "; names are SECTION.KEY as in data/vehicles/shinkansen.toml"))
    return veh.values[name]


def sensitivity(frequency: float, parameters, factors, *, tol=1e-3, workers=None,
                progress=None, **curve_kw) -> dict:
    """The limit amplitude at ``frequency`` with each parameter scaled by each factor (and
    the base). {"base_limit_m", "parameters": {name: {factor: limit_m}}, "points": [...]}"""
    from derail.studies.limit_curve import CurveOptions, Evaluator, solve_point

    if not parameters:
        raise InputError("give at least one --parameter SECTION.KEY")
    if not factors or any(not (f > 0 and math.isfinite(f)) for f in factors):
        raise InputError(f"--factors must be positive numbers, got {factors}")
    from derail.vehicle.parameters import load_vehicle

    tasks = [(p, f) for p in parameters for f in factors]
    bases = {p: base_value(p) for p in parameters}
    for name, fac in tasks:  # every case's vehicle is checked before any run
        try:
            load_vehicle("shinkansen", {name: bases[name] * fac})
        except InputError as exc:
            raise InputError(f"{name} x {fac:g} = {bases[name] * fac:g} is not a valid "
                             f"vehicle: {exc}") from None
    stop = threading.Event()
    seed = {}

    def one(task):
        name, fac = task
        sc = {"vehicle": {"overrides": {name: bases[name] * fac}}} if name else {}
        o = CurveOptions(frequencies=[frequency], tol=tol, scenario=sc, **curve_kw).validated()
        ev = Evaluator(o)
        ev.stop = stop
        # the bracket search starts from the base limit (the first bracket only: the limit
        # is proven by its own runs)
        return solve_point(ev, frequency, o, guess=seed.get("base"))

    res = {("", 1.0): one(("", 1.0))}
    seed["base"] = res[("", 1.0)]["limit_amplitude_m"]
    if progress is not None:
        progress(1, 1 + len(tasks), f"base: {seed['base'] * 1e3:.1f} mm")
    for k, (task, pt) in enumerate(_threads(tasks, one, workers, stop), start=2):
        res[task] = pt
        if progress is not None:
            progress(k, 1 + len(tasks), f"{task[0]} x {task[1]:g}: "
                                        f"{pt['limit_amplitude_m'] * 1e3:.1f} mm")
    out = {"frequency_hz": frequency, "base_limit_m": res[("", 1.0)]["limit_amplitude_m"],
           "parameters": {p: {f"{f:g}": res[(p, f)]["limit_amplitude_m"] for f in factors}
                          for p in parameters},
           "base_values": bases, "modes": {f"{t[0] or 'base'}@{t[1]:g}": r["mode"]
                                           for t, r in res.items()}}
    return out
