"""The containment study: per frequency the derailment limit and the amplitude at which a
wheelset passes the containment offset after its derailment, per device."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ._app import app
from .util import (
    CurveSets,
    Scheduler,
    StartOver,
    TrackScenario,
    Workers,
    _CurveProgress,
    _echo_json,
    command_errors,
    curve_of_flags,
    elapsed,
    quick_alone,
    use_scheduler,
)

DEFAULT_OUT = Path("results/containment")
QUICK_OUT = Path("results/containment-quick")
#: --quick: two frequencies to 10 mm, no check at 1.5 x the limit
QUICK_FREQUENCIES = "1.0,2.0"


@app.command(short_help="Derailment and containment limits per device (after derailment).")
def containment(
    ctx: typer.Context,
    frequencies: Annotated[str, typer.Option(help="START:STOP:STEP or a comma list [Hz]")] = (
        "0.5:3.0:0.5"),
    devices: Annotated[str, typer.Option(help="comma list of none, guides (the axle boxes' "
                                              "L-shaped guides), guard (the paper's)")] = (
        "none,guides,guard"),
    offset: Annotated[float, typer.Option(help="containment offset: a wheelset farther than "
                                               "this from its track is not contained [m]")] = 0.5,
    after: Annotated[float, typer.Option(help="seconds a run goes on past its derailment")] = 2.0,
    tol: Annotated[float, typer.Option(help="limit tolerance [m]")] = 5e-3,
    amp_max: Annotated[float, typer.Option(help="top of the amplitude bracket [m]")] = 1.0,
    speed: Annotated[float, typer.Option("--speed-kmh", help="running speed [km/h]")] = 200.0,
    scenario: TrackScenario = None, set_: CurveSets = None,
    workers: Workers = None,
    scheduler: Scheduler = None,
    out: Annotated[Path, typer.Option("-o", "--out", help="output folder")] = DEFAULT_OUT,
    quick: Annotated[bool, typer.Option(help=f"{QUICK_FREQUENCIES} Hz to 10 mm, into "
                                             f"{QUICK_OUT}")] = False,
    overwrite: StartOver = False,
    quiet: Annotated[bool, typer.Option(help="no progress")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print the limits as JSON")] = False,
):
    """Per frequency of the artificial wave the derailment limit and the containment limit
    (the smallest amplitude at which a wheelset ends up farther than --offset from its track
    within --after seconds of its derailment), for the car with each device and without;
    each curve is a limit curve's file in OUT (resumable), with OUT/containment.png and
    OUT/containment.csv."""
    import time as _t

    from derail.io import write_csv
    from derail.plot.containment_figure import containment_figure
    from derail.studies.curves.containment import ContainmentOptions
    from derail.studies.curves.containment import containment as study
    from derail.studies.engine.fields import parse_frequencies

    if quick and out == DEFAULT_OUT:
        out = QUICK_OUT
    said = (f"interrupted: the runs in flight are not kept (an interrupted run is not a "
            f"result); the finished points are in the curve files of {out}, and the same "
            "command goes on from them")
    with command_errors(out, said, quiet=True, lock=out / "containment.png"):
        quick_alone(ctx, quick, "frequencies", "tol")
        freqs = parse_frequencies(QUICK_FREQUENCIES if quick else frequencies)
        opts = ContainmentOptions(
            freqs, devices=tuple(d.strip() for d in devices.split(",") if d.strip()),
            containment_offset_m=offset, after_derailment_s=after,
            curve={"tol_m": 1e-2 if quick else tol, "amp_max_m": amp_max, "speed_kmh": speed,
                   "check_monotonic": not quick},
            track=curve_of_flags(scenario, set_)).validated()
        use_scheduler(scheduler)
        t0 = _t.perf_counter()
        with _CurveProgress(enabled=not (as_json or quiet), label="containment") as bar:
            res = study(opts, out, workers=workers, scheduler=scheduler, progress=bar.update,
                        fresh=overwrite)
        rows = [{k: r[k] for k in ("device", "frequency_hz", "derailment_m", "containment_m",
                                   "note")} for r in res]
        csv = out / "containment.csv"
        write_csv(csv, ["device", "frequency_hz", "derailment_limit_m", "containment_limit_m",
                        "note"],
                  ([r.device, f"{r.frequency_hz:g}", f"{r.derailment_m:.6g}",
                    f"{r.containment_m:.6g}", r.note] for r in res))
        fig = containment_figure(res.curves, out / "containment.png",
                                 title=f"derailment and containment ({offset:g} m within "
                                       f"{after:g} s) limits, artificial wave, {speed:g} km/h")
        wall = _t.perf_counter() - t0
    if as_json:
        _echo_json({"containment_offset_m": offset, "after_derailment_s": after, "rows": rows})
        return
    typer.echo(f"{'device':>7} {'f [Hz]':>6} {'derailment [mm]':>15} "
               f"{'containment [mm]':>16}  note")
    for r in rows:
        typer.echo(f"{r['device']:>7} {r['frequency_hz']:6.2f} {_mm(r['derailment_m']):>15} "
                   f"{_mm(r['containment_m']):>16}  {r['note']}")
    typer.echo(f"wrote {csv}, {fig} and the curves in {out} ({elapsed(wall, 'study')})")


def _mm(v) -> str:
    return f"{v * 1e3:.0f}" if v == v else "none"
