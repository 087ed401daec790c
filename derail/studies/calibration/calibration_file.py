"""The calibration's files: the targets file (``read_targets``: data/calibration/*.toml), a
case as the store keeps it (``CalibrationCase``), the store's datasets and the tables, and
the vehicle file of an accepted car is written by ``derail.vehicle.vehicle_file``."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from derail._data import DATA
from derail.errors import InputError, finite_number
from derail.io import read_toml
from derail.studies.calibration.history_matching import Target
from derail.studies.engine.points import PointRecord

KIND = "calibration"
CAL_DIR = DATA / "calibration"
#: the keys each kind of target takes (besides name, kind, source), with their defaults
KINDS = {
    "limit": {"frequency_hz": None, "speed_kmh": 200.0, "value": None, "accept": None,
              "tol_m": 1e-3, "amp_max_m": 1.0},
    "record_scale": {"record": None, "vertical": None, "polarity": -1, "speed_kmh": 200.0,
                     "duration_s": None, "at_most": None, "sigma": None, "tol": 0.01,
                     "scale_max": 4.0},
    # a cheap stand-in with a known answer (tests, docs): intercept + slopes . u, where u are
    # the named values' coordinates on the unit cube of their spans
    "stand-in": {"intercept": None, "slopes": None, "value": None, "accept": None,
                 "at_most": None, "sigma": None},
}
#: the case of the nominal car (every value at its own), run first
NOMINAL = (-1, 0)


@dataclass(frozen=True)
class TargetSpec:
    """A target as the file gives it: what to run (``kind`` and its ``args``), the
    ``target`` (history_matching.Target) and the ``source`` the statement comes from."""

    name: str
    kind: str
    args: dict
    target: Target
    source: str


def find_targets(spec) -> Path:
    """A targets file by name (data/calibration/NAME.toml) or path (``io.named_file``)."""
    from derail.io import named_file

    return named_file(spec, CAL_DIR)


def read_targets(spec) -> list:
    """The targets of a file, checked: errors name the file, the target and the key."""
    path = find_targets(spec)
    where = str(path)
    doc = read_toml(path, "no such targets file (give a name from data/calibration or a path)")
    rows = doc.get("target")
    if not isinstance(rows, list) or not rows:
        raise InputError("needs one [[target]] table or more", path=where)
    out = []
    for n, row in enumerate(rows, 1):
        name = row.get("name") if isinstance(row, dict) else None
        if not isinstance(name, str) or not name.strip():
            raise InputError(f"target {n}: needs a name", path=where)
        out.append(_target(row, name, where))
    names = [t.name for t in out]
    if len(set(names)) < len(names):
        raise InputError(f"target names must differ, got {names}", path=where)
    return out


def _target(row: dict, name: str, where: str) -> TargetSpec:
    kind = row.get("kind")
    if kind not in KINDS:
        raise InputError(f"target {name}: kind must be one of {', '.join(KINDS)}, got "
                         f"{kind!r}", path=where)
    allowed = set(KINDS[kind]) | {"name", "kind", "source"}
    extra = sorted(set(row) - allowed)
    if extra:
        raise InputError(f"target {name}: unknown keys {extra} (a {kind} target takes "
                         f"{', '.join(sorted(allowed))})", path=where)
    src = row.get("source")
    if not isinstance(src, str) or not src.strip():
        raise InputError(f"target {name}: needs a source naming the statement it comes from",
                         path=where)
    args = {k: row.get(k, d) for k, d in KINDS[kind].items()}
    if kind == "stand-in":
        slopes = args["slopes"]
        if not isinstance(slopes, dict) or not slopes:
            raise InputError(f"target {name}: slopes must be a table of vehicle values and "
                             f"numbers ({{ \"car_body.mass\" = 0.01 }}), got {slopes!r}",
                             path=where)
        _number(args["intercept"], f"target {name}: intercept", where)
        for k, v in slopes.items():
            _number(v, f"target {name}: slopes.{k}", where)
    if kind == "record_scale" and args["polarity"] not in (1, -1):  # 2 doubled the record
        raise InputError(f"target {name}: polarity must be 1 or -1 (the record along +y or "
                         f"-y of the track), got {args['polarity']!r}", path=where)
    if kind == "limit" and (isinstance(args["frequency_hz"], bool) or not isinstance(
            args["frequency_hz"], int | float) or not args["frequency_hz"] > 0):
        raise InputError(f"target {name}: a limit target needs frequency_hz, the wave's "
                         f"frequency in Hz, got {args['frequency_hz']!r}", path=where)
    return TargetSpec(name, kind, args, _bounds(args, name, where), src)


def _number(v, what: str, where: str) -> float:
    if not finite_number(v):
        raise InputError(f"{what} must be a finite number, got {v!r}", path=where)
    return float(v)


def _bounds(a: dict, name: str, where: str) -> Target:
    """value + accept = [low, high] (sigma (high - low) / 6), or at_most + sigma: one or
    the other (both would drop one without a word)."""
    both = [k for k in ("value", "accept") if a.get(k) is not None]
    if both and a.get("at_most") is not None:
        raise InputError(f"target {name}: give value and accept, or at_most and sigma, not "
                         f"both ({', '.join(both)} beside at_most)", path=where)
    if a.get("value") is not None:
        z = _number(a["value"], f"target {name}: value", where)
        acc = a.get("accept")
        if not (isinstance(acc, list) and len(acc) == 2):
            raise InputError(f"target {name}: accept must be [low, high] around the value, "
                             f"got {acc!r}", path=where)
        lo, hi = (_number(v, f"target {name}: accept", where) for v in acc)
        if not lo < z < hi:
            raise InputError(f"target {name}: accept [{lo:g}, {hi:g}] must hold the value "
                             f"{z:g}", path=where)
        return Target(name, z, lo, hi, (hi - lo) / 6.0)
    if a.get("at_most") is not None:
        hi = _number(a["at_most"], f"target {name}: at_most", where)
        sd = _number(a.get("sigma"), f"target {name}: sigma", where)
        if sd <= 0:
            raise InputError(f"target {name}: sigma must be > 0, got {sd:g}", path=where)
        return Target(name, hi, -math.inf, hi, sd)
    raise InputError(f"target {name}: give value and accept = [low, high], or at_most and "
                     "sigma", path=where)


@dataclass(frozen=True)
class CalibrationCase(PointRecord):
    """One car of a calibration (``wave`` -1: the nominal car): its values (SI, the vehicle
    file's names), each target's output from its own direct runs (inf: no derailment up to
    the largest amplitude or scale tried) and the point that proves it (its runs)."""

    wave: int
    index: int
    values: dict
    outputs: dict = field(default_factory=dict)
    proofs: dict = field(default_factory=dict)

    @property
    def key(self) -> tuple:
        """The case's place in its study: (wave, index)."""
        return (self.wave, self.index)


def accepted(case: CalibrationCase, specs) -> bool:
    """Every target met by the case's own runs."""
    return all(s.target.accepts(case.outputs[s.name]) for s in specs)


def layout(h, cases, names, specs=()) -> None:
    """The store's datasets: the cases' values and outputs over the dimension ``case``, each
    with its unit and what it is (xarray opens the group on named dimensions)."""
    from derail.io import hdf5_axis, hdf5_column
    from derail.vehicle.parameters import unit_of

    if not cases:
        return
    g = h.create_group("cases")
    axis = hdf5_axis(g, "case", np.arange(len(cases), dtype=np.int64), "1",
                     "case of the calibration (the nominal car, then the design's cars)")
    hdf5_column(g, "wave", np.array([c.wave for c in cases], np.int32), axis, "1",
                "wave of the design (-1: the nominal car)")
    hdf5_column(g, "index", np.array([c.index for c in cases], np.int32), axis, "1",
                "the car's index within its wave")
    for k in names:
        hdf5_column(g, k, np.array([c.values[k] for c in cases], float), axis, unit_of(k),
                    f"the car's {k}")
    kinds = {s.name: s.kind for s in specs}
    for t in cases[0].outputs:
        hdf5_column(g, "output_" + t, np.array([c.outputs.get(t, math.nan) for c in cases],
                                               float), axis, target_unit(kinds.get(t, "")),
                    f"the car's {t} (its own runs)")


def target_unit(kind: str) -> str:
    """The unit of a target's output as the files keep it."""
    return {"limit": "m", "record_scale": "1"}.get(kind, "1")


def write_tables(res, out: Path) -> list:
    """calibration_cases.csv (a row per case) and calibration_region.csv (a row per value:
    span, the not-implausible region's extent, the accepted cars' extent, the nearest)."""
    from derail.io import write_csv

    names = list(res.parameters)
    tnames = [s.name for s in res.targets]
    files = [out / "calibration_cases.csv", out / "calibration_region.csv"]
    from derail.vehicle.parameters import unit_of

    kinds = {s.name: s.kind for s in res.targets}
    write_csv(files[0], ["wave", "index", *(f"{t} [{target_unit(kinds[t])}]" for t in tnames),
                         "accepted", *(f"{k} [{unit_of(k)}]" for k in names)],
              ([c.wave, c.index, *(f"{c.outputs[t]:.6g}" for t in tnames),
                int(c in res.accepted), *(f"{c.values[k]:.6g}" for k in names)]
               for c in res.cases))
    near = res.nearest.values if res.nearest is not None else {}
    write_csv(files[1], ["value", "nominal", "low", "high", "nroy_low", "nroy_high",
                         "accepted_low", "accepted_high", "nearest"],
              ([k, f"{res.nominal.values[k]:.6g}", *(f"{v:.6g}" for v in res.span[k]),
                *(f"{v:.6g}" for v in res.nroy_extent.get(k, (math.nan, math.nan))),
                *(f"{v:.6g}" for v in res.accepted_extent.get(k, (math.nan, math.nan))),
                f"{near.get(k, math.nan):.6g}"] for k in names))
    return files
