"""The limit amplitude of the artificial wave at one frequency when one value of the vehicle
file is scaled by each factor: which estimate the answer hangs on (docs/seismic.md).

A case is one (value, factor); the base case (nothing scaled) is found first and seeds every
other case's search (its first bracket only: each limit is proven by its own runs). The study
is kept case by case in its store and resumes (``derail.studies.engine.driver``)."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np

from derail.errors import InputError, finite_number
from derail.io import hdf5_axis, hdf5_column
from derail.studies.curves import curve_file
from derail.studies.curves.curve_options import CurveOptions
from derail.studies.curves.limit_curve import solve_point
from derail.studies.engine.driver import StudyResult, open_study, runs_made, sweep
from derail.studies.engine.executor import Executor
from derail.studies.engine.points import CurvePoint
from derail.studies.engine.runners import WaveRunner
from derail.studies.engine.store import Store

KIND = "sensitivity"
BASE = ("", 1.0)


def base_value(name: str, vehicle: str = "shinkansen") -> float:
    """The value ``name`` (SECTION.KEY) of the vehicle file, or an InputError naming the
    values of that key in other sections."""
    from derail.vehicle.parameters import load_vehicle

    veh = load_vehicle(vehicle)
    if name not in veh.values:
        close = sorted(k for k in veh.values if k.split(".")[-1] == name.split(".")[-1])
        raise InputError(f"the vehicle has no value {name!r}"
                         + (f"; did you mean {', '.join(close)}?" if close else
                            "; names are SECTION.KEY as in data/vehicles/shinkansen.toml"))
    return veh.values[name]


@dataclasses.dataclass(frozen=True, eq=False)
class SensitivityResult(StudyResult):
    """A sensitivity study: its points are the cases' ``CurvePoint`` (base first), with
    ``frequency_hz``, ``base_limit_m`` [m], ``parameters`` {name: {factor: limit [m]}},
    ``base_values`` and ``modes``."""

    frequency_hz: float = math.nan
    base_limit_m: float = math.nan
    parameters: dict = dataclasses.field(default_factory=dict)
    base_values: dict = dataclasses.field(default_factory=dict)
    modes: dict = dataclasses.field(default_factory=dict)
    cases: tuple = ()


def _case_options(frequency, tol_m, case, bases, curve_kw):
    name, fac = case
    sc = {"vehicle": {"overrides": {name: bases[name] * fac}}} if name else {}
    return CurveOptions(frequencies=[frequency], tol_m=tol_m, scenario=sc,
                        **curve_kw).validated()


def sensitivity(frequency_hz: float | None = None, parameters=(), factors=(), *, tol_m=1e-3,
                out=None, workers=None, scheduler=None, progress=None, fresh: bool = False,
                tol=None, frequency=None, **curve_kw) -> SensitivityResult:
    """The limit amplitude at one frequency with each vehicle value scaled by each factor.

    Parameters
    ----------
    frequency_hz : float
        The artificial wave's frequency [Hz] (``frequency``, its name before 0.4, is taken
        with a warning).
    parameters : list of str
        Values of the vehicle file by their dotted names (``lateral_damper.damping``).
    factors : list of float
        Factors (> 0) on each value.
    tol_m : float
        The tolerance of each limit [m].
    out : str or Path, optional
        The study's HDF5 file, rewritten after every case; a rerun resumes from it.
    workers, scheduler, progress, fresh
        As for ``limit_curve``.
    **curve_kw
        Other ``CurveOptions`` (``amp_max_m``, ``speed_kmh``, ...).

    Returns
    -------
    SensitivityResult
        The cases' points and the limits by parameter and factor.

    Raises
    ------
    InputError
        No parameter, a factor that is not positive, a scaled value that is not a valid
        vehicle, ``out`` of other inputs.

    Examples
    --------
    >>> from derail.studies.curves.sensitivity import base_value
    >>> base_value("car_body.mass") > 0
    True
    """
    import warnings

    from derail.vehicle.parameters import load_vehicle

    if tol is not None:
        warnings.warn("sensitivity(tol=...) is deprecated: use tol_m", DeprecationWarning,
                      stacklevel=2)
        tol_m = tol
    if frequency is not None:
        warnings.warn("sensitivity(frequency=...) is deprecated: use frequency_hz",
                      DeprecationWarning, stacklevel=2)
        frequency_hz = frequency
    if not (finite_number(frequency_hz) and frequency_hz > 0):
        raise InputError(f"`frequency_hz` must be a frequency in Hz above 0, got "
                         f"{frequency_hz!r}")
    frequency = float(frequency_hz)
    if not parameters:
        raise InputError("give at least one `parameters` SECTION.KEY")
    if not factors or any(not (f > 0 and math.isfinite(f)) for f in factors):
        raise InputError(f"`factors` must be positive numbers, got {factors}")
    cases = [(p, float(f)) for p in parameters for f in factors]
    bases = {p: base_value(p) for p in parameters}
    for name, fac in cases:  # every case's vehicle is checked before any run
        try:
            load_vehicle("shinkansen", {name: bases[name] * fac})
        except InputError as exc:
            raise InputError(f"{name} x {fac:g} = {bases[name] * fac:g} is not a valid "
                             f"vehicle: {exc}") from None
    base_opts = _case_options(frequency, tol_m, BASE, bases, curve_kw)
    executor = Executor(workers, scheduler)
    every = [BASE] + [c for c in cases if c != BASE]
    store = _store(out, base_opts, every, bases) if out is not None else None
    with open_study(store, fresh) as st:
        read = dict(st.points) if st is not None else {}
        done = dict(read)

        def guess():  # the base limit seeds every other case's first bracket
            return done[BASE].point.limit_amplitude_m if BASE in done else None

        def solve(case, finished, report):
            c = _solve_case(frequency, tol_m, case, bases, curve_kw, guess(), executor.stop)
            finished(c)
            return [c]

        def remote(case):
            return (_case_task, frequency, tol_m, case, bases, curve_kw, guess())

        def describe(c):
            name = f"{c.case[0]} x {c.case[1]:g}" if c.case[0] else "base"
            return f"{name}: {c.point.limit_amplitude_m * 1e3:.1f} mm"

        for todo in ([BASE], every[1:]):  # the base first: it seeds every other case
            done.update(sweep(executor, [c for c in todo if c not in done], solve, remote,
                              store=st, key=lambda c: c.case, total=len(every),
                              progress=progress, describe=describe, known=done,
                              read_back_note=""))
        pts = {c: done[c].point for c in every}
        return _result(frequency, pts, parameters, factors, bases, out,
                       runs_made(pts.values(), [c.point for c in read.values()]), len(read))


def _solve_case(frequency, tol_m, case, bases, curve_kw, guess, stop=None):
    """One case's proven limit, its search's first bracket from ``guess`` (the base limit)."""
    o = _case_options(frequency, tol_m, case, bases, curve_kw)
    return _Case(case, solve_point(WaveRunner(o, stop=stop), frequency, o, guess=guess))


def _case_task(frequency, tol_m, case, bases, curve_kw, guess):
    """One Dask task: one case, returned as the study's one new point."""
    return [_solve_case(frequency, tol_m, case, bases, curve_kw, guess)]


@dataclasses.dataclass(frozen=True)
class _Case:
    """A case of the study as its store keeps it: (parameter, factor) and its point."""

    case: tuple
    point: CurvePoint

    def to_dict(self) -> dict:
        return {"parameter": self.case[0], "factor": self.case[1],
                "point": self.point.to_dict()}

    @classmethod
    def from_dict(cls, d: dict):
        return cls((d["parameter"], float(d["factor"])), CurvePoint.from_dict(d["point"]))


def _result(frequency, pts, parameters, factors, bases, out, runs, read_back):
    return SensitivityResult(
        points=tuple(pts.values()), out=Path(out) if out is not None else None, runs=runs,
        read_back=read_back, frequency_hz=frequency,
        base_limit_m=pts[BASE].limit_amplitude_m,
        parameters={p: {f"{f:g}": pts[(p, float(f))].limit_amplitude_m for f in factors}
                    for p in parameters},
        base_values=bases, cases=tuple(pts),
        modes={f"{c[0] or 'base'}@{c[1]:g}": p.mode for c, p in pts.items()})


def _store(path, base_opts, cases, bases):
    """The study's store: a point per case, proven by its own runs."""

    def verify(c):
        o = dataclasses.replace(base_opts, scenario={})  # the bracket and tol are the same
        return curve_file.unproven(c.point, o)

    prov = {**curve_file.provenance(base_opts), "frequency_hz": base_opts.frequencies[0],
            "cases": json.dumps([list(c) for c in cases]), "base values": json.dumps(bases)}
    return Store(path, KIND, prov, key=lambda c: c.case,
                 options={**dataclasses.asdict(base_opts), "cases": [list(c) for c in cases]},
                 layout=_layout, record=_Case, verify=verify)


def _layout(h, cases) -> None:
    """One row per case: the scaled value, its factor, the limit, the mode, the runs."""
    axis = hdf5_axis(h, "case", np.arange(len(cases), dtype=np.int64), "1",
                     "case: a value of the vehicle file scaled by a factor (the base: none)")
    hdf5_column(h, "parameter", [c.case[0] or "base" for c in cases], axis, "1",
                "the scaled value of the vehicle file (SECTION.KEY)")
    hdf5_column(h, "factor", np.array([c.case[1] for c in cases], dtype=float), axis, "1",
                "the factor on the value")
    hdf5_column(h, "limit_amplitude_m", np.array([c.point.limit_amplitude_m for c in cases],
                                                 dtype=float), axis, "m",
                "limit amplitude (0-peak) of the lateral shaking")
    hdf5_column(h, "mode", [c.point.mode or "none" for c in cases], axis, "1",
                "derailment mode at the limit")
    hdf5_column(h, "runs", np.array([len(c.point.runs) for c in cases], dtype=np.int64), axis,
                "1", "runs of the search")
