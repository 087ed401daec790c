"""The record commands: ``record-limit`` (the critical scale of an earthquake record) and
``safety-diagram`` (the critical scale against the period of the deck under the track)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

from derail.errors import DerailError
from derail.io import write_csv

from ._app import app
from .util import (
    ApparentVelocity,
    CarDelay,
    Cars,
    CurveSets,
    Joints,
    Scheduler,
    StartOver,
    TrackScenario,
    TrainName,
    Workers,
    _CurveProgress,
    _echo_json,
    _refuse_overwrite,
    _wheel_short,
    command_errors,
    curve_of_flags,
    passing,
    train_of_flags,
    use_scheduler,
)

RECORD_HELP = ("ground-motion record (lateral): PEER .AT2, K-NET/KiK-net ASCII or CSV, or a "
               "bundled record's name (kobe-ns; `derail records` lists them)")
POLARITY_HELP = "both | + | -: the record's lateral component along +y or -y of the track"


def _polarities(text: str):
    table = {"both": (1, -1), "+": (1,), "-": (-1,), "1": (1,), "-1": (-1,)}
    if text not in table:
        raise DerailError(f"--polarity must be both, + or -, got {text!r}")
    return table[text]


def _label(p) -> str:
    """A point's wheel as the paper counts it ("wheelset 2 right", in a train "car 3,
    wheelset 2 right"), '' for none."""
    from derail.kernels.layout import wheel_name

    return wheel_name(p["wheel"], p.get("car", 0))


def _on_track(curve: dict) -> dict:
    """A study's track table: none for straight track (its store keys as before curves)."""
    return {"track": curve} if curve else {}


def _records(record, vertical) -> str:
    """The records of a study for a title: "kobe-ns + kobe-ud"."""
    return Path(str(record)).stem + (f" + {Path(str(vertical)).stem}" if vertical else "")


@app.command(name="record-limit",
             short_help="Smallest scale of a record that derails the car.")
def record_limit_cmd(
    record: Annotated[Path, typer.Argument(help=RECORD_HELP)],
    vertical: Annotated[Path | None, typer.Option(
        help="vertical record, file or bundled name (kobe-ud), scaled alike")] = None,
    polarity: Annotated[str, typer.Option(help=POLARITY_HELP)] = "both",
    scale_max: Annotated[float, typer.Option(help="largest scale tried (must derail)")] = 4.0,
    tol: Annotated[float, typer.Option(help="tolerance on the scale factor")] = 0.01,
    duration: Annotated[float | None, typer.Option(help="run length [s]; default: 5 s past "
                                                        "the record's 95 % Arias time")] = None,
    speed: Annotated[float, typer.Option("--speed-kmh", help="running speed [km/h]")] = 200.0,
    structure_period: Annotated[float, typer.Option(help="viaduct deck's natural period [s] "
                                                         "(0: track on the ground)")] = 0.0,
    structure_damping: Annotated[float, typer.Option(help="its damping ratio")] = 0.05,
    guard: Annotated[bool, typer.Option(help="with the anti-derailment guard")] = False,
    apparent_velocity: ApparentVelocity = None,
    scenario: TrackScenario = None, set_: CurveSets = None,
    cars: Cars = None,
    train: TrainName = None,
    joints: Joints = True,
    car_delay: CarDelay = None,
    vehicle: Annotated[str, typer.Option(help="vehicle name or TOML file")] = "shinkansen",
    workers: Workers = None,
    out: Annotated[Path, typer.Option("-o", "--out", help="output folder")] = (
        Path("results/record-limit")),
    overwrite: StartOver = False,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON line")] = False,
):
    """The smallest scale of the record that derails the car, per polarity: a derailing run at
    the critical scale, a safe run within --tol below it (the margin search on the --tol
    grid; with car and track mirror-symmetric the other polarity is the first's mirror
    image). Writes HDF5, CSV and the critical run's figure with the vehicle's response."""
    from derail.plot.seismic import record_limit_figure
    from derail.studies.records.record_file import _ground
    from derail.studies.records.record_limit import critical_runs, record_limit
    from derail.studies.records.record_options import RecordOptions

    files = [out / "record_limit.h5", out / "record_limit.csv", out / "record_limit.png"]
    with command_errors(out, lock=files[0]):
        # the tables and figure are drawn again from the whole store (a rerun resumes; a
        # store of other inputs is refused): only a folder where one goes is refused here
        _refuse_overwrite(files[1:], overwrite=True)
        o = RecordOptions(str(record), str(vertical) if vertical else None, speed_kmh=speed,
                          duration_s=duration, scale_max=scale_max, tol=tol,
                          structure_period_s=structure_period,
                          structure_damping=structure_damping, guard=guard,
                          scenario={"vehicle": {"name": vehicle},
                                    **_on_track(curve_of_flags(scenario, set_)),
                                    **passing(apparent_velocity)},
                          train=train_of_flags(cars, train, joints, car_delay=car_delay)
                          ).validated()
        pols = _polarities(polarity)
        res = record_limit(o, pols, files[0], workers=workers, fresh=overwrite)
        pts = res.points
        write_csv(files[1], ["polarity", "critical_scale", "mode", "rocking", "wheel",
                             "time_s", "runs"],
                  ([p["polarity"], f"{p['critical_scale']:.6g}", p["mode"],
                    int(bool(p.get("rocking"))), _label(p), f"{p['time_s']:.4f}",
                    0 if "mirror image" in p["note"] else len(p["runs"])] for p in pts))
        responses = critical_runs(o, pts, workers=workers)  # the vehicle's response
        record_limit_figure(_ground(o), pts, files[2], responses=responses,
                            title=f"{_records(record, vertical)}, {speed:g} km/h, "
                                  f"{Path(vehicle).stem} car: critical run, the derailing "
                                  "wheel's response"
                            + (f" on a deck T = {structure_period:g} s"
                               if structure_period else ""))
    if as_json:
        _echo_json({"polarity": [p["polarity"] for p in pts],
                    "critical_scale": [p["critical_scale"] if math.isfinite(
                        p["critical_scale"]) else None for p in pts],
                    "mode": [p["mode"] for p in pts],
                    "rocking": [bool(p.get("rocking")) for p in pts],
                    "wheel": [_label(p) or None for p in pts],
                    "time_s": [p["time_s"] if p["mode"] else None for p in pts]})
        return
    for p in pts:
        image = "mirror image" in p["note"]
        typer.echo(f"polarity {p['polarity']:+d}: critical scale {p['critical_scale']:.3g} "
                   f"({p['mode'] or p['note']}, wheel "
                   f"{_wheel_short(p['wheel'], p.get('car', 0))}, "
                   f"t = {p['time_s']:.2f} s, "
                   + (f"the mirror image of polarity {-p['polarity']:+d}: car and track are "
                      "mirror-symmetric)" if image else f"{len(p['runs'])} runs)"))
    typer.echo(f"{res.runs} runs" + (f" ({res.read_back} points read back)" if res.read_back
                                     else "") + "; wrote " + ", ".join(str(f) for f in files))


@app.command(name="safety-diagram", short_help="Critical scale against the deck's period.")
def safety_diagram_cmd(
    record: Annotated[Path, typer.Argument(help=RECORD_HELP)],
    periods: Annotated[str, typer.Option(help="structure periods START:STOP:STEP or list "
                                              "[s]")] = "0.1:2.0:0.1",
    damping: Annotated[float, typer.Option(help="the structure's damping ratio")] = 0.05,
    vertical: Annotated[Path | None, typer.Option(
        help="vertical record on the ground, file or bundled name (kobe-ud)")] = None,
    polarity: Annotated[str, typer.Option(help=POLARITY_HELP)] = "both",
    scale_max: Annotated[float, typer.Option(help="largest scale tried")] = 4.0,
    tol: Annotated[float, typer.Option(help="tolerance on the scale factor")] = 0.02,
    duration: Annotated[float | None, typer.Option(help="run length [s]")] = None,
    speed: Annotated[float, typer.Option("--speed-kmh", help="running speed [km/h]")] = 200.0,
    vehicle: Annotated[str, typer.Option(help="vehicle name or TOML file")] = "shinkansen",
    workers: Workers = None,
    scheduler: Scheduler = None,
    overwrite: StartOver = False,
    quiet: Annotated[bool, typer.Option(help="no progress bar")] = False,
    out: Annotated[Path, typer.Option("-o", "--out", help="output folder")] = (
        Path("results/safety-diagram")),
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON line")] = False,
):
    """The running-safety diagram: per structure period and polarity the critical scale of the
    record (saved as each finishes; a rerun resumes), the ground's and deck's PGA there."""
    from derail.plot.seismic import safety_diagram_figure
    from derail.studies.records.record_options import RecordOptions
    from derail.studies.records.safety_diagram import parse_periods, safety_diagram

    with command_errors(out, quiet=quiet, lock=out / "safety_diagram.h5"):
        use_scheduler(scheduler)
        o = RecordOptions(str(record), str(vertical) if vertical else None, speed_kmh=speed,
                          duration_s=duration, scale_max=scale_max, tol=tol,
                          structure_damping=damping,
                          scenario={"vehicle": {"name": vehicle}}).validated()
        ps, pols = parse_periods(periods), _polarities(polarity)
        with _CurveProgress(enabled=not (quiet or as_json),
                            label="periods") as bar:
            pts = safety_diagram(o, ps, out / "safety_diagram.h5", workers=workers,
                                 fresh=overwrite, polarities=pols, scheduler=scheduler,
                                 progress=lambda d, n, note: bar.update(d, n, note))
        write_csv(out / "safety_diagram.csv",
                  ["period_s", "polarity", "critical_scale", "mode", "rocking", "wheel",
                   "time_s", "ground_pga_m_s2", "deck_pga_m_s2"],
                  ([p["period_s"], p["polarity"], f"{p['critical_scale']:.6g}", p["mode"],
                    int(bool(p.get("rocking"))), _label(p), f"{p['time_s']:.4f}",
                    f"{p['ground_pga_m_s2']:.5g}", f"{p['deck_pga_m_s2']:.5g}"] for p in pts))
        safety_diagram_figure(pts, out / "safety_diagram.png",
                              title=f"running-safety diagram: {_records(record, vertical)},"
                                    f" {speed:g} km/h, {Path(vehicle).stem} car, deck damping"
                                    f" {damping:g}")

    def col(pol):
        return [next((p["critical_scale"] if math.isfinite(p["critical_scale"]) else None
                      for p in pts if p["period_s"] == t and p["polarity"] == pol), None)
                for t in ps]

    if as_json:
        _echo_json({"period_s": ps, "critical_scale_plus": col(1),
                    "critical_scale_minus": col(-1)})
        return
    typer.echo(f"{'T [s]':>6} {'scale +':>8} {'scale -':>8}")
    for t, a, b in zip(ps, col(1), col(-1), strict=True):
        typer.echo(f"{t:6.2f} {a if a is not None else math.nan:8.3g} "
                   f"{b if b is not None else math.nan:8.3g}")
    typer.echo(f"wrote {out / 'safety_diagram.h5'}, .csv, .png")
