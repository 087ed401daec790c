"""Commands for one run: simulate a scenario, draw a trajectory file."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from derail._data import DATA
from derail.errors import DerailError

from ._app import app
from .util import (
    CREEP_HELP,
    RUN_INTERRUPTED,
    CarPhase,
    Cars,
    TrainName,
    _echo_json,
    _fail,
    _parse_sets,
    _refuse_overwrite,
    command_errors,
    elapsed,
    note_first_compile,
    signals_deferred,
)

SCENARIO_HELP = ("scenario TOML file, or the name of a bundled one: "
                 + ", ".join(sorted(p.stem for p in (DATA / "scenarios").glob("*.toml"))))


@app.command(short_help="Simulate a scenario to derailment; write HDF5.")
def run(
    scenario: Annotated[Path, typer.Argument(help=SCENARIO_HELP)],
    output: Annotated[Path | None, typer.Option(
        "-o", "--out", "--output",
        help="trajectory file (HDF5); default: results/SCENARIO.h5, after the scenario's "
             "name")] = None,
    duration: Annotated[float | None, typer.Option(help="override the duration [s]")] = None,
    set_: Annotated[list[str] | None, typer.Option(
        "--set", metavar="KEY=VALUE",
        help="override a scenario value: solver.dt_tread=5e-4 (repeatable)")] = None,
    creep_method: Annotated[str | None, typer.Option(
        help=CREEP_HELP + "; default: the scenario's track.creep_method")] = None,
    plot: Annotated[bool, typer.Option(help="also write OUTPUT.png")] = True,
    structure_period: Annotated[float | None, typer.Option(
        help="a viaduct deck between ground and track: natural period [s]")] = None,
    structure_damping: Annotated[float | None, typer.Option(help="its damping ratio")] = None,
    after_derailment: Annotated[float | None, typer.Option(
        help="go on this many seconds after a derailment: the wheels on the rail heads, the "
             "faces and the bed (docs/post-derailment.md); default: the scenario's "
             "solver.after_derailment (0: stop there)")] = None,
    guides: Annotated[bool | None, typer.Option(
        "--guides/--no-guides", help="L-shaped guides on the axle boxes (default: the "
                                     "scenario's guides.enabled)")] = None,
    cars: Cars = None,
    train: TrainName = None,
    car_phase: CarPhase = None,
    overwrite: Annotated[bool, typer.Option(help="replace OUTPUT and its figure")] = False,
    quiet: Annotated[bool, typer.Option(help="no progress bar")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print a JSON summary")] = False,
):
    """Simulate a scenario to its end or to derailment; write the trajectory to HDF5."""
    from derail.run.assembly import build_model, static_equilibrium
    from derail.run.scenario import load_scenario
    from derail.run.simulate import simulate

    if output is None:
        output = Path("results") / f"{Path(scenario).stem}.h5"
    written = []

    def interrupted():  # says truthfully what is on disk
        if written:
            typer.echo(f"interrupted after the run: its trajectory was written to {output}"
                       + ("; its figure was not" if plot else ""), err=True)
        else:
            typer.echo(RUN_INTERRUPTED, err=True)

    with command_errors(output, interrupted, quiet=True, lock=output):  # one per output
        alone = cars in (None, 1) and train is None and car_phase is None
        # a train: one file a car, OUTPUT_carN.h5, the figure OUTPUT.png
        outs = [output] if alone else car_files(output, cars or _train_cars(train))
        _refuse_overwrite(outs + ([output.with_suffix(".png")] if plot else []), overwrite,
                          inputs=[scenario])
        sets = _parse_sets(set_)
        flags = {"duration": duration, "track.creep_method": creep_method,
                 "structure.period": structure_period, "structure.damping": structure_damping,
                 "solver.after_derailment": after_derailment, "guides.enabled": guides}
        given = {k: v for k, v in flags.items() if v is not None}
        sets.update(given)  # a flag is a scenario value, checked as the file's would be
        sc = _scenario_of_flags(load_scenario, scenario, sets, given)
        note_first_compile(quiet)
        if not alone:
            return _train_run(sc, cars, train, car_phase, output, plot, quiet, as_json, written)
        model = static_equilibrium(build_model(sc))
        res = _with_progress(lambda p: simulate(sc, model=model, progress=p), quiet or as_json,
                             float(sc.data["duration"]))
        with signals_deferred():  # the write completes, then a Ctrl-C or SIGTERM acts
            res.to_hdf5(output)
            written.append(output)  # before the deferred signal: the message says it is there
        fig = None
        if plot:
            from derail.plot.run_figure import trajectory_figure

            fig = trajectory_figure(res, output.with_suffix(".png"))
    if as_json:
        _echo_json(run_summary(res, output))
    else:
        typer.echo(res.message)
        typer.echo(f"wrote {output}" + (f", {fig}" if fig else "")
                   + f" ({elapsed(res.info['wall_s'])})")
    if res.status not in (0, 1):
        raise typer.Exit(3)


def _with_progress(run, quiet: bool, t_end: float):
    """``run(progress)`` with a progress bar on a terminal's stderr for a run of more than
    1 s (``progress`` None otherwise); its result."""
    if quiet or t_end <= 1.0 or not sys.stderr.isatty():
        return run(None)
    state = {"done": 0}
    with typer.progressbar(length=1000, label="simulating", file=sys.stderr) as bar:
        def progress(t, total):
            k = int(1000 * t / total)
            bar.update(k - state["done"])
            state["done"] = k
        return run(progress)


def _train_cars(train) -> int:
    """The number of cars of a train file (or of the bundled train)."""
    from derail.vehicle.couplers import load_train

    return load_train(train or "shinkansen_3car").cars


def car_files(output: Path, cars) -> list:
    """A train run's files: OUTPUT_car1.h5, ... (one car's trajectory each)."""
    n = cars if isinstance(cars, int) and not isinstance(cars, bool) and cars > 0 else 1
    return [output.with_name(f"{output.stem}_car{c + 1}{output.suffix or '.h5'}")
            for c in range(n)]


def _train_run(sc, cars, train, car_phase, output, plot, quiet, as_json, written):
    """derail run --cars N: the train's run, one trajectory file a car, the train's figure
    (OUTPUT.png: each car, the one that derailed first on top); the train's outcome printed or
    as JSON."""
    from derail.kernels.layout import wheel_name
    from derail.run.trainset import build_train, simulate_train

    from .util import per_car_list

    phases = per_car_list(car_phase, "--car-phase", "degrees")
    tm = build_train(sc, cars, train or "shinkansen_3car", car_phase_deg=phases)
    res = _with_progress(lambda p: simulate_train(sc, model=tm, progress=p), quiet or as_json,
                         float(sc.data["duration"]))
    files = car_files(output, len(tm.cars))
    with signals_deferred():
        for car, path in zip(res.cars, files, strict=True):
            car.to_hdf5(path)
            written.append(path)
    fig = None
    if plot:
        from derail.plot.train_figure import train_figure

        fig = train_figure(res, output.with_suffix(".png"))
    if as_json:
        _echo_json({"cars": len(tm.cars), "train": tm.spec.name, "derailed": res.derailed,
                    "derail_car": res.derail_car or None, "derail_wheel": (
                        f"car {res.derail_car}, {wheel_name(res.derail_wheel)}"
                        if res.derailed else None),
                    "derail_mode": res.derail_mode or None,
                    "derail_time_s": res.derail_time if res.derailed else None,
                    "message": res.message, "outputs": [str(f) for f in files]})
    else:
        typer.echo(res.message)
        typer.echo(f"wrote {', '.join(str(f) for f in files)}" + (f", {fig}" if fig else "")
                   + f" ({elapsed(res.info['wall_s'])})")
    if any(car.status not in (0, 1) for car in res.cars):
        raise typer.Exit(3)


#: derail run's flags that set a scenario value, by the value's key
FLAG_OF_KEY = {"duration": "--duration", "track.creep_method": "--creep-method",
               "structure.period": "--structure-period",
               "structure.damping": "--structure-damping",
               "solver.after_derailment": "--after-derailment", "guides.enabled": "--guides"}


def _scenario_of_flags(load, scenario, sets, given):
    """The scenario with the values; an error about a value a flag gave names the flag (the
    scenario's check names its key and the scenario's file, where the value is not)."""
    from derail.errors import InputError

    try:
        return load(scenario, sets)
    except InputError as exc:
        text = str(exc)
        head = f"{exc.path}: " if exc.path else ""
        for key in given:
            if text.startswith(f"{head}{key} "):
                raise DerailError(f"{FLAG_OF_KEY[key]} {text[len(head) + len(key) + 1:]}") \
                    from None
        raise


def run_summary(res, output) -> dict:
    """derail run --json: the outcome, each absent value null (no derailment: no mode, wheel
    or time), the status by code and name, wheels and wheelsets named as the messages name
    them, and what the run measured after its derailment."""
    from derail.kernels.layout import STATUS_NAMES, wheel_name

    out = {"derailed": res.derailed, "derail_mode": res.derail_mode or None,
           "rocking": res.derail_rocking,
           "derail_time_s": res.derail_time if res.derailed else None,
           "derail_wheel": wheel_name(res.derail_wheel) or None,
           "status": res.status, "status_name": STATUS_NAMES[res.status],
           "message": res.message, "output": str(output)}
    post = res.info.get("post_derailment")
    if post is not None:
        post = dict(post, largest_offset_wheelset=f"wheelset {post['largest_offset_wheelset']}")
        if post["contained"] is None:  # no containment offset was given: nothing to judge
            del post["contained"]
        out["post_derailment"] = post
    if "curve" in res.info:  # the curve's cant deficiency (negative: excess), balance speed
        out["curve"] = res.info["curve"]
    return out


@app.command(name="plot", short_help="Figures of a run (the paper's Figs. 11-13).")
def plot_cmd(
    trajectory: Annotated[Path, typer.Argument(help="trajectory file from derail run")],
    wheelset: Annotated[int | None, typer.Option(help="wheelset to show, 1 to 4 (1 the front, "
                                                      "as the paper counts); default: the "
                                                      "derailing wheel's, else 2")] = None,
    output: Annotated[Path | None, typer.Option("-o", "--out", "--output",
                                                help="figure file")] = None,
    overwrite: Annotated[bool, typer.Option(help="replace the figure if it exists")] = False,
    panels: Annotated[str | None, typer.Option(
        help="comma list of panels, top to bottom: lateral, acceleration, y_wr, load, qp, "
             "lift, roll (default: all but acceleration)")] = None,
):
    """Figures of a run, like the paper's Figures 11 to 13."""
    from derail.plot.run_figure import trajectory_figure
    from derail.run.result import read_result

    target = output or trajectory.with_suffix(".png")
    try:
        if wheelset is not None and not 1 <= wheelset <= 4:
            raise DerailError(f"--wheelset must be 1 to 4 (1 the front), got {wheelset}")
        _refuse_overwrite([target], overwrite, inputs=[trajectory])
        res = read_result(trajectory)
        chosen = [x.strip() for x in panels.split(",") if x.strip()] if panels else None
        fig = trajectory_figure(res, target, None if wheelset is None else wheelset - 1,
                                panels=chosen)
    except DerailError as exc:
        _fail(exc)
    except OSError as exc:
        _fail(f"cannot write {target}: {exc.strerror or exc}")
    typer.echo(f"wrote {fig}")


@app.command(short_help="A run's time series as CSV (or MATLAB .mat).")
def export(
    trajectory: Annotated[Path, typer.Argument(help="trajectory file from derail run")],
    csv: Annotated[Path | None, typer.Option("-o", "--out", "--csv",
                                             help="CSV file to write")] = None,
    mat: Annotated[Path | None, typer.Option("--mat", help="MATLAB .mat file to write")] = None,
    columns: Annotated[str | None, typer.Option(
        help="comma list of columns (default: all): time, state names such as wheelset1_y, "
             "per wheel FIELD_JS such as P_2R, q_over_p_1L, y_wr_4L")] = None,
    overwrite: Annotated[bool, typer.Option(help="replace the files if they exist")] = False,
):
    """Export a run's time series: one column per series, the unit in the CSV header
    ("wheelset1_y [m]"), every value at full precision."""
    import numpy as np

    from derail.run.result import read_result

    targets = [f for f in (csv, mat) if f is not None]
    try:
        if not targets:
            raise DerailError("give --csv OUT.csv and/or --mat OUT.mat")
        res = read_result(trajectory)
        if res.status not in (0, 1):  # its rows from the divergence on are not numbers
            typer.echo(f"warning: {trajectory} is of a run that diverged ({res.message}); "
                       "its rows past that are NaN, and the command exits 3", err=True)
        names = [c.strip() for c in columns.split(",") if c.strip()] if columns else None
        names, units, data = res.table(names)
        _refuse_overwrite(targets, overwrite, inputs=[trajectory])
        from derail.io import atomic_write, write_csv

        if csv is not None:  # an --overwrite that fails keeps the old file
            write_csv(csv, [f"{n} [{u}]" for n, u in zip(names, units, strict=True)], data,
                      fmt="%.17g")
        if mat is not None:
            from scipy.io import savemat

            with atomic_write(mat, binary=True) as f:
                savemat(f, {n: data[:, k] for k, n in enumerate(names)} |
                        {"units": np.array(units, dtype=object)})
    except DerailError as exc:
        _fail(exc)
    except OSError as exc:
        _fail(f"cannot write {targets[0]}: {exc.strerror or exc}")
    typer.echo(f"wrote {', '.join(str(f) for f in targets)}: {len(names)} columns, "
               f"{data.shape[0]} samples")
    if res.status not in (0, 1):
        raise typer.Exit(3)
