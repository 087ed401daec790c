"""The ``mounting`` command: the single-wheelset flange mounting study (Figs. 8-10)."""

from __future__ import annotations

import contextlib
import json
from pathlib import Path
from typing import Annotated

import typer

from derail.errors import DerailError
from derail.io import output_lock

from ._app import app
from .util import (
    CREEP_HELP,
    Workers,
    _CurveProgress,
    _echo_json,
    _fail,
    _finite_json,
    _refuse_overwrite,
    note_first_compile,
)

#: the figures of a mounting sweep (derail.plot.mounting_figures.mounting_figures)
MOUNTING_FIGURES = ("mounting_q_over_p_time.png", "mounting_q_over_p_displacement.png",
                    "mounting_limit.png")


@app.command(short_help="Single-wheelset flange mounting (Figs. 8-10).")
def mounting(
    attack_angle: Annotated[float | None, typer.Option(help="one attack angle [rad]")] = None,
    mu: Annotated[float | None, typer.Option(help="one friction coefficient")] = None,
    attack_angles: Annotated[str, typer.Option(help="sweep: START:STOP:STEP or list [rad]")] = (
        "-0.05:0.05:0.01"),
    mus: Annotated[str, typer.Option(help="sweep: friction coefficients, comma list")] = (
        "0.1,0.25"),
    speed: Annotated[float, typer.Option("--speed-kmh", help="running speed [km/h] (the unit "
                                         "is in the name: railway practice)")] = 200.0,
    creep_method: Annotated[str, typer.Option(help=CREEP_HELP)] = "fastsim",
    workers: Workers = None,
    quiet: Annotated[bool, typer.Option(help="no progress bar")] = False,
    out: Annotated[Path | None, typer.Option(
        "-o", "--out", help="output folder; default results/mounting, and none with --json "
                            "(print only)")] = None,
    overwrite: Annotated[bool, typer.Option(help="replace the files in OUT if they exist")] = (
        False),
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
):
    """Single-wheelset flange mounting under ramped loads (the paper's Figures 8 to 10)."""
    from derail.plot.mounting_figures import mounting_figures
    from derail.studies.analyses import mounting as mt
    from derail.studies.engine.fields import parse_frequencies

    if out is None and not as_json:
        out = Path("results/mounting")
    held = contextlib.ExitStack()
    figs = []
    try:
        if out is not None:
            held.enter_context(output_lock(out / "mounting.h5"))
        if attack_angle is not None or mu is not None:
            angles = [attack_angle if attack_angle is not None else 0.0]
            mu_list = [mu if mu is not None else 0.25]
        else:
            angles = parse_frequencies(attack_angles)  # START:STOP:STEP or a list
            try:
                mu_list = [float(x) for x in mus.split(",")]
            except ValueError:
                raise DerailError(f"--mus takes friction coefficients as a comma list, like "
                                  f"0.1,0.25; got {mus!r}") from None
        many = len(angles) * len(mu_list) > 1
        if out is not None:
            from derail.studies.engine.store import complete

            # a finished study is not replaced silently; an interrupted one resumes
            if complete(out / "mounting.h5", mt.KIND):
                _refuse_overwrite([out / "mounting.h5"], overwrite)
            _refuse_overwrite([out / n for n in MOUNTING_FIGURES] if many else [], overwrite)
            out.mkdir(parents=True, exist_ok=True)
        note_first_compile(quiet)
        with _CurveProgress(enabled=not (quiet or as_json),
                            label="mounting cases") as bar:
            recs = mt.sweep(angles, mu_list, workers=workers, fresh=overwrite,
                            out=out / "mounting.h5" if out is not None else None,
                            speed_kmh=speed, creep_method=creep_method,
                            progress=bar.update)
        if out is not None and many:
            figs = mounting_figures(recs, out)
    except DerailError as exc:
        _fail(exc)
    except (ValueError, OSError) as exc:
        _fail(exc)
    finally:
        held.close()
    if as_json:
        keys = ("limit_q_over_p", "mounted", "flange_angle_rad", "nadal_q_over_p",
                "attack_angle_rad", "mu", "q_over_p_at_start", "mounting_time_s")
        docs = [{k: r[k] for k in keys} for r in recs]
        if len(docs) == 1:
            _echo_json(docs[0])
        else:
            typer.echo(json.dumps([_finite_json(d) for d in docs], allow_nan=False))
        return
    typer.echo(f"{'attack [rad]':>12} {'mu':>5} {'mounted':>8} {'limit Q/P':>9} "
               f"{'Q/P start':>9} {'Nadal':>6}")
    for r in recs:
        typer.echo(f"{r['attack_angle_rad']:12.3f} {r['mu']:5.2f} {str(r['mounted']):>8} "
                   f"{r['limit_q_over_p']:9.3f} {r['q_over_p_at_start']:9.3f} "
                   f"{r['nadal_q_over_p']:6.3f}")
    typer.echo(f"wrote {out / 'mounting.h5'}" + "".join(f", {f}" for f in figs))
