"""The limit-curve file: the ``Store`` of a curve (its points by frequency, each with its
runs) laid out as datasets with units, what its numbers depend on (``provenance``), its
reader and its CSV table."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from derail import __version__
from derail.errors import InputError
from derail.kernels.layout import MARGIN_NAMES
from derail.provenance import code_digest
from derail.run.scenario import scenario_inputs
from derail.studies import store
from derail.studies.options import base_scenario
from derail.studies.records import CurvePoint

KIND = "limit curve"
#: each run's safety margins (kernels.layout.MARGIN_NAMES): the largest share of each
#: derailment threshold it reached, above 1 for the one it derailed on
RUN_MARGINS = tuple("margin_" + k for k in MARGIN_NAMES)
#: what a point keeps of the derailing run at its limit
POINT_FROM_RUN = ("time_s", "max_q_over_p", "max_q_over_p_15ms", "max_unloading", "mode_load",
                  "max_lift_m", "side_lift_m")
FIELDS = ("frequency_hz", "limit_amplitude_m") + POINT_FROM_RUN
UNITS = {"frequency_hz": "Hz", "limit_amplitude_m": "m", "time_s": "s", "max_q_over_p": "1",
         "max_q_over_p_15ms": "1", "max_unloading": "1", "mode_load": "1 (of P_s)",
         "max_lift_m": "m", "amplitude_m": "m", "max_y_wr_m": "m", "wall_s": "s",
         "side_lift_m": "m (the higher side's lowest wheel)"}


def provenance(opts) -> dict:
    """What the curve's numbers depend on, each by a digest: the options, the contents of the
    vehicle, profile, material and any other named file, the package's code and version."""
    return {"options": opts.key(), **scenario_inputs(base_scenario(opts)),
            "package code": code_digest(), "derail version": __version__}


def open_store(path, opts) -> store.Store:
    """The store of the curve of ``opts`` in ``path`` (a curve may grow by frequencies)."""
    return store.Store(path, KIND, provenance(opts), key=lambda p: float(p["frequency_hz"]),
                       options=dataclasses.asdict(opts), grows=("frequencies",),
                       layout=_layout, record=CurvePoint,
                       verify=lambda p: unproven(p, opts))


def unproven(p: CurvePoint, opts) -> str | None:
    """What is wrong with a stored point, judged by its own runs (None: nothing): every run
    inside the bracket; at the limit a derailing run, and below it a safe run within ``tol``
    (or the bracket's safe end, 0); a grid point's limit its smallest derailing amplitude."""
    f = f"{p.frequency_hz:g} Hz"
    eps = 1e-9 * max(opts.amp_max, 1.0)
    lim = p.limit_amplitude_m
    if any(not opts.amp_min - eps <= r.amplitude_m <= opts.amp_max + eps for r in p.runs):
        return f"{f}: a run outside the bracket"
    derailing = [r.amplitude_m for r in p.runs if r.derailed]
    if p.method == "grid":
        if derailing and abs(min(derailing) - lim) > eps or not derailing and lim == lim:
            return f"{f}: the limit is not the smallest derailing amplitude of its runs"
        return None
    if not any(abs(a - lim) <= eps for a in derailing):
        return f"{f}: no derailing run at the stored limit"
    safe = [r.amplitude_m for r in p.runs if not r.derailed and r.amplitude_m < lim - eps]
    below = max(safe, default=0.0 if opts.amp_min == 0.0 else math.nan)
    if not lim - below <= opts.tol * (1.0 + 1e-6):
        return f"{f}: no safe run within tol below the stored limit"
    return None


def _layout(h, pts) -> None:
    for k in FIELDS:
        d = h.create_dataset(k, data=np.array([p[k] for p in pts], dtype=float))
        d.attrs["units"] = UNITS[k]
    h.create_dataset("mode", data=np.array([p["mode"] for p in pts], dtype="S16"))
    h.create_dataset("non_monotonic", data=np.array([p["non_monotonic"] for p in pts],
                                                    dtype=bool))
    h.create_dataset("rocking", data=np.array([p.get("rocking", False) for p in pts],
                                              dtype=bool))
    runs = [r for p in pts for r in p["runs"]]
    g = h.create_group("runs")
    for k in ("frequency_hz", "amplitude_m") + POINT_FROM_RUN + ("max_y_wr_m", "wall_s"):
        d = g.create_dataset(k, data=np.array([r[k] for r in runs], dtype=float))
        d.attrs["units"] = UNITS[k]
    for k in RUN_MARGINS:  # NaN for the plane models
        d = g.create_dataset(k, data=np.array([r.get(k, np.nan) for r in runs], dtype=float))
        d.attrs["units"] = "1 (of the derailment threshold)"
    for k in ("derailed", "rocking"):
        g.create_dataset(k, data=np.array([r.get(k, False) for r in runs], dtype=bool))
    g.create_dataset("mode", data=np.array([r["mode"] for r in runs], dtype="S16"))


def read_curve(path) -> dict:
    """Points and options of a curve file (for comparison plots and CSV)."""
    d = store.read(path, KIND)
    try:
        points = [CurvePoint.from_dict(p) for p in d["points"]]
    except (TypeError, ValueError) as exc:
        raise InputError(f"holds points this version cannot read ({exc}); recompute it",
                         path=str(path)) from None
    return {"points": points, "options": d["options"]}


def to_csv(points, path) -> None:
    """The curve as a table; the wheel as the paper counts it ("wheelset 2 right")."""
    from derail.run.result import WHEEL_LABELS

    cols = ("frequency_hz", "limit_amplitude_m", "mode", "rocking", "wheel") + (
        POINT_FROM_RUN + ("non_monotonic",))
    lines = [",".join(cols)]
    for p in points:
        w = int(p["wheel"])
        row = [f"{p['frequency_hz']:.6g}", f"{p['limit_amplitude_m']:.6g}", p["mode"],
               str(int(p.get("rocking", False))),
               WHEEL_LABELS[w] if 0 <= w < len(WHEEL_LABELS) else ""]
        row += [f"{p.get(k, float('nan')):.6g}" for k in POINT_FROM_RUN]
        row.append(str(int(p["non_monotonic"])))
        lines.append(",".join(row))
    Path(path).write_text("\n".join(lines) + "\n")
