"""``derail modes``: the vehicle's linearised natural modes (``derail.studies.analyses.modes``).
Registered on ``derail.cli.app`` when imported."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from derail.io import write_csv

from ._app import app
from .util import _CurveProgress, _echo_json, _refuse_overwrite, command_errors


def _speeds(text: str) -> list:
    from derail.studies.engine.fields import parse_values

    return parse_values(text, "--speeds", "km/h", lambda v: 0.0 < v <= 1000.0,
                        "positive speeds up to 1000 km/h")


@app.command(short_help="Natural frequencies and damping of the linearised vehicle.")
def modes(
    vehicle: Annotated[str, typer.Option(help="vehicle name or TOML file")] = "shinkansen",
    speed_kmh: Annotated[float, typer.Option(help="running speed [km/h]")] = 200.0,
    speeds: Annotated[str | None, typer.Option(
        help="also trace the least-damped mode over speeds START:STOP:STEP [km/h] and report "
             "the critical (hunting) speed if it lies in the range")] = None,
    out: Annotated[Path, typer.Option("-o", "--out", help="output folder")] = (
        Path("results/modes")),
    overwrite: Annotated[bool, typer.Option(help="replace earlier results in OUT")] = False,
    quiet: Annotated[bool, typer.Option(help="no progress bar")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON line")] = False,
):
    """Natural frequencies, damping ratios and shapes of the vehicle linearised at its static
    equilibrium on ideal track (tread contact, linear creep): a table, modes.csv and a figure
    of the car body's sway/roll shapes; with --speeds, the least-damped mode against speed."""
    from derail.plot.mode_figures import modes_figure
    from derail.studies.analyses.modes import linear_model, natural_modes, speed_sweep

    files = [out / "modes.csv", out / "modes.png"] + (
        [out / "modes_speed.csv"] if speeds else [])
    with command_errors(out, "interrupted: nothing written", quiet=quiet, lock=files[0]):
        sweep_speeds = _speeds(speeds) if speeds else None
        _refuse_overwrite(files, overwrite)
        sc = {"vehicle": ({"file": vehicle} if vehicle.endswith(".toml")
                          else {"name": vehicle})}
        m = natural_modes(linear_model(sc, speed_kmh))
        sweep = None
        if sweep_speeds:
            with _CurveProgress(enabled=not (quiet or as_json),
                                label="speeds") as bar:
                sweep = speed_sweep(sweep_speeds, sc,
                                    progress=lambda d, n, note: bar.update(d, n, note))
        out.mkdir(parents=True, exist_ok=True)
        write_csv(files[0], ["frequency_hz", "damped_frequency_hz", "damping_ratio", "name",
                             "shares"],
                  ([f"{m.frequency_hz[k]:.6g}", f"{m.damped_frequency_hz[k]:.6g}",
                    f"{m.damping_ratio[k]:.6g}", m.name[k],
                    " ".join(f"{g}={v:.3f}" for g, v in m.shares[k].items() if v >= 0.001)]
                   for k in range(len(m.name))))
        if sweep:
            write_csv(files[2], ["speed_kmh", "frequency_hz", "damping_ratio", "name"],
                      ([f"{r['speed_kmh']:g}", f"{r['frequency_hz']:.6g}",
                        f"{r['damping_ratio']:.6g}", r["name"]] for r in sweep["speeds"]))
        modes_figure(m, files[1], sweep=sweep)
    if as_json:
        doc = m.to_dict()
        if sweep:
            doc["speeds"] = sweep["speeds"]
            doc["critical_speed_kmh"] = sweep["critical_speed_kmh"]
        _echo_json(doc)
        return
    typer.echo(f"natural modes at {speed_kmh:g} km/h ({m.n_overdamped} overdamped "
               "eigenvalues not listed)")
    typer.echo(f"{'f [Hz]':>8} {'f_d [Hz]':>8} {'zeta':>6}  name")
    for k in range(len(m.name)):
        typer.echo(f"{m.frequency_hz[k]:8.3f} {m.damped_frequency_hz[k]:8.3f} "
                   f"{m.damping_ratio[k]:6.3f}  {m.name[k]}")
    if sweep:
        crit = sweep["critical_speed_kmh"]
        typer.echo("critical speed: " + (f"{crit:.0f} km/h" if crit is not None else
                                         f"none between {sweep_speeds[0]:g} and "
                                         f"{sweep_speeds[-1]:g} km/h"))
    typer.echo(f"wrote {', '.join(str(f) for f in files)}")


