"""The ``limit-curve`` command: the derailment-limit curve against the artificial wave's
frequency (Fig. 14), its table, file and figure, and curves of other files beside it."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Annotated

import typer

from derail.errors import DerailError

from ._app import app
from .util import (
    CREEP_HELP,
    ApparentVelocity,
    CarDelay,
    CarPhase,
    Cars,
    CurveSets,
    Joints,
    Scheduler,
    StartOver,
    TrackScenario,
    TrainName,
    Workers,
    _amplitudes,
    _curve_label,
    _curve_table,
    _CurveProgress,
    _echo_json,
    _interrupted_curve,
    command_errors,
    curve_of_flags,
    elapsed,
    note_first_compile,
    passing,
    quick_alone,
    train_of_flags,
    use_scheduler,
)

DEFAULT_CURVE_OUT = Path("results/limit-curve")
QUICK_CURVE_OUT = Path("results/limit-curve-quick")


@app.command(name="limit-curve", short_help="Derailment-limit curve against frequency (Fig. 14).")
def limit_curve_cmd(
    ctx: typer.Context,
    frequencies: Annotated[str, typer.Option(help="START:STOP:STEP or a comma list [Hz]")] = (
        "0.5:3.0:0.25"),
    amp_min: Annotated[float, typer.Option(help="safe end of the bracket [m]")] = 0.0,
    amp_max: Annotated[float, typer.Option(help="derailing end of the bracket [m]")] = 1.0,
    tol: Annotated[float, typer.Option(help="bisection tolerance [m]")] = 1e-3,
    wave: Annotated[str, typer.Option(help="artificial | sine")] = "artificial",
    speed: Annotated[float, typer.Option("--speed-kmh", help="running speed [km/h] (the unit "
                                         "is in the name: railway practice)")] = 200.0,
    guard: Annotated[bool, typer.Option(help="anti-derailment guard (paper's values)")] = False,
    vertical_ratio: Annotated[float, typer.Option(help="vertical shaking as a share of the "
                                                      "lateral amplitude")] = 0.0,
    apparent_velocity: ApparentVelocity = None,
    scenario: TrackScenario = None, set_: CurveSets = None,
    cars: Cars = None, train: TrainName = None, joints: Joints = True,
    car_phase: CarPhase = None, car_delay: CarDelay = None,
    vehicle: Annotated[str, typer.Option(help="vehicle name or TOML file")] = "shinkansen",
    wheel: Annotated[str, typer.Option(help="wheel profile")] = "shinkansen",
    rail: Annotated[str, typer.Option(help="rail profile")] = "jis60",
    model: Annotated[str, typer.Option(help="39dof (direct), 9dof or 3dof (plane models, "
                                            "indirect criteria)")] = "39dof",
    creep_method: Annotated[str, typer.Option(help=CREEP_HELP)] = "fastsim",
    criterion: Annotated[str, typer.Option(
        help="direct (flange tip over the crown, or overturning) | lift (also a wheel lifted "
             "above the flange height: the 9DOF model's criterion)")] = "direct",
    qp_limit: Annotated[float | None, typer.Option(help="plane models: Q/P alone above this "
                                                        "derails (the paper's 3DOF: 2)")] = None,
    grid: Annotated[str | None, typer.Option(help="coarse grid mode: amplitudes [m], comma "
                                                  "list (no bisection)")] = None,
    search: Annotated[str, typer.Option(help="margin (bracket, steered by the safe runs' "
                                             "margins) | bracket (from the neighbouring "
                                             "limit, on the --tol grid) | bisection")] = "margin",
    chain: Annotated[int, typer.Option(help="neighbouring frequencies per chain of the margin "
                                            "and bracket searches (1: each alone)")] = 3,
    scan_step: Annotated[float, typer.Option(
        help="check below each limit of the margin and bracket searches on the grid of this "
             "step [m] while the safe runs come near a climb threshold (0: no check)")] = 0.005,
    scan_margin: Annotated[float, typer.Option(
        help="the check goes on down while a safe run's climb margin is at least this")] = 0.5,
    workers: Workers = None, scheduler: Scheduler = None,
    out: Annotated[Path, typer.Option("-o", "--out", help="output folder")] = (
        DEFAULT_CURVE_OUT),
    compare: Annotated[list[Path] | None, typer.Option(
        metavar="FILE", help="another limit_curve.h5 to draw beside (repeatable)")] = None,
    quick: Annotated[bool, typer.Option(help="coarse curve: 1.0, 1.5, 2.0 Hz to 10 mm, into "
                                             f"{QUICK_CURVE_OUT} by default")] = False,
    overwrite: StartOver = False,
    quiet: Annotated[bool, typer.Option(help="no progress bar")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print the curve as JSON")] = False,
):
    """Derailment-limit curve: per frequency the smallest derailing amplitude (Figure 14)."""
    import time as _t

    from derail.studies.curves import limit_curve as lc
    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.engine import fields

    if quick and out == DEFAULT_CURVE_OUT:
        out = QUICK_CURVE_OUT  # a first look never replaces the full curve
    path = out / "limit_curve.h5"
    with command_errors(out, lambda: _interrupted_curve(path), quiet=True, lock=path):
        quick_alone(ctx, quick, "frequencies", "tol")
        freqs = fields.parse_frequencies("1.0,1.5,2.0" if quick else frequencies)
        opts = CurveOptions(
            frequencies=freqs, amp_min_m=amp_min, amp_max_m=amp_max,
            train=train_of_flags(cars, train, joints, car_phase, car_delay),
            tol_m=1e-2 if quick else tol, wave=wave, speed_kmh=speed, guard=guard,
            vertical_ratio=vertical_ratio, model=model, creep_method=creep_method,
            criterion=criterion, grid_amplitudes=_amplitudes(grid),
            check_monotonic=not quick, search=search, chain=chain, qp_limit=qp_limit,
            scan_step_m=scan_step, scan_margin=scan_margin,
            scenario={"vehicle": {"name": vehicle},
                      "track": {"wheel": wheel, "rail": rail, **curve_of_flags(scenario, set_)},
                      **passing(apparent_velocity)})
        # every input is checked before any output, progress bar or run
        opts = opts.validated()
        if workers is not None and workers < 1:
            raise DerailError(f"--workers must be 1 or more, got {workers}")
        use_scheduler(scheduler)
        others = _compared(compare)
        out.mkdir(parents=True, exist_ok=True)
        note_first_compile(quiet)
        t0 = _t.perf_counter()
        with _CurveProgress(enabled=not (as_json or quiet)) as bar:
            points = lc.limit_curve(opts, path, workers=workers, scheduler=scheduler,
                                    progress=bar.update, fresh=overwrite)
        whole, fig = _curve_files(points, path, others,
                                  _curve_title(vehicle, wheel, rail, wave, speed, opts))
        wall = _t.perf_counter() - t0
    if as_json:
        _echo_json({**{k: [p[k] for p in points] for k in ("frequency_hz", "limit_amplitude_m",
                                                            "mode", "rocking")},
                    "wheel": [p.wheel_name or None for p in points]})
        return
    _curve_table(points)
    more = (f" (all {len(whole)} points of the file: {len(whole) - len(points)} from earlier "
            "runs of the same inputs)" if len(whole) > len(points) else "")
    typer.echo(f"wrote {path}, {out / 'limit_curve.csv'}, {fig}{more} "
               f"({elapsed(wall, 'curve')})")


def _curve_files(points, path: Path, others, title: str):
    """The table and figure beside a curve's file, of all its points (the earlier ones of
    the same inputs too); a limit beyond any recorded shaking said. Returns (the file's
    points, the figure)."""
    from derail.plot.curve_figure import limit_curve_figure
    from derail.studies.curves import curve_file
    from derail.track.excitation import wave_plausible

    whole = curve_file.read_curve(path)
    for p in points:
        wave_plausible("the limit", p["frequency_hz"], p["limit_amplitude_m"])
    curve_file.to_csv(whole, path.with_suffix(".csv"))
    fig = limit_curve_figure(whole, path.with_suffix(".png"), others=others, title=title)
    return whole, fig


def _compared(files) -> dict:
    """The curves of ``--compare`` files, by their label (two files of the same options get
    their folder's name beside it, never one drawn over the other)."""
    from derail.studies.curves.curve_file import read_curve

    out = {}
    for c in files or []:
        doc = read_curve(c)
        label = _curve_label(dataclasses.asdict(doc.options), c)
        if label in out:
            label = f"{label} ({Path(c).parent.name or Path(c).name})"
        out[label] = doc["points"]
    return out


def _curve_title(vehicle, wheel, rail, wave, speed, opts) -> str:
    """The curve figure's title, each input once and by a reader's names: 'derailment
    limit: Shinkansen car on JIS 60 kg rail, artificial wave at 200 km/h, 39-DOF model'
    (the wheel named only where it is not the car's own)."""
    from derail.contact.profiles import profile_label

    model = _curve_label({**dataclasses.asdict(opts), "speed_kmh": 200.0, "scenario": {}})
    for key, name in (("39dof", "39-DOF model"), ("9dof", "9DOF plane model"),
                      ("3dof", "3DOF plane model")):
        model = model.replace(key, name, 1)
    car = profile_label(vehicle) if vehicle == wheel else Path(str(vehicle)).stem
    wheels = "" if wheel == vehicle else f" with {profile_label(wheel)} wheels"
    v = ((opts.scenario or {}).get("excitation") or {}).get("apparent_velocity")
    passing = "" if v is None else f" passing at {v:g} m/s"
    sep = "\n" if opts.train else " "  # a train's cars and phases on a line of their own
    return (f"derailment limit: {car} car{wheels} on {profile_label(rail)} rail, {wave} "
            f"wave{passing} at {speed:g} km/h,{sep}{model}")
