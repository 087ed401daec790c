"""One car of a calibration (``derail.studies.calibration.calibrate``): the study's options, each
target's output from the car's own runs (a limit by the limit curve's search and proof, a
critical scale by the record limit's) and the check of a case read back."""

from __future__ import annotations

import contextlib
import dataclasses
import math

from derail.errors import InputError
from derail.studies.calibration.calibration_file import CalibrationCase, find_targets, read_targets
from derail.studies.uncertainty.sampling import free, to_unit


@dataclasses.dataclass
class CalibrationOptions:
    """The options of a calibration.

    Parameters
    ----------
    vehicle : str
        The vehicle (name or TOML file) whose spans are searched.
    targets : str
        The targets file (name in data/calibration or a path).
    samples : int
        Cars of wave 0 (a Latin hypercube over the spans).
    waves : int
        Further waves, each of ``wave_size`` cars inside the not-implausible region.
    wave_size : int
        Cars per further wave.
    pool : int
        Points of the cube the not-implausible region is kept on.
    seed : int
        Seed of the design (the same seed and outputs: the same cars).
    tol_scale : float
        Factor on every target's search tolerance (``--quick``: 5).

    Examples
    --------
    >>> from derail import CalibrationOptions
    >>> CalibrationOptions(samples=8, waves=1).validated().wave_size
    32
    """

    vehicle: str = "shinkansen"
    targets: str = "paper"
    samples: int = 64
    waves: int = 3
    wave_size: int = 32
    pool: int = 20000
    seed: int = 1
    tol_scale: float = 1.0

    def validated(self) -> CalibrationOptions:
        """The options checked, as new options naming the targets file by its path (these
        are left as they were); an InputError names the field and what it takes."""
        for name, lo, hi in (("samples", 2, 100_000), ("waves", 0, 100),
                             ("wave_size", 1, 100_000), ("pool", 100, 10_000_000),
                             ("seed", 0, 2**32 - 1)):  # each sizes the study's work or memory
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
                raise InputError(f"`{name}` must be a whole number from {lo} to {hi}, got {v!r}")
        if not (isinstance(self.tol_scale, int | float) and 0 < self.tol_scale <= 20):
            raise InputError(f"`tol_scale` must be in (0, 20], got {self.tol_scale!r}")
        import os

        for name in ("vehicle", "targets"):
            v = getattr(self, name)
            if not isinstance(v, str | os.PathLike):
                raise InputError(f"`{name}` must be a name or a file path, got {v!r}")
        checked = dataclasses.replace(self, targets=str(find_targets(self.targets)))
        read_targets(checked.targets)
        if not free(checked.vehicle_data()):
            raise InputError("the vehicle has no value with a span to search: give values "
                             "range = [low, high] and range_source", path=self.vehicle)
        return checked

    def vehicle_data(self):
        """The vehicle file the calibration varies, loaded."""
        from derail.vehicle.parameters import load_vehicle

        return load_vehicle(self.vehicle)


def case_outputs(co: CalibrationOptions, values: dict, guesses: dict, stop=None,
                 on_run=None) -> tuple:
    """({target: output}, {target: proof}) of the car with ``values``, each from its own
    runs; ``guesses`` {target: the nominal car's output} place the first run only."""
    from derail.studies.engine.runners import DivergedRun

    outs, proofs = {}, {}
    for spec in read_targets(co.targets):
        try:
            y, proof = _evaluate(spec, co, values, guesses.get(spec.name), stop, on_run)
        except DivergedRun as exc:  # an outcome of the study: the car has no output here
            y, proof = math.nan, {"diverged": str(exc)}
        outs[spec.name], proofs[spec.name] = y, proof
    return outs, proofs


def _evaluate(spec, co, values, guess, stop, on_run):
    a = spec.args
    scen = {"vehicle": {"name": co.vehicle, "overrides": dict(values)}}
    report = (lambda r: on_run(spec.name, r)) if on_run is not None else None
    if spec.kind == "stand-in":
        veh = co.vehicle_data()
        names = sorted(a["slopes"])
        u = to_unit(veh, names, values)
        return float(a["intercept"] + sum(a["slopes"][k] * x for k, x in zip(names, u,
                                                                              strict=True))), {}
    if spec.kind == "limit":
        from derail.studies.curves.limit_curve import BracketError, solve_point
        from derail.studies.engine.runners import WaveRunner

        opts = _curve_options(spec, co, scen)
        f = float(a["frequency_hz"])
        try:
            p = solve_point(WaveRunner(opts, stop=stop), f, opts,
                            (lambda r, n: report(r)) if report else None,
                            guess=guess if guess and math.isfinite(guess) else None)
        except BracketError as exc:
            if not exc.safe_at_max:
                raise
            return math.inf, {"censored_runs": [r.to_dict() for r in exc.runs]}
        return float(p.limit_amplitude_m), p.to_dict()
    from derail.studies.engine.runners import RecordRunner
    from derail.studies.records.record_limit import critical_scale

    o = _record_options(spec, co, scen)
    p = critical_scale(RecordRunner(o, stop=stop), int(a["polarity"]), o, report,
                       guess=guess if guess and math.isfinite(guess) else None)
    return float(p.critical_scale), p.to_dict()


def _curve_options(spec, co, scen):
    from derail.studies.curves.curve_options import CurveOptions

    a = spec.args
    with _as_target(spec, co):
        return CurveOptions(frequencies=[float(a["frequency_hz"])], speed_kmh=a["speed_kmh"],
                            tol_m=a["tol_m"] * co.tol_scale, amp_max_m=a["amp_max_m"],
                            check_monotonic=co.tol_scale == 1.0, scenario=scen).validated()


def _record_options(spec, co, scen):
    from derail.studies.records.record_options import RecordOptions

    a = spec.args
    with _as_target(spec, co):
        return RecordOptions(a["record"], a["vertical"], speed_kmh=a["speed_kmh"],
                             duration_s=a["duration_s"], tol=a["tol"] * co.tol_scale,
                             scale_max=a["scale_max"], scenario=scen).validated()


def check_targets(co, specs) -> None:
    """Every target's runs' options checked before any run, on the nominal car: an error
    names the targets file, the target and its keys (not a study's flags)."""
    scen = {"vehicle": {"name": co.vehicle}}
    for spec in specs:
        if spec.kind == "limit":
            _curve_options(spec, co, scen)
        elif spec.kind == "record_scale":
            _record_options(spec, co, scen)


@contextlib.contextmanager
def _as_target(spec, co):
    """An options error said as the targets file's: the target, its keys as the file spells
    them, the tolerances as given there (a quick study scales them by ``tol_scale``)."""
    try:
        yield
    except InputError as exc:
        text = str(exc).replace("`", "")
        scaled = (f" (tolerances as run: the file's x {co.tol_scale:g})"
                  if co.tol_scale != 1.0 else "")
        raise InputError(f"target {spec.name}: {text}{scaled}", path=co.targets) from None


def unproven(c: CalibrationCase, co: CalibrationOptions) -> str | None:
    """What is wrong with a case read back (None: nothing): a target missing, an output its
    proof does not show, a proof its own runs do not prove."""
    from derail.studies.curves.curve_file import unproven as curve_unproven
    from derail.studies.engine.points import CurvePoint, ScalePoint
    from derail.studies.records.record_file import scale_unproven

    where = f"wave {c.wave}, car {c.index}"
    for spec in read_targets(co.targets):
        if spec.name not in c.outputs:
            return f"{where}: no output of {spec.name}"
        y, proof = c.outputs[spec.name], c.proofs.get(spec.name) or {}
        if "diverged" in proof:  # no output, and said so
            if y == y:
                return f"{where}: {spec.name} diverged, yet has an output"
            continue
        scen = {"vehicle": {"name": co.vehicle, "overrides": dict(c.values)}}
        if spec.kind == "limit" and "censored_runs" not in proof:
            p = CurvePoint.from_dict(proof)
            why = curve_unproven(p, _curve_options(spec, co, scen))
            if why or p.limit_amplitude_m != y:
                return f"{where}: {spec.name} {why or 'is not its proof'}"
        elif spec.kind == "record_scale":
            p = ScalePoint.from_dict(proof)
            why = scale_unproven(p, _record_options(spec, co, scen))
            if why or p.critical_scale != y:
                return f"{where}: {spec.name} {why or 'is not its proof'}"
    return None


def _case_task(co_dict, wave, index, values, guesses):
    """One Dask task: one car's outputs on the worker."""
    co = CalibrationOptions(**co_dict)
    outs, proofs = case_outputs(co, values, guesses)
    return [CalibrationCase(wave=wave, index=index, values=values, outputs=outs,
                            proofs=proofs)]


