"""Calibration by history matching (docs/calibration.md): which cars within the spans of the
vehicle file's values give named statements of the paper (``data/calibration/paper.toml``),
found in waves of direct runs steered by emulators
(``derail.studies.calibration.history_matching``).

Wave 0 is a Latin hypercube over the spans (the band's own, ``sampling``); each further wave
is a space-filling subset of the not-implausible region left by the emulators fitted to every
run so far. A car is accepted only on its own runs: each target's output comes from the
limit curve's search and proof (a limit) or the record limit's (a critical scale). The study
is one store, case by case (``derail.studies.engine.store``): a rerun with the same inputs resumes,
another's file is refused, Ctrl-C keeps the finished cases only. A wave's cars depend on the
inputs, the seed and the earlier waves' outputs alone, so any engine and worker count gives
the same cases and the same accepted set.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from derail.errors import InputError
from derail.studies.calibration.calibration_file import (
    KIND,
    NOMINAL,
    CalibrationCase,
    accepted,
    layout,
    read_targets,
)
from derail.studies.calibration.calibration_runs import (
    CalibrationOptions,
    _case_task,
    case_outputs,
    check_targets,
    unproven,
)
from derail.studies.calibration.history_matching import maximin, refocus
from derail.studies.engine import store
from derail.studies.engine.driver import StudyResult, open_study, sweep
from derail.studies.engine.executor import Executor
from derail.studies.engine.fields import options
from derail.studies.uncertainty.sampling import free, from_unit, hypercube, to_unit


# ------------------------------------------------------------------------ the study
@dataclasses.dataclass(frozen=True, eq=False)
class CalibrationResult(StudyResult):
    """A calibration: its points are the cases (``CalibrationCase``, nominal first, by wave
    and index); ``accepted`` those whose own runs meet every target, ``nearest`` the accepted
    car nearest the nominal one (normalised distance on the unit cube of the spans),
    ``nroy_extent`` / ``accepted_extent`` {value: (low, high)}, ``span`` {value: (low, high)},
    ``nroy_share`` the share of the cube left not implausible after each wave, ``loo``
    {target: standardised leave-one-out errors of the last emulator}, ``important`` {target:
    [(value, fitted length)]} (the values each output follows most); ``region`` the pool's
    not-implausible points on the unit cube over ``parameters`` (rows)."""

    targets: tuple = ()
    parameters: tuple = ()
    #: the cars whose runs diverged: kept with their values, no output, in no emulator
    diverged: tuple = ()
    nominal: CalibrationCase | None = None
    accepted: tuple = ()
    nearest: CalibrationCase | None = None
    distance: float = math.nan
    span: dict = dataclasses.field(default_factory=dict)
    nroy_extent: dict = dataclasses.field(default_factory=dict)
    accepted_extent: dict = dataclasses.field(default_factory=dict)
    nroy_share: tuple = ()
    region: np.ndarray | None = None
    loo: dict = dataclasses.field(default_factory=dict)
    important: dict = dataclasses.field(default_factory=dict)
    options: CalibrationOptions | None = None

    @property
    def cases(self) -> list:
        """Every case, the nominal car first, by wave and index."""
        return list(self.points)


def open_store(path, co: CalibrationOptions):
    """The study's store in ``path``: a case per car, each proven by its own runs."""
    import json

    from derail.provenance import code_digest, digest, file_digest
    from derail.run.scenario import scenario_inputs

    names = free(co.vehicle_data())
    specs = read_targets(co.targets)
    prov = {"options": digest(json.dumps(dataclasses.asdict(co), sort_keys=True)),
            "targets file": file_digest(co.targets), "package code": code_digest(),
            **scenario_inputs({"vehicle": {"name": co.vehicle}})}
    return store.Store(path, KIND, prov, key=lambda c: (int(c["wave"]), int(c["index"])),
                       options=dataclasses.asdict(co), record=CalibrationCase,
                       layout=lambda h, pts: layout(h, pts, names, specs),
                       verify=lambda c: unproven(c, co))


def calibrate(co: CalibrationOptions, out=None, *, workers=None, scheduler=None,
              progress=None, fresh: bool = False) -> CalibrationResult:
    """The cars within the vehicle's spans that meet the targets, by history matching.

    Parameters
    ----------
    co : CalibrationOptions
        The vehicle, the targets file, the design (samples, waves, wave size, pool, seed).
    out : str or Path, optional
        The study's HDF5 file, rewritten after every finished car; a rerun with the same
        inputs resumes from it. None: nothing is kept.
    workers, scheduler, progress, fresh
        As for ``limit_curve``; ``progress(cars done, cars, note)``.

    Returns
    -------
    CalibrationResult
        Every case, the accepted ones, the nearest accepted car, the region's extent.

    Raises
    ------
    InputError
        Options or a targets file out of range, ``out`` of other inputs.

    Examples
    --------
    >>> from derail import CalibrationOptions
    >>> co = CalibrationOptions(targets="paper", samples=64, waves=3).validated()
    >>> co.samples, co.wave_size
    (64, 32)
    """
    co = options(co, CalibrationOptions, "co")
    executor = Executor(workers, scheduler)
    veh, specs = co.vehicle_data(), read_targets(co.targets)
    names = free(veh)
    for spec in specs:  # a stand-in's slope on a value the study does not vary
        bad = [k for k in (spec.args.get("slopes") or {}) if k not in names]
        if spec.kind == "stand-in" and bad:
            raise InputError(f"target {spec.name}: slopes on {', '.join(bad)}, which the "
                             f"calibration does not vary (misspelt, or a value without a span "
                             f"in {veh.path})", path=co.targets)
    check_targets(co, specs)
    total = 1 + co.samples + co.waves * co.wave_size
    with open_study(open_store(out, co) if out is not None else None, fresh) as st:
        done = dict(st.points) if st is not None else {}
        read = set(done)
        nominal_vals = from_unit(veh, [], [])
        # the cars read back are said once, by the first sweep
        note = f"{len(read)} of {total} cars read back" if read else ""
        _run(co, executor, st, done, [(NOMINAL, nominal_vals)], {}, total, progress, note)
        if diverged(done[NOMINAL]):
            raise InputError(f"the nominal car's runs diverged ({diverged(done[NOMINAL])}): "
                             "a calibration needs its own car to run", path=co.targets)
        guesses = {s.name: done[NOMINAL].outputs[s.name] for s in specs}
        pool = hypercube(len(names), co.pool, co.seed + 1)
        nroy, shares, wave = np.ones(len(pool), bool), [], None
        design = hypercube(len(names), co.samples, co.seed)
        for w in range(co.waves + 1):
            cars = [((w, i), from_unit(veh, names, row)) for i, row in enumerate(design)]
            _run(co, executor, st, done, cars, guesses, total, progress, "")
            cases = [done[k] for k in sorted(done)  # what wave w knew, of the cars that ran
                     if k[0] <= w and not diverged(done[k])]
            x = np.array([to_unit(veh, names, c.values) for c in cases])
            ys = {s.name: _finite(np.array([c.outputs[s.name] for c in cases]), spec=s)
                  for s in specs}
            wave = refocus(x, ys, [s.target for s in specs], pool, nroy, co.seed + w)
            nroy = wave.nroy
            shares.append(float(nroy.mean()))
            if w == co.waves or not nroy.any():
                break
            left = pool[nroy]
            design = left[maximin(left, co.wave_size, co.seed + w)]
        return _result(co, veh, specs, names, done, read, pool[nroy], shares, wave, out)


def diverged(case) -> str:
    """Why a car's runs diverged ('' when none did): such a car is kept with its values and
    no output, meets no target, and is left out of the emulators (the rule of the study)."""
    return "; ".join(p["diverged"] for p in case.proofs.values() if "diverged" in p)


def _finite(y, spec):
    """Outputs for the emulator: no derailment up to the largest amplitude or scale tried
    (inf) counts as that largest one (a lower bound; the car meets no target there)."""
    top = spec.args.get("amp_max_m") or spec.args.get("scale_max") or np.nanmax(
        y[np.isfinite(y)], initial=1.0)
    return np.where(np.isfinite(y), y, top)


def _run(co, executor, st, done, cars, guesses, total, progress, note) -> None:
    """The cars not yet done, each one task, into the store and ``done``; a car read back
    must be the one the design asks for. ``note``: the progress line the sweep starts with."""
    for key, vals in cars:
        if key in done and done[key].values != vals:
            raise InputError(f"holds wave {key[0]}, car {key[1]} with other values than the "
                             "design gives now (written by another machine or version?); "
                             "rerun with `fresh=True`", path=str(st.path) if st else None)
    todo = [(k, v) for k, v in cars if k not in done]

    def solve(task, finished, report):
        (w, i), vals = task

        def on_run(name, r):
            report(f"wave {w}, car {i + 1}: {name} run {_run_note(r)}")

        outs, proofs = case_outputs(co, vals, guesses, stop=executor.stop, on_run=on_run)
        c = CalibrationCase(wave=w, index=i, values=vals, outputs=outs, proofs=proofs)
        finished(c)
        return [c]

    def remote(task):
        (w, i), vals = task
        return (_case_task, dataclasses.asdict(co), w, i, vals, guesses)

    def describe(c):
        outs = ", ".join(f"{k} {v:.4g}" for k, v in c.outputs.items())
        who = "nominal car" if c.wave < 0 else f"wave {c.wave}, car {c.index + 1}"
        return f"{who}: {outs}"

    done.update(sweep(executor, todo, solve, remote, store=st, key=lambda c: c.key,
                      total=total, progress=progress, describe=describe, known=done,
                      read_back_note=note))


def _run_note(r) -> str:
    at = r.get("amplitude_m")
    what = f"{at * 1e3:.0f} mm" if at is not None else f"scale {r.get('scale'):.3g}"
    return f"{what} {'derails' if r.get('derailed') else 'safe'}"


def _result(co, veh, specs, names, done, read, left, shares, wave, out):
    cases = tuple(done[k] for k in sorted(done))
    ok = tuple(c for c in cases if accepted(c, specs))
    u0 = to_unit(veh, names, done[NOMINAL].values)
    dist = {c.key: float(np.linalg.norm(to_unit(veh, names, c.values) - u0)) for c in ok}
    near = min(ok, key=lambda c: dist[c.key]) if ok else None

    def extent(vals):
        if not vals:
            return {}
        return {k: (min(v[k] for v in vals), max(v[k] for v in vals)) for k in names}

    return CalibrationResult(
        points=cases, out=Path(out) if out is not None else None,
        runs=sum(len(p.get("runs", ())) for c in cases if c.key not in read
                 for p in c.proofs.values()),
        read_back=len(read), targets=tuple(specs), parameters=tuple(names),
        nominal=done[NOMINAL], accepted=ok, nearest=near,
        distance=dist[near.key] if near is not None else math.nan,
        span={k: tuple(veh.ranges[k]) for k in names},
        nroy_extent=extent([from_unit(veh, names, r) for r in left]),
        accepted_extent=extent([c.values for c in ok]),
        nroy_share=tuple(shares), region=left,
        diverged=tuple(c for c in cases if diverged(c)),
        loo={k: [float(x) for x in v] for k, v in (wave.loo.items() if wave else ())},
        important={k: e.important(names) for k, e in (wave.emulators.items() if wave else ())},
        options=co)
