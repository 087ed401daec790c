"""The ``paper`` command: every study of the paper, our numbers beside its statements,
in OUT/report.md with its figures."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ._app import app
from .util import (
    PAPER_INTERRUPTED,
    StartOver,
    command_errors,
    elapsed,
)


@app.command(short_help="Every study of the paper, our numbers beside its statements.")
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
