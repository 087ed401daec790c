"""``derail calibrate``: the cars within the vehicle's spans that give named statements of the
paper, by history matching (derail.studies.calibration.calibrate, docs/calibration.md)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

from derail.errors import DerailError

from ._app import app
from .util import (
    Scheduler,
    StartOver,
    Workers,
    _CurveProgress,
    _echo_json,
    command_errors,
    elapsed,
    use_scheduler,
)

DEFAULT_OUT = Path("results/calibration")
QUICK_OUT = Path("results/calibration-quick")
#: --quick: wave 0, one further wave, every search tolerance x 5
QUICK = {"samples": 8, "waves": 1, "wave_size": 4, "pool": 4000, "tol_scale": 5.0}


@app.command(short_help="Cars within the spans that meet the paper's statements (history "
                        "matching).")
def calibrate(
    vehicle: Annotated[str, typer.Option(help="vehicle name or TOML file; its values' spans "
                                              "(range = [low, high]) are searched")] = (
        "shinkansen"),
    targets: Annotated[str, typer.Option(help="targets file: a name in data/calibration or "
                                              "a path")] = "paper",
    samples: Annotated[int, typer.Option(help="cars of wave 0 (Latin hypercube)")] = 64,
    waves: Annotated[int, typer.Option(help="further waves inside the not-implausible "
                                            "region")] = 3,
    wave_size: Annotated[int, typer.Option(help="cars per further wave")] = 32,
    seed: Annotated[int, typer.Option(help="seed of the design")] = 1,
    workers: Workers = None,
    scheduler: Scheduler = None,
    out: Annotated[Path, typer.Option("-o", "--out", help="output folder")] = DEFAULT_OUT,
    quick: Annotated[bool, typer.Option(help=f"{QUICK['samples']} + {QUICK['wave_size']} "
                                             "cars, tolerances x 5, into "
                                             f"{QUICK_OUT}")] = False,
    overwrite: StartOver = False,
    quiet: Annotated[bool, typer.Option(help="no progress")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print the result as JSON")] = False,
):
    """History matching of the vehicle's values against the targets (default: the paper's
    limit of about 80 mm at 1.5 Hz and the Kobe record's derailment at scale 1): a Latin
    hypercube over the spans, a Gaussian-process emulator per target, waves of cars inside
    the not-implausible region, every car accepted only on its own runs. Writes the study
    (resumable), the cases and region tables, the figure, and the accepted car nearest the
    nominal as a vehicle file labelled inferred."""
    import time as _t

    from derail.studies.calibration import calibrate as cal
    from derail.studies.calibration.calibration_file import write_tables
    from derail.studies.calibration.calibration_runs import CalibrationOptions
    from derail.vehicle.vehicle_file import write_vehicle

    if quick and out == DEFAULT_OUT:
        out = QUICK_OUT
    path = out / "calibration.h5"
    with command_errors(out, lambda: _interrupted(path), quiet=True, lock=path):
        opts = dict(QUICK) if quick else {"samples": samples, "waves": waves,
                                          "wave_size": wave_size}
        co = CalibrationOptions(vehicle=vehicle, targets=targets, seed=seed,
                                    **opts).validated()
        use_scheduler(scheduler)
        out.mkdir(parents=True, exist_ok=True)
        t0 = _t.perf_counter()
        with _CurveProgress(enabled=not (as_json or quiet), label="calibration (cars)") \
                as bar:
            res = cal.calibrate(co, path, workers=workers, scheduler=scheduler,
                                progress=bar.update, fresh=overwrite)
        files = write_tables(res, out) + [_figure(res, out, vehicle)]
        stem = Path(str(vehicle)).stem
        # the cars of an earlier study in OUT are not this one's: none stays beside it
        stale = [out / f"{stem}_fit.toml", *sorted((out / "accepted").glob(f"{stem}_w*.toml"))]
        keep = {out / "accepted" / f"{stem}_w{c.wave}_c{c.index + 1}.toml"
                for c in res.accepted}
        if res.nearest is not None:
            keep.add(out / f"{stem}_fit.toml")
        for f in stale:
            if f not in keep:
                f.unlink(missing_ok=True)
        if res.nearest is not None:
            files.append(write_vehicle(vehicle, res.nearest.values, out / f"{stem}_fit.toml",
                                       f"{stem}_fit", _note(res), _tname(res)))
        if res.accepted:  # every accepted car, for the spread of the predictions
            (out / "accepted").mkdir(exist_ok=True)
            for c in res.accepted:
                name = f"{stem}_w{c.wave}_c{c.index + 1}"
                write_vehicle(vehicle, c.values, out / "accepted" / f"{name}.toml", name,
                              f"accepted car {c.index + 1} of wave {c.wave}, {_targets(res)}",
                              _tname(res))
            files.append(out / "accepted")
        wall = _t.perf_counter() - t0
    if as_json:
        _echo_json(_summary(res, wall))
        return
    _print(res)
    typer.echo("wrote " + ", ".join(str(f) for f in [path, *files])
               + f" ({elapsed(wall, 'study')})")


def _targets(res) -> str:
    what = "; ".join(f"{s.name}: {s.source.split(':')[0]}" for s in res.targets)
    return f"targets {Path(res.options.targets).name} ({what})"


def _tname(res) -> str:
    return Path(res.options.targets).name


def _note(res) -> str:
    return (f"the accepted car nearest the nominal of {len(res.accepted)} accepted of "
            f"{len(res.cases) - 1}, {_targets(res)}")


def _figure(res, out, vehicle) -> Path:
    from derail.plot.calibration_figure import calibration_figure

    return calibration_figure(res, out / "calibration.png",
                              title=f"{vehicle} car: history matching against "
                                    f"{Path(res.options.targets).name}, "
                                    f"{len(res.parameters)} values")


def _summary(res, wall) -> dict:
    def num(v):
        return v if math.isfinite(v) else None

    return {"cases": len(res.cases) - 1, "accepted": len(res.accepted),
            # cars whose runs diverged: kept with their values, no output, in no emulator
            "diverged": [{"wave": c.wave, "index": c.index} for c in res.diverged],
            # the share of the candidate pool still not implausible after each wave
            "nroy_share_after_wave": {f"wave {w}": s for w, s in enumerate(res.nroy_share)},
            "nominal": {k: num(v) for k, v in res.nominal.outputs.items()},
            "nearest": None if res.nearest is None else {
                "wave": res.nearest.wave, "index": res.nearest.index,
                "distance": res.distance,
                "outputs": {k: num(v) for k, v in res.nearest.outputs.items()}},
            "nroy_extent": {k: list(v) for k, v in res.nroy_extent.items()},
            "loo_within_2": {k: float(sum(abs(x) < 2 for x in v) / max(len(v), 1))
                             for k, v in res.loo.items()},
            "runs": res.runs, "wall_s": wall}


def _print(res) -> None:
    nom = ", ".join(f"{k} {v:.4g}" for k, v in res.nominal.outputs.items())
    typer.echo(f"nominal car: {nom}")
    typer.echo(f"{len(res.cases) - 1} cars in {len(res.nroy_share)} waves; not implausible "
               "after each: " + ", ".join(f"{s:.1%}" for s in res.nroy_share))
    for k, v in res.loo.items():
        typer.echo(f"emulator {k}: {sum(abs(x) < 2 for x in v)} of {len(v)} leave-one-out "
                   "errors within 2 sd; follows " + ", ".join(
                       n for n, _ in res.important.get(k, [])[:3]))
    if res.diverged:
        typer.echo(f"{len(res.diverged)} car(s) whose runs diverged: kept with their values in "
                   "calibration_cases.csv, no output, left out of the emulators")
    if res.nearest is None:
        typer.echo("no car met every target on its own runs")
        return
    outs = ", ".join(f"{k} {v:.4g}" for k, v in res.nearest.outputs.items())
    typer.echo(f"{len(res.accepted)} accepted; nearest the nominal: wave "
               f"{res.nearest.wave}, car {res.nearest.index + 1} (distance "
               f"{res.distance:.2f}): {outs}")


def _interrupted(path: Path) -> None:
    from derail.studies.engine.store import read

    try:
        n = len(read(path, "calibration")["points"])  # the nominal car's case too
    except DerailError:
        n = 0
    typer.echo(f"interrupted: {n} finished car(s) are kept in {path} (the nominal car "
               "among them); the runs in flight were dropped; the same command resumes" if n
               else "interrupted before any car finished: nothing written", err=True)
