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
from derail.io import hdf5_axis, hdf5_column, write_csv
from derail.kernels.layout import MARGIN_NAMES
from derail.provenance import code_digest
from derail.run.scenario import scenario_inputs
from derail.studies.curves.curve_options import CurveOptions, base_scenario
from derail.studies.engine import store
from derail.studies.engine.driver import StudyResult
from derail.studies.engine.fields import from_stored
from derail.studies.engine.points import CurvePoint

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
    from derail.run.trainset import train_inputs

    return {"options": opts.key(), **scenario_inputs(base_scenario(opts)),
            **train_inputs(opts.train), "package code": code_digest(),
            "derail version": __version__}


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
    eps = 1e-9 * max(opts.amp_max_m, 1.0)
    lim = p.limit_amplitude_m
    if any(not opts.amp_min_m - eps <= r.amplitude_m <= opts.amp_max_m + eps for r in p.runs):
        return f"{f}: a run outside the bracket"
    derailing = [r.amplitude_m for r in p.runs if r.derailed]
    if p.method == "grid":
        if derailing and abs(min(derailing) - lim) > eps or not derailing and lim == lim:
            return f"{f}: the limit is not the smallest derailing amplitude of its runs"
        return None
    if not any(abs(a - lim) <= eps for a in derailing):
        return f"{f}: no derailing run at the stored limit"
    at = next(r for r in p.runs if r.derailed and abs(r.amplitude_m - lim) <= eps)
    for name in ("mode", "wheel", "car", "rocking") + POINT_FROM_RUN:  # the point is its run's
        mine, its = p[name], at[name]
        if not (mine == its or (isinstance(mine, float) and isinstance(its, float)
                                and math.isnan(mine) and math.isnan(its))):
            return f"{f}: the stored {name} ({mine!r}) is not that of the run at the limit"
    safe = [r.amplitude_m for r in p.runs if not r.derailed and r.amplitude_m < lim - eps]
    below = max(safe, default=0.0 if opts.amp_min_m == 0.0 else math.nan)
    if not lim - below <= opts.tol_m * (1.0 + 1e-6):
        return f"{f}: no safe run within tol below the stored limit"
    return None


LONG_NAMES = {"frequency_hz": "frequency of the shaking",
              "limit_amplitude_m": "limit amplitude (0-peak) of the lateral shaking",
              "time_s": "time of the derailment at the limit",
              "max_q_over_p": "largest Q/P of the run at the limit",
              "max_q_over_p_15ms": "largest Q/P held 15 ms of the run at the limit",
              "max_unloading": "largest unloading of the run at the limit",
              "mode_load": "mean load over the climb (of P_s) at the limit",
              "max_lift_m": "largest wheel lift of the run at the limit",
              "side_lift_m": "largest lift of a whole side of the run at the limit",
              "amplitude_m": "amplitude (0-peak) of the run", "max_y_wr_m": "largest y_wr",
              "wall_s": "wall time of the run"}


def _layout(h, pts) -> None:
    f = hdf5_axis(h, "frequency_hz", np.array([p["frequency_hz"] for p in pts], dtype=float),
                  "Hz", LONG_NAMES["frequency_hz"])
    for k in FIELDS[1:]:
        hdf5_column(h, k, np.array([p[k] for p in pts], dtype=float), f, UNITS[k],
                    LONG_NAMES[k])
    hdf5_column(h, "mode", [p["mode"] or "none" for p in pts], f, "1",
                "derailment mode at the limit (jumping, mounting, overturning; none)")
    hdf5_column(h, "non_monotonic", np.array([p["non_monotonic"] for p in pts], dtype=np.int8),
                f, "1", "a larger amplitude was safe", flag_values=np.array([0, 1], np.int8),
                flag_meanings="monotonic non_monotonic")
    hdf5_column(h, "rocking", np.array([p.get("rocking", False) for p in pts], dtype=np.int8),
                f, "1", "a side rocked off its rails before the derailment",
                flag_values=np.array([0, 1], np.int8), flag_meanings="no rocking")
    runs = [r for p in pts for r in p["runs"]]
    g = h.create_group("runs")
    n = hdf5_axis(g, "run", np.arange(len(runs), dtype=np.int64), "1",
                  "run of the searches, point by point")
    for k in ("frequency_hz", "amplitude_m") + POINT_FROM_RUN + ("max_y_wr_m", "wall_s"):
        hdf5_column(g, k, np.array([r[k] for r in runs], dtype=float), n, UNITS[k],
                    LONG_NAMES[k].replace(" at the limit", "").replace(" of the run", ""))
    for k in RUN_MARGINS:  # NaN for the plane models
        hdf5_column(g, k, np.array([r.get(k, np.nan) for r in runs], dtype=float), n,
                    "1 (of the derailment threshold)",
                    f"largest share of the {k[7:]} threshold the run reached")
    for k, what in (("derailed", "the run derailed"), ("rocking", "the run rocked")):
        hdf5_column(g, k, np.array([r.get(k, False) for r in runs], dtype=np.int8), n, "1",
                    what, flag_values=np.array([0, 1], np.int8), flag_meanings=f"no {k}")
    hdf5_column(g, "mode", [r["mode"] or "none" for r in runs], n, "1", "derailment mode")


@dataclasses.dataclass(frozen=True, eq=False)
class CurveResult(StudyResult):
    """A limit curve: its points sorted by frequency (``CurvePoint``), the options it was
    computed with (``options``), the file (``out``), the runs this call made."""

    options: CurveOptions | None = None


def read_curve(path) -> CurveResult:
    """A curve file read back (for comparison plots and CSV), finished or not.

    Parameters
    ----------
    path : str or Path
        The HDF5 file ``limit_curve`` wrote.

    Returns
    -------
    CurveResult
        Its points sorted by frequency and the options they were computed with.

    Raises
    ------
    InputError
        The file is missing, not a limit-curve file, damaged, or of a version that cannot be
        read.

    Examples
    --------
    >>> from derail import read_curve
    >>> read_curve("no-such-curve.h5")
    Traceback (most recent call last):
    ...
    derail.errors.InputError: no-such-curve.h5: no such limit-curve file
    """
    d = store.read(path, KIND)
    try:
        points = sorted((CurvePoint.from_dict(p) for p in d["points"]),
                        key=lambda p: p.frequency_hz)
        opts = from_stored(CurveOptions, d["options"])
    except (TypeError, ValueError) as exc:
        raise InputError(f"holds points this version cannot read ({exc}); recompute it",
                         path=str(path)) from None
    return CurveResult(points=tuple(points), out=Path(path), read_back=len(points),
                       options=opts)


def to_csv(points, path) -> None:
    """The curve as a table; the wheel as the paper counts it ("wheelset 2 right", in a
    train "car 3, wheelset 2 right")."""
    from derail.kernels.layout import wheel_name

    def wheel(p):
        return wheel_name(p["wheel"], p.get("car", 0))

    write_csv(path, ("frequency_hz", "limit_amplitude_m", "mode", "rocking", "wheel")
              + POINT_FROM_RUN + ("non_monotonic",),
              ([f"{p['frequency_hz']:.6g}", f"{p['limit_amplitude_m']:.6g}", p["mode"],
                int(p.get("rocking", False)), wheel(p)]
               + [f"{p.get(k, float('nan')):.6g}" for k in POINT_FROM_RUN]
               + [int(p["non_monotonic"])] for p in points))
