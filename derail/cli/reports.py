"""The study commands of ``derail``: the paper report, and the seismic studies (record limit,
running-safety diagram, parameter sensitivity). Registered on ``derail.cli.app`` when imported."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

from derail.errors import DerailError
from derail.io import write_csv

from ._app import app
from .util import (
    PAPER_INTERRUPTED,
    StartOver,
    _CurveProgress,
    _echo_json,
    _refuse_overwrite,
    _wheel_short,
    command_errors,
    elapsed,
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


def _label(i) -> str:
    """The wheel as the paper counts it ("wheelset 2 right"), '' for none."""
    from derail.run.result import WHEEL_LABELS

    return WHEEL_LABELS[i] if 0 <= i < len(WHEEL_LABELS) else ""


def paper(
    out: Annotated[Path | None, typer.Option(
        "-o", "--out", help="report folder (default: results/paper; with --quick "
                            "results/paper-quick)")] = None,
    quick: Annotated[bool, typer.Option(help="reduced sets, coarse tolerance: about a minute "
                                             "on two cores (a smoke test, not the comparison)")]
    = False,
    only: Annotated[list[str] | None, typer.Option(
        help="run only this study (repeatable): geometry, mounting, irregularity, kobe, "
             "limit-curve, band (reads the band of `derail uncertainty`)")] = None,
    band: Annotated[Path, typer.Option(help="folder of `derail uncertainty` whose band the "
                                            "band study reads")] = Path("results/uncertainty"),
    band_3dof: Annotated[Path, typer.Option(help="folder of the same samples' 3DOF band")] = (
        Path("results/uncertainty-3dof")),
    vehicle: Annotated[list[str] | None, typer.Option(
        help="a car (name or TOML file), repeatable: each is a column of the report "
             "(default: shinkansen, the representative car)")] = None,
    overwrite: StartOver = False,
    quiet: Annotated[bool, typer.Option(help="no progress lines")] = False,
):
    """Run the paper's studies (Figs. 2-3, 8-10, 11, 12-13, 14) and write OUT/report.md with
    its figures; studies already run with the same inputs and code are read back."""
    from derail.report.paper import run_report

    if out is None:  # a quick report never lands beside the full one
        out = Path("results/paper-quick" if quick else "results/paper")

    def progress(k, n, note):
        if not quiet:
            typer.echo(f"[{k}/{n}] {note}", err=True)

    with command_errors(out, PAPER_INTERRUPTED, quiet=quiet, lock=out / "report.md"):
        rep = run_report(out, quick=quick, only=only, progress=progress, band=band,
                         band_3dof=band_3dof, vehicles=vehicle or ("shinkansen",),
                         fresh=overwrite)
    counts = []
    for car, studies in rep["cars"].items():
        n = {v: sum(r.verdict == v for st in studies for r in st.rows)
             for v in ("agree", "differ", "no value")}
        counts.append((f"{Path(car).stem}: " if len(rep["cars"]) > 1 else "")
                      + f"{n['agree']} agree, {n['differ']} differ, {n['no value']} without "
                        "a paper value")
    typer.echo(f"wrote {rep['report']}: {'; '.join(counts)} "
               f"({elapsed(rep['wall_s'], 'studies')})")


def _records(record, vertical) -> str:
    """The records of a study for a title: "kobe-ns + kobe-ud"."""
    return Path(str(record)).stem + (f" + {Path(str(vertical)).stem}" if vertical else "")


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
    vehicle: Annotated[str, typer.Option(help="vehicle name or TOML file")] = "shinkansen",
    workers: Annotated[int | None, typer.Option(help="threads (default: all cores)")] = None,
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
                          scenario={"vehicle": {"name": vehicle}}).validated()
        pols = _polarities(polarity)
        res = record_limit(o, pols, files[0], workers=workers, fresh=overwrite)
        pts = res.points
        write_csv(files[1], ["polarity", "critical_scale", "mode", "rocking", "wheel",
                             "time_s", "runs"],
                  ([p["polarity"], f"{p['critical_scale']:.6g}", p["mode"],
                    int(bool(p.get("rocking"))), _label(p["wheel"]), f"{p['time_s']:.4f}",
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
                    "wheel": [_label(p["wheel"]) or None for p in pts],
                    "time_s": [p["time_s"] if p["mode"] else None for p in pts]})
        return
    for p in pts:
        image = "mirror image" in p["note"]
        typer.echo(f"polarity {p['polarity']:+d}: critical scale {p['critical_scale']:.3g} "
                   f"({p['mode'] or p['note']}, wheel {_wheel_short(p['wheel'])}, "
                   f"t = {p['time_s']:.2f} s, "
                   + (f"the mirror image of polarity {-p['polarity']:+d}: car and track are "
                      "mirror-symmetric)" if image else f"{len(p['runs'])} runs)"))
    typer.echo(f"{res.runs} runs" + (f" ({res.read_back} points read back)" if res.read_back
                                     else "") + "; wrote " + ", ".join(str(f) for f in files))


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
    workers: Annotated[int | None, typer.Option(help="threads (default: all cores)")] = None,
    scheduler: Annotated[str | None, typer.Option(help="Dask scheduler tcp://HOST:PORT, or "
                                                       "'local'")] = None,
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
                    int(bool(p.get("rocking"))), _label(p["wheel"]), f"{p['time_s']:.4f}",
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


def sensitivity(
    frequency: Annotated[float, typer.Option(help="frequency of the artificial wave [Hz]")] = 1.5,
    parameter: Annotated[list[str] | None, typer.Option(
        help="a vehicle value by its dotted name, e.g. lateral_damper.damping "
             "(repeatable)")] = None,
    factors: Annotated[str, typer.Option(help="factors, comma list")] = "0.5,2",
    tol: Annotated[float, typer.Option(help="bisection tolerance [m]")] = 1e-3,
    workers: Annotated[int | None, typer.Option(help="threads (default: all cores)")] = None,
    quiet: Annotated[bool, typer.Option(help="no progress bar")] = False,
    out: Annotated[Path, typer.Option("-o", "--out", help="output folder")] = (
        Path("results/sensitivity")),
    overwrite: StartOver = False,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON line")] = False,
):
    """Derailment limit at one frequency with each named vehicle value scaled by each factor:
    a tornado figure sorted by effect, HDF5 and CSV."""
    from derail.plot.seismic import tornado_figure
    from derail.studies.curves.sensitivity import sensitivity as run_sensitivity

    files = [out / "sensitivity.h5", out / "sensitivity.csv", out / "sensitivity.png"]
    with command_errors(out, quiet=quiet, lock=files[0]):
        _refuse_overwrite(files[1:], overwrite=True)  # as record-limit's
        try:
            fs = [float(x) for x in factors.split(",") if x.strip()]
        except ValueError:
            raise DerailError(f"--factors takes numbers as a comma list, like 0.5,2; got "
                              f"{factors!r}") from None
        names = parameter or []
        with _CurveProgress(enabled=not (quiet or as_json),
                            label="cases") as bar:
            res = run_sensitivity(frequency, names, fs, tol_m=tol, out=files[0],
                                  workers=workers, fresh=overwrite,
                                  progress=lambda d, n, note: bar.update(d, n, note))
        write_csv(files[1], ["parameter", "base_value", "factor", "limit_m"],
                  [["(base)", "", 1, f"{res.base_limit_m:.6g}"]]
                  + [[name, f"{res.base_values[name]:.6g}", fac, f"{lim:.6g}"]
                     for name, by_f in res.parameters.items() for fac, lim in by_f.items()])
        tornado_figure(res, files[2])
    if as_json:
        _echo_json({"base_limit_m": res["base_limit_m"], "parameters": res["parameters"]})
        return
    typer.echo(f"base limit at {frequency:g} Hz: {res['base_limit_m'] * 1e3:.1f} mm")
    for name, by_f in res["parameters"].items():
        typer.echo(f"  {name}: " + ", ".join(f"x{k} {v * 1e3:.1f} mm" for k, v in by_f.items()))
    typer.echo("wrote " + ", ".join(str(f) for f in files))


def register(app) -> None:
    """Add the study commands to the ``derail`` app (done on import, below)."""
    app.command(short_help="Every study of the paper, our numbers beside its statements.")(
        paper)
    app.command(name="record-limit",
                short_help="Smallest scale of a record that derails the car.")(record_limit_cmd)
    app.command(name="safety-diagram",
                short_help="Critical scale against the deck's period.")(safety_diagram_cmd)
    app.command(short_help="The limit at one frequency against scaled vehicle values.")(
        sensitivity)


register(app)
