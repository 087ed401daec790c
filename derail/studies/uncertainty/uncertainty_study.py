"""How sure is the limit: the derailment-limit curve of a Latin-hypercube sample of the
vehicle's uncertain values (each value's ``range`` in the vehicle file), the band of the
limits per frequency, the fragility curves P(derailment | amplitude) and the parameters'
influence (docs/uncertainty.md). The sampling is ``derail.studies.uncertainty.sampling``,
the band ``derail.studies.uncertainty.band``, the file and tables
``derail.studies.uncertainty.uncertainty_file``.

Every sample's limit at every frequency comes from the curve's own search and is proven by
its own runs (``derail.studies.curves.limit_curve``); the nominal curve (every value at its own)
is computed first, and a sample's search at a frequency starts from the nominal limit there
scaled by the ratio the sample showed at the frequency before (the guess only places the
first runs). A sample is one task: its values and its search are fixed by the inputs and
the seed alone, so any engine and worker count gives the same limits. The study is kept
sample by sample in one store (``derail.studies.engine.store``): a rerun with the same inputs
resumes, Ctrl-C keeps the finished samples only.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

from derail.errors import InputError
from derail.studies.curves import curve_file
from derail.studies.curves.curve_file import unproven as point_unproven
from derail.studies.curves.curve_options import CurveOptions
from derail.studies.curves.limit_curve import BracketError, solve_point, sweep_curve
from derail.studies.engine import store
from derail.studies.engine.driver import StudyResult, open_study, runs_made, sweep, walk_chain
from derail.studies.engine.executor import Executor
from derail.studies.engine.fields import from_stored, options
from derail.studies.engine.points import CurvePoint, SampleCurve
from derail.studies.engine.runners import WaveRunner
from derail.studies.engine.search import margin_parts, relative_slope
from derail.studies.uncertainty.sampling import draw, ranged
from derail.studies.uncertainty.uncertainty_file import (
    KIND,
    NOMINAL,
    layout,
)
from derail.studies.uncertainty.uncertainty_options import UncertaintyOptions, vehicle_of


def sample_options(curve_opts, values: dict):
    """The curve options of one sample: the curve's with the sampled values as overrides."""
    from derail.run.scenario import merge

    sc = dict(curve_opts.scenario or {})
    over = {**(sc.get("vehicle", {}).get("overrides") or {}), **values}
    return dataclasses.replace(curve_opts, scenario=merge(sc, {"vehicle": {"overrides": over}}))


def open_store(path, uo: UncertaintyOptions):
    """The study's store in ``path``: a point per sample (and the nominal curve), each proven
    by its own runs and of the seed's draw."""

    veh = vehicle_of(uo.curve)
    expected = dict(enumerate(draw(veh, uo.samples, uo.seed)))

    def verify(s: SampleCurve):
        return unproven(s, uo, expected)

    prov = {**curve_file.provenance(uo.curve), "samples": uo.samples, "seed": uo.seed}
    return store.Store(path, KIND, prov, key=lambda s: int(s["sample"]),
                       options={**dataclasses.asdict(uo.curve), "samples": uo.samples,
                                "seed": uo.seed},
                       layout=lambda h, pts: layout(h, pts, uo, veh), record=SampleCurve,
                       verify=verify)


def unproven(s: SampleCurve, uo: UncertaintyOptions, expected: dict) -> str | None:
    """What is wrong with a sample read back (None: nothing): values other than its draw,
    a frequency missing, a point its own runs do not prove."""
    if s.sample != NOMINAL and s.values != expected.get(s.sample):
        return f"sample {s.sample}: values other than the seed's draw"
    if sorted(p.frequency_hz for p in s.points) != sorted(uo.curve.frequencies):
        return f"sample {s.sample}: not every frequency"
    for p in s.points:
        if p.method == "censored":
            top = [r for r in p.runs if abs(r.amplitude_m - uo.curve.amp_max_m) < 1e-12]
            if not top or top[0].derailed:
                return f"sample {s.sample}: {p.frequency_hz:g} Hz no safe run at `amp_max_m`"
            continue
        why = point_unproven(p, uo.curve)
        if why:
            return f"sample {s.sample}: {why}"
    return None


def solve_sample(evaluate, opts, nominal: dict, stop=None, on_run=None) -> list:
    """One sample's points, frequency by frequency (sorted; ``engine.walk_chain``): each
    search's first guess is the nominal limit scaled by the ratio of the sample's limit to the
    nominal one at the frequency before. A frequency where amp_max_m does not derail is
    censored (its limit inf)."""

    def solve(f, ratio):
        nom = nominal[f]
        ratio = 1.0 if ratio is None else ratio
        guess = nom.limit_amplitude_m * ratio if math.isfinite(nom.limit_amplitude_m) else None
        slope = relative_slope(nom.runs, margin_parts(opts.criterion))
        cb = (lambda r, n: on_run(f, r, n)) if on_run is not None else None
        try:
            return solve_point(evaluate, f, opts, cb, guess=guess, slope=slope)
        except BracketError as exc:
            if not exc.safe_at_max:
                raise
            return CurvePoint(frequency_hz=f, limit_amplitude_m=math.inf, mode="", wheel=-1,
                              rocking=False, non_monotonic=False, method="censored",
                              runs=exc.runs)

    def next_seed(p, ratio):
        nom = nominal[p.frequency_hz].limit_amplitude_m
        if math.isfinite(p.limit_amplitude_m) and math.isfinite(nom):
            return p.limit_amplitude_m / nom
        return ratio

    return walk_chain(sorted(opts.frequencies), solve, next_seed)


def _sample_task(opts_dict, sample, values, nominal):
    """One Dask task: a sample's curve on the worker (``nominal`` {f: point dict}); returns
    it as the study's one new point."""
    opts = CurveOptions(**opts_dict)
    nom = {float(f): CurvePoint.from_dict(p) for f, p in nominal.items()}
    return [SampleCurve(sample=sample, values=values,
                        points=solve_sample(WaveRunner(opts), opts, nom))]


@dataclasses.dataclass(frozen=True, eq=False)
class UncertaintyResult(StudyResult):
    """An uncertainty study: its points are the samples' curves (``SampleCurve``, sorted by
    sample); ``nominal`` the nominal curve's points, ``parameters`` the sampled values'
    names, ``options`` the study's options."""

    nominal: tuple = ()
    parameters: tuple = ()
    options: UncertaintyOptions | None = None

    @property
    def samples(self) -> list:
        """The samples' curves (the points), as a list."""
        return list(self.points)


def uncertainty(uo: UncertaintyOptions, out=None, *, workers=None, scheduler=None,
                progress=None, fresh: bool = False) -> UncertaintyResult:
    """The band of the derailment limit over the vehicle's uncertain values.

    Parameters
    ----------
    uo : UncertaintyOptions
        The curve every sample runs (``curve``, a CurveOptions), the number of samples and
        the seed of the Latin hypercube.
    out : str or Path, optional
        The study's HDF5 file, rewritten after every finished sample; a rerun with the same
        inputs resumes from it. None: nothing is kept.
    workers, scheduler, progress, fresh
        As for ``limit_curve``; ``progress(curves done, curves, note)``.

    Returns
    -------
    UncertaintyResult
        The samples' curves, the nominal curve, the sampled parameters' names.

    Raises
    ------
    InputError
        Options out of range, a vehicle with no ranged value, ``out`` of other inputs.

    Examples
    --------
    >>> from derail import CurveOptions, UncertaintyOptions
    >>> uo = UncertaintyOptions(CurveOptions(frequencies=[1.5]), samples=8, seed=1)
    >>> uo.samples
    8
    """
    uo = options(uo, UncertaintyOptions, "uo")
    executor = Executor(workers, scheduler)
    with open_study(open_store(out, uo) if out is not None else None, fresh) as st:
        read = dict(st.points) if st is not None else {}
        done = _study(uo, executor, st, progress)
        veh = vehicle_of(uo.curve)
        samples = tuple(done[k] for k in sorted(done) if k != NOMINAL)
        return UncertaintyResult(points=samples, out=Path(out) if out is not None else None,
                                 runs=runs_made([p for s in done.values() for p in s.points],
                                                [p for s in read.values() for p in s.points]),
                                 read_back=len(read), nominal=tuple(done[NOMINAL].points),
                                 parameters=tuple(ranged(veh)), options=uo)


def _study(uo, executor, st, progress) -> dict:
    """The nominal curve, then the samples, each one task, into the store; returns {sample:
    SampleCurve} of the whole study."""
    veh = vehicle_of(uo.curve)
    values = draw(veh, uo.samples, uo.seed)
    done = dict(st.points) if st is not None else {}
    total = uo.samples + 1

    def describe(s):
        lims = ", ".join(_mm(p.limit_amplitude_m) for p in s.points)
        return (f"{'nominal' if s.sample == NOMINAL else f'sample {s.sample + 1}'} done: "
                f"{lims} mm")

    if NOMINAL not in done:
        def nominal_progress(d, n, note):
            if progress is not None:
                progress(0, total, f"nominal curve, {d} of {n} points"
                                   + (f": {note}" if note else ""))

        pts = sweep_curve(uo.curve, executor, None, nominal_progress)
        nom = SampleCurve(sample=NOMINAL, values={k: veh.values[k] for k in ranged(veh)},
                          points=[pts[f] for f in sorted(pts)])
        if st is not None:
            st.add(nom)
        done[NOMINAL] = nom
        note = describe(nom)
    else:
        note = f"{len(done) - 1} of {uo.samples} samples read back"
    nominal = {p.frequency_hz: p for p in done[NOMINAL].points}
    todo = [k for k in range(uo.samples) if k not in done]

    def solve(k, finished, report):
        opts = sample_options(uo.curve, values[k])
        ev = WaveRunner(opts, stop=executor.stop)

        def on_run(f, r, n):
            how = "derails" if r.derailed else "safe"
            report(f"sample {k + 1}: {f:g} Hz, run {n}: {_mm(r.amplitude_m)} mm {how}")

        s = SampleCurve(sample=k, values=values[k],
                        points=solve_sample(ev, opts, nominal, on_run=on_run))
        finished(s)
        return [s]

    def remote(k):
        return (_sample_task, dataclasses.asdict(sample_options(uo.curve, values[k])), k,
                values[k], {f: p.to_dict() for f, p in nominal.items()})

    return sweep(executor, todo, solve, remote, store=st, key=lambda s: int(s.sample),
                 total=total, progress=progress, describe=describe, known=done,
                 read_back_note=note)


def _mm(a: float) -> str:
    return f"{a * 1e3:.0f}" if math.isfinite(a) else "none"


def read_uncertainty(path) -> UncertaintyResult:
    """A study file read back as ``uncertainty`` returns it (the nominal curve, the samples,
    the parameters, the options), or an InputError naming the file."""

    d = store.read(path, KIND)
    try:
        o = dict(d["options"])
        uo = UncertaintyOptions(from_stored(CurveOptions, {k: v for k, v in o.items()
                                                           if k not in ("samples", "seed")}),
                                samples=int(o["samples"]), seed=int(o["seed"]))
        pts = {p["sample"]: SampleCurve.from_dict(p) for p in d["points"]}
    except (TypeError, ValueError, KeyError) as exc:
        raise InputError(f"holds a study this version cannot read ({exc})",
                         path=str(path)) from None
    if NOMINAL not in pts:
        raise InputError("holds no finished curve yet", path=str(path))
    return UncertaintyResult(points=tuple(pts[k] for k in sorted(pts) if k != NOMINAL),
                             out=Path(path), read_back=len(pts),
                             nominal=tuple(pts[NOMINAL].points),
                             parameters=tuple(pts[NOMINAL].values), options=uo)
