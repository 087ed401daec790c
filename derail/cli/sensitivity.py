"""The ``sensitivity`` command: the limit at one frequency with vehicle values scaled."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from derail.errors import DerailError
from derail.io import write_csv

from ._app import app
from .util import (
    StartOver,
    Workers,
    _CurveProgress,
    _echo_json,
    _refuse_overwrite,
    command_errors,
)


@app.command(short_help="The limit at one frequency against scaled vehicle values.")
def sensitivity(
    frequency: Annotated[float, typer.Option(help="frequency of the artificial wave [Hz]")] = 1.5,
    parameter: Annotated[list[str] | None, typer.Option(
        help="a vehicle value by its dotted name, e.g. lateral_damper.damping "
             "(repeatable)")] = None,
    factors: Annotated[str, typer.Option(help="factors, comma list")] = "0.5,2",
    tol: Annotated[float, typer.Option(help="bisection tolerance [m]")] = 1e-3,
    workers: Workers = None,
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
