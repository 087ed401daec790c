"""The stores of the record studies: the record limit (a point per polarity) and the
running-safety diagram (a point per period and polarity), their columns with units, and the
proof of a point read back by its own runs."""

from __future__ import annotations

import dataclasses
import json
import math
import threading

import numpy as np

from derail.io import hdf5_axis, hdf5_column
from derail.kernels import layout as L
from derail.provenance import digest
from derail.studies.engine.points import ScalePoint
from derail.studies.engine.store import Store
from derail.studies.records.record_options import POLARITIES, RecordOptions
from derail.track.excitation import find_record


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
    for name in ("mode", "wheel", "car", "rocking", "time_s"):
        mine, its = p[name], at[name]
        if not (mine == its or (isinstance(mine, float) and math.isnan(mine)
                                and math.isnan(its))):
            return f"{where}: the stored {name} ({mine!r}) is not that of the run at the scale"
    below = max((r.scale for r in p.runs if not r.derailed and r.scale < p.critical_scale),
                default=0.0)
    if not p.critical_scale - below <= o.tol * (1.0 + 1e-6):
        return f"{where}: no safe run within tol below the stored critical scale"
    return None


#: the columns of a critical-scale point beside its scale: (field, units, long_name)
SCALE_POINT_COLUMNS = (
    ("mode", "", "derailment mode at the critical scale (jumping, mounting, overturning; "
                 "empty: none)"),
    ("wheel", "", "the derailing wheel, as the paper counts it (wheelset 1 at the front; "
               "in a train 'car 1, ...' at the front)"),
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
    if ground_pga is not None:
        points = [dataclasses.replace(p, ground_pga_m_s2=ground_pga * p.critical_scale,
                                      deck_pga_m_s2=ground_pga * p.critical_scale)
                  if not math.isfinite(p.ground_pga_m_s2) and math.isfinite(p.critical_scale)
                  else p for p in points]
    for name, units, long_name in SCALE_POINT_COLUMNS:
        if name == "wheel":
            vals = [L.wheel_name(p["wheel"], p.get("car", 0)) for p in points]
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


def _limit_layout(h, points, o: RecordOptions) -> None:
    """The record limit's critical scales and the derailment at them as columns by polarity
    (the points, with their runs, are in the store's JSON)."""
    axis = hdf5_axis(h, "polarity", np.array([p["polarity"] for p in points], np.int8),
                     "1", "sign of the record's lateral component along the track's y")
    hdf5_column(h, "critical_scale", np.array([p["critical_scale"] for p in points]),
                axis, "1", "smallest scale of the record that derails the car")
    scale_point_columns(h, points, axis,
                        ground_pga=_ground_pga(o) if not o.structure_period_s else None)


def limit_store(path, o: RecordOptions):
    """The record limit's store in ``path``: a point per polarity (+ first), each proven by
    its own runs; the file may grow by polarities."""
    return Store(path, "record limit", o.provenance(),
                 key=lambda p: POLARITIES.index(p["polarity"]),
                 options=dataclasses.asdict(o), layout=lambda h, pts: _limit_layout(h, pts, o),
                 record=ScalePoint, verify=lambda p: scale_unproven(p, o))


def diagram_store(path, o: RecordOptions, periods):
    """The safety diagram's store in ``path``: a point per (period, polarity)."""
    prov = {**o.provenance(), "periods": digest(json.dumps([float(t) for t in periods]))}
    return Store(path, "safety diagram", prov, key=lambda p: (p["period_s"], p["polarity"]),
                 options={**dataclasses.asdict(o), "periods": list(periods)},
                 layout=_diagram_layout, record=ScalePoint,
                 verify=lambda p: scale_unproven(p, o))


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
