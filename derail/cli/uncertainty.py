"""The uncertainty study: the band of the derailment limit over the vehicle's uncertain values,
and its fragility curves."""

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
    quick_alone,
    use_scheduler,
)

DEFAULT_OUT = Path("results/uncertainty")
QUICK_OUT = Path("results/uncertainty-quick")
#: the frequencies --quick runs (those of the fragility curves the docs report)
QUICK_FREQUENCIES = "1.0,1.5,2.5"
QUICK_SAMPLES = 6
#: the fragility figure's frequencies, where the study has them
FRAGILITY_AT = (0.5, 1.0, 1.5, 2.0, 2.5, 3.0)


@app.command(short_help="Band of the limit over the vehicle's uncertain values; fragility.")
def uncertainty(
    ctx: typer.Context,
    vehicle: Annotated[str, typer.Option(help="vehicle name or TOML file; its values with a "
                                              "range = [low, high] are sampled")] = "shinkansen",
    samples: Annotated[int, typer.Option(help="Latin-hypercube samples")] = 64,
    seed: Annotated[int, typer.Option(help="seed of the sample (same seed: same samples)")] = 1,
    frequencies: Annotated[str, typer.Option(help="START:STOP:STEP or a comma list [Hz]")] = (
        "0.5:3.0:0.25"),
    tol: Annotated[float, typer.Option(help="limit tolerance [m]")] = 1e-3,
    amp_max: Annotated[float, typer.Option(help="derailing end of the bracket [m]")] = 1.0,
    speed: Annotated[float, typer.Option("--speed-kmh", help="running speed [km/h]")] = 200.0,
    model: Annotated[str, typer.Option(help="39dof | 9dof | 3dof")] = "39dof",
    qp_limit: Annotated[float | None, typer.Option(help="plane models: Q/P alone above this "
                                                        "derails (the paper's 3DOF: 2)")] = None,
    workers: Workers = None,
    scheduler: Scheduler = None,
    out: Annotated[Path, typer.Option("-o", "--out", help="output folder")] = DEFAULT_OUT,
    quick: Annotated[bool, typer.Option(help=f"{QUICK_SAMPLES} samples at {QUICK_FREQUENCIES} "
                                             f"Hz to 10 mm, into {QUICK_OUT}")] = False,
    overwrite: StartOver = False,
    quiet: Annotated[bool, typer.Option(help="no progress")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print the band as JSON")] = False,
):
    """The derailment limit of a Latin-hypercube sample of the vehicle's uncertain values:
    its 5-95 % band against the nominal curve, the modes' shares, fragility curves
    P(derailment | amplitude) and the parameters' influence (partial rank correlation)."""
    import time as _t

    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.engine.fields import parse_frequencies
    from derail.studies.uncertainty import band
    from derail.studies.uncertainty import uncertainty_study as uq
    from derail.studies.uncertainty.uncertainty_file import write_tables
    from derail.studies.uncertainty.uncertainty_options import UncertaintyOptions

    if quick and out == DEFAULT_OUT:
        out = QUICK_OUT
    path = out / "uncertainty.h5"
    with command_errors(out, lambda: _interrupted(path), quiet=True, lock=path):
        quick_alone(ctx, quick, "frequencies", "tol")
        freqs = parse_frequencies(QUICK_FREQUENCIES if quick else frequencies)
        curve = CurveOptions(frequencies=freqs, tol_m=1e-2 if quick else tol, amp_max_m=amp_max,
                             speed_kmh=speed, model=model, qp_limit=qp_limit,
                             check_monotonic=not quick,
                             scenario={"vehicle": {"name": vehicle}})
        uo = UncertaintyOptions(curve, samples=QUICK_SAMPLES if quick else samples,
                                   seed=seed).validated()
        use_scheduler(scheduler)
        out.mkdir(parents=True, exist_ok=True)
        t0 = _t.perf_counter()
        with _CurveProgress(enabled=not (as_json or quiet),
                            label="uncertainty (curves)") as bar:
            res = uq.uncertainty(uo, path, workers=workers, scheduler=scheduler,
                                 progress=bar.update, fresh=overwrite)
        b = band.band(res)
        infl = band.influence(res)
        files = write_tables(res, b, infl, out) + _figures(res, b, out, vehicle)
        wall = _t.perf_counter() - t0
    if as_json:
        _echo_json({k: b[k] for k in ("frequency_hz", "nominal_m", "p05_m", "p50_m", "p95_m",
                                      "mode_share", "samples")})
        return
    _table(b, infl)
    typer.echo(f"wrote {path}, " + ", ".join(str(f) for f in files)
               + f" ({elapsed(wall, 'study')})")


def _figures(res, b, out, vehicle) -> list:
    from derail.plot.band_figures import band_figure, fragility_figure
    from derail.studies.uncertainty import band
    from derail.studies.uncertainty.sampling import free
    from derail.studies.uncertainty.uncertainty_file import PAPER_POINTS
    from derail.vehicle.parameters import load_vehicle

    o = res["options"]
    n = len(free(load_vehicle(vehicle)))  # the values a sample varies (as the calibration's)
    what = (f"{vehicle} car, {o.samples} samples of {n} uncertain values (seed {o.seed}), "
            f"{o.curve.model}, {o.curve.speed_kmh:g} km/h")
    paper = PAPER_POINTS if o.curve.model == "39dof" else ()
    at = [f for f in FRAGILITY_AT if f in b["frequency_hz"]] or None
    return [band_figure(b, out / "uncertainty_band.png", paper_points=paper,
                        title=f"derailment limit, nominal and band: {what}"),
            fragility_figure(b, band.limits(res["samples"], b["frequency_hz"]),
                             out / "uncertainty_fragility.png", frequencies=at,
                             title=f"fragility: {what}")]


def _table(b, infl) -> None:
    modes = [m for m, s in b["mode_share"].items() if any(x > 0 for x in s)]
    typer.echo(f"{'f [Hz]':>6} {'nominal':>8} {'p05':>6} {'p50':>6} {'p95':>6} [mm]  "
               + " ".join(f"{m[:8]:>8}" for m in modes) + "  strongest (PRCC)")
    for j, f in enumerate(b["frequency_hz"]):
        top = ", ".join(f"{n} {r:+.2f}" for n, r, _ in infl.get(f, [])[:3]) or (
            "(more samples than parameters needed)")
        typer.echo(f"{f:6.2f} " + " ".join(_mm(b[k][j], w) for k, w in (
            ("nominal_m", 8), ("p05_m", 6), ("p50_m", 6), ("p95_m", 6)))
            + "       " + " ".join(f"{b['mode_share'][m][j]:8.2f}" for m in modes)
            + f"  {top}")


def _mm(v, width) -> str:
    return f"{v * 1e3:{width}.1f}" if math.isfinite(v) else f"{'none':>{width}}"


def _interrupted(path: Path) -> None:
    from derail.studies.engine.store import read

    n = 0
    try:
        n = sum(1 for p in read(path, "uncertainty study")["points"] if p["sample"] >= 0)
    except DerailError:
        n = 0
    if n:
        typer.echo(f"interrupted: {n} finished sample(s) are kept in {path}; the runs in "
                   "flight were dropped; the same command resumes", err=True)
    else:
        typer.echo("interrupted before any sample finished: nothing of the samples written",
                   err=True)
