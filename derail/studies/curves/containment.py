"""Containment limits (docs/post-derailment.md): per frequency of the artificial wave the
derailment limit and the containment limit, the smallest amplitude at which a wheelset passes
the containment offset within ``after_derailment_s`` of its derailment (or the car overturns),
for the car with each containment device and without.

The derailment limits are one limit curve per device (``derail.studies.curves.limit_curve``). Each
containment limit is a limit curve of its own frequency (``CurveOptions.limit``: its runs go
on past their derailment and count as past the limit once a wheelset passed
``track.containment_offset``), searched by the unsteered bracket (the runs' margins are the
derailment's) up to CAP times the derailment limit: the same proof, resume and files as any
limit curve. (Not from the derailment limit up: a wheel that slides inward past its rail
head's gauge edge before any flange passes its crown stays on the tables' first row in a run
that stops at its derailment, and drops off the rail in one that goes on; docs/
post-derailment.md.) A
point whose car stays contained up to the bracket's top, or whose run diverges (never a
result), has no containment limit and says why. The axle boxes' guides touch nothing before a
derailment (a guide reaches the rail only once a wheel has dropped off it), so the car with
guides has the derailment limit of the car without; that curve is computed once.
"""

from __future__ import annotations

import dataclasses
import json
import math
import threading
from pathlib import Path

from derail.errors import InputError, finite_number
from derail.run.scenario import UPPER
from derail.studies.curves.curve_options import CurveOptions
from derail.studies.engine.driver import StudyResult
from derail.studies.engine.points import PointRecord

#: the devices a study compares: none, the axle boxes' L-shaped guides
#: (``derail.track.off_rail.Guides``), the paper's guard inside the gauge (Eq. 19-20) given a
#: top GUARD_TOP above the rail top, so that a wheel can climb over it
#: (``derail.track.rail.Guard.height``)
DEVICES = ("none", "guides", "guard")
#: m: the guard's top above the rail top in the study (estimate: no guard's height was in
#: reach; a flange lifted 80 mm, its height and this, climbs it)
GUARD_TOP = 0.05
#: the containment bracket's top, as a multiple of the derailment limit
CAP = 4.0
#: the largest containment offset [m] and time after the derailment [s]: the scenario's
OFFSET_MAX = UPPER["track.containment_offset"][0]
AFTER_MAX = UPPER["solver.after_derailment"][0]


@dataclasses.dataclass
class ContainmentOptions:
    """A containment study: the frequencies [Hz], the devices (DEVICES), the containment
    offset [m] and the time a run goes on after its derailment [s]; ``curve``: further
    CurveOptions fields every curve shares (``tol_m``, ``amp_max_m``, ``speed_kmh``, ...);
    ``track``: the scenario's ``[track]`` values every run takes (``{"curve": {...}}``: on a
    curve; {}: straight track)."""

    frequencies: list
    devices: tuple = DEVICES
    containment_offset_m: float = 0.5
    after_derailment_s: float = 2.0
    curve: dict = dataclasses.field(default_factory=dict)
    track: dict = dataclasses.field(default_factory=dict)

    def validated(self) -> ContainmentOptions:
        """These options checked (an InputError names the field and what it takes); returns
        them."""
        bad = [d for d in self.devices if d not in DEVICES]
        if bad or not self.devices or len(set(self.devices)) < len(self.devices):
            raise InputError(f"`devices` must be some of {', '.join(DEVICES)}, each once, got "
                             f"{list(self.devices)!r}")
        names = [f"{float(f):g}" for f in self.frequencies]  # each point's file is F Hz
        if len(set(names)) < len(names):
            raise InputError(f"`frequencies` must differ as their files are named (one per "
                             f"frequency: {', '.join(n + ' Hz' for n in names)}), got "
                             f"{list(self.frequencies)!r}")
        for name, top, unit in (("containment_offset_m", OFFSET_MAX, "m"),
                                ("after_derailment_s", AFTER_MAX, "s")):
            v = getattr(self, name)
            if not (finite_number(v) and 0 < v <= top):
                raise InputError(f"`{name}` must be a number of {unit} above 0 and at most "
                                 f"{top:g}, got {v!r}")
        for key in ("frequencies", "guard", "limit", "search", "scan_step_m", "scenario"):
            if key in self.curve:
                raise InputError(f"`curve` may not set {key!r}: the study sets it per curve")
        if not isinstance(self.track, dict) or set(self.track) - {"curve"}:
            raise InputError(f"`track` must be a table of the scenario's track.curve, got "
                             f"{self.track!r}")
        return self

    def derailment_curves(self) -> list:
        """(device, CurveOptions) of the derailment curves, the guides' being the car's own."""
        out = []
        for device in self.devices:
            d = "none" if device == "guides" else device
            if d not in [x for x, _ in out]:
                out.append((d, CurveOptions(**dict(self.curve, frequencies=list(
                    self.frequencies), guard=d == "guard"), scenario=_guard(d, self.track)
                ).validated()))
        return out

    def containment_curve(self, device: str, f: float, limit_m: float) -> CurveOptions:
        """The containment curve at frequency f, bracketed from 0 to CAP times the derailment
        limit ``limit_m`` (or ``amp_max_m``, if lower)."""
        top = min(self.curve.get("amp_max_m", 1.0), CAP * limit_m)
        scenario = {"guides": {"enabled": device == "guides"},
                    "solver": {"after_derailment": self.after_derailment_s},
                    "track": {"containment_offset": self.containment_offset_m,
                              **_guard(device, self.track).get("track", {})}}
        return CurveOptions(**dict(self.curve, frequencies=[f], guard=device == "guard",
                                   amp_min_m=0.0, amp_max_m=top,
                                   limit="containment", search="bracket", scan_step_m=0.0,
                                   check_monotonic=False, scenario=scenario)).validated()


def _guard(device: str, track: dict) -> dict:
    """The scenario's part of a device and of the study's track ({} for neither: the keys
    of the stores made before a study took a track)."""
    guard = {"guard": {"height": GUARD_TOP}} if device == "guard" else {}
    return {"track": {**track, **guard}} if (track or guard) else {}


#: the kind of the study's own file (OUT/containment.h5: its rows, the table of the study)
KIND = "containment study"


def open_containment_store(out: Path, opts: ContainmentOptions):
    """The study's own file in ``out``: a row per device and frequency, with the options and
    the code they come from. The study may grow by frequencies and devices; another offset,
    time after the derailment or curve option is another study (refused before any file is
    written)."""
    from derail import __version__
    from derail.provenance import code_digest, digest
    from derail.studies.engine.store import Store

    options = dataclasses.asdict(opts)
    fixed = {k: v for k, v in options.items() if k not in ("frequencies", "devices")}
    return Store(out / "containment.h5", KIND,
                 {"options": digest(json.dumps(fixed, sort_keys=True, default=str)),
                  "package code": code_digest(), "derail version": __version__},
                 key=lambda r: (r["device"], float(r["frequency_hz"])), options=options,
                 grows=("frequencies", "devices"))


@dataclasses.dataclass(frozen=True)
class ContainmentRow(PointRecord):
    """A device's two limits at one frequency [m]: ``containment_m`` NaN where none was
    found (``contained_to_m``: the search's top where the car stayed contained up to it,
    else NaN; ``note`` says why)."""

    device: str
    frequency_hz: float
    derailment_m: float
    containment_m: float
    contained_to_m: float = math.nan
    note: str = ""


@dataclasses.dataclass(frozen=True, eq=False)
class ContainmentResult(StudyResult):
    """A containment study: its points are the rows (``ContainmentRow``, by device in
    DEVICES' order, then frequency) of every row of the folder's study, the earlier ones
    too; ``derailment`` {device: the derailment curve's points} (the guides' is the car's
    own); ``options`` the study's."""

    derailment: dict = dataclasses.field(default_factory=dict)
    options: ContainmentOptions | None = None

    @property
    def curves(self) -> dict:
        """{(device, "derailment" | "containment"): points}, the figure's form: the
        derailment curves' points and, per row, its containment limit as a point
        (``limit_amplitude_m``, ``contained_to_m``, ``note``)."""
        out = {}
        for r in self.points:
            out.setdefault((r.device, "derailment"), list(self.derailment.get(r.device, ())))
            out.setdefault((r.device, "containment"), []).append({
                "frequency_hz": r.frequency_hz, "limit_amplitude_m": r.containment_m,
                "contained_to_m": r.contained_to_m, "note": r.note})
        return out


def containment(opts: ContainmentOptions, out, *, workers=None, scheduler=None, progress=None,
                fresh: bool = False) -> ContainmentResult:
    """Every curve of the study into ``out`` (a folder: DEVICE-derailment.h5, and
    DEVICE-containment-F.h5 per frequency F, each resumable as a limit curve, and the
    study's rows in containment.h5). The derailment curves run one after another, each on
    the executor; then the containment points are the tasks of one sweep (``engine.sweep``)
    on the same engine, each point's curve computed within its task (on one thread; on Dask
    on its worker, whose point curve is not kept as a file: the row is). A folder holding a
    study of other inputs is refused before anything runs (``fresh``: start over, every file
    of the study replaced). Returns the rows of the folder's study (``ContainmentResult``)."""
    from derail.studies.engine.driver import open_study

    opts = opts.validated()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with open_study(open_containment_store(out, opts), fresh) as store:
        if fresh:  # start over: no file of the earlier study stays beside the new one
            for f in [*out.glob("*-derailment.h5"), *out.glob("*-containment-*Hz.h5"),
                      out / "containment.csv", out / "containment.png"]:
                f.unlink(missing_ok=True)
        return _study(opts, out, store, workers, scheduler, progress, fresh)


def containment_row(opts: ContainmentOptions, device: str, f: float, lim: float,
                    path=None, fresh: bool = False) -> tuple:
    """One point: the containment curve of ``device`` at ``f`` from the derailment limit
    ``lim`` [m], on this thread (its curve in ``path``, None: not kept): (the store's row,
    without its device and derailment limit; the runs it made)."""
    from derail.studies.curves.limit_curve import BracketError, limit_curve
    from derail.studies.engine.runners import DivergedRun

    co = opts.containment_curve(device, f, lim)
    try:
        res = limit_curve(co, path, workers=1, fresh=fresh)
        return {"frequency_hz": f, "limit_amplitude_m": res[0].limit_amplitude_m, "note": "",
                "contained_to_m": math.nan}, res.runs
    except BracketError as exc:
        if not exc.safe_at_max:
            raise
        return {"frequency_hz": f, "limit_amplitude_m": math.nan,
                "note": f"contained up to {co.amp_max_m * 1e3:g} mm (the search's top: "
                        + (f"{CAP:g} x the derailment limit)"
                           if co.amp_max_m >= CAP * lim - 1e-12 else "amp_max_m)"),
                "contained_to_m": co.amp_max_m}, 0
    except DivergedRun as exc:
        return {"frequency_hz": f, "limit_amplitude_m": math.nan,
                "note": f"a run diverged ({exc}): no limit", "contained_to_m": math.nan}, 0


def _remote_row(opts, device, f, lim) -> list:
    """A Dask task: one point's row, its device and derailment limit with it."""
    row, _ = containment_row(opts, device, f, lim)
    return [{**row, "device": device, "derailment_m": lim}]


def _study(opts, out, store, workers, scheduler, progress, fresh) -> ContainmentResult:
    """The study on its open store (``containment``)."""
    from derail.studies.curves.limit_curve import limit_curve
    from derail.studies.engine.driver import sweep
    from derail.studies.engine.executor import Executor

    der = {}
    made = [0]  # runs made by this call
    lock = threading.Lock()
    curves = opts.derailment_curves()
    n = len(opts.frequencies)
    total = (len(curves) + len(opts.devices)) * n

    for k, (device, co) in enumerate(curves):
        def step(d, _t, note, k=k, device=device):
            if progress is not None:
                progress(k * n + d, total, f"{device}, derailment: {note}")

        res = limit_curve(co, out / f"{device}-derailment.h5", workers=workers,
                          scheduler=scheduler, progress=step, fresh=fresh)
        der[device] = tuple(res)
        made[0] += res.runs
    if "guides" in opts.devices:
        der["guides"] = der["none"]
    known = dict(store.points)
    tasks = [(d, p.frequency_hz, p.limit_amplitude_m) for d in opts.devices
             for p in der[d] if (d, float(p.frequency_hz)) not in known]

    def solve(task, finished, _report):  # one point: its own curve, on this thread
        device, f, lim = task
        row, runs = containment_row(opts, device, f, lim,
                                    out / f"{device}-containment-{f:g}Hz.h5", fresh)
        with lock:
            made[0] += runs
        finished({**row, "device": device, "derailment_m": lim})
        return []

    def note(r):
        return (f"{r['device']}, containment at {r['frequency_hz']:g} Hz: "
                + (r["note"] or f"{r['limit_amplitude_m'] * 1e3:.0f} mm"))

    done = len(curves) * n

    def point_step(d, _t, text):  # the points' progress, after the derailment curves'
        if progress is not None:
            progress(done + d, total, text)

    sweep(Executor(workers, scheduler), tasks, solve,
          lambda t: (_remote_row, opts, *t), store=store, total=len(tasks) + len(known),
          known=known, progress=point_step, describe=note)
    rows = sorted((_row(r) for r in store.sorted_points()),
                  key=lambda r: (DEVICES.index(r.device), r.frequency_hz))
    for r in rows:  # a row of an earlier call at a frequency this call did not ask for
        pts = der.setdefault(r.device, ())
        if all(abs(p["frequency_hz"] - r.frequency_hz) > 1e-9 for p in pts):
            der[r.device] = tuple(sorted(
                [*pts, {"frequency_hz": r.frequency_hz, "limit_amplitude_m": r.derailment_m}],
                key=lambda p: p["frequency_hz"]))
    return ContainmentResult(points=tuple(rows), out=out, runs=made[0],
                             read_back=len(known), derailment=der, options=opts)


def _row(r: dict) -> ContainmentRow:
    return ContainmentRow(device=r["device"], frequency_hz=float(r["frequency_hz"]),
                          derailment_m=float(r["derailment_m"]),
                          containment_m=float(r["limit_amplitude_m"]),
                          contained_to_m=float(r.get("contained_to_m", math.nan)),
                          note=r.get("note", ""))
