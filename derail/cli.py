"""Command line: ``derail --help``. Heavy modules are imported inside the commands, so that
``--help`` starts fast and never compiles a kernel."""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path
from typing import Annotated

import typer

from .cli_util import (
    _amplitudes,
    _curve_label,
    _curve_table,
    _CurveProgress,
    _echo_json,
    _fail,
    _finite_json,
    _interrupted_curve,
    _parse_sets,
    _refuse_overwrite,
)
from .errors import DerailError

DEFAULT_CURVE_OUT = Path("results/limit-curve")
QUICK_CURVE_OUT = Path("results/limit-curve-quick")

CREEP_HELP = ("creep forces in the vehicle: fastsim (Kalker's FASTSIM with blended "
              "flexibilities, closest to exact theory) | paper (the paper's direct variant, "
              "reproduces its figures) | fastsim-classic (three flexibilities)")

app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                  pretty_exceptions_enable=False,
                  help="Railway vehicles on shaking tracks, to the derailment. SI units.")
_DEBUG = {"on": False}


def _version(value: bool) -> None:
    if value:
        from . import __version__

        typer.echo(f"derail {__version__}")
        raise typer.Exit()


@app.callback()
def _options(debug: Annotated[bool, typer.Option(
        "--debug", help="show the traceback of an unexpected error")] = False,
        version: Annotated[bool, typer.Option("--version", callback=_version, is_eager=True,
                                              help="print the version and exit")] = False,
) -> None:
    """Railway vehicles on shaking tracks, to the derailment. SI units."""
    _DEBUG["on"] = debug


@app.command(short_help="Creep forces on one elliptic contact patch (Kalker).")
def creep(
    a: Annotated[float, typer.Option("--a", help="semi-axis in the rolling direction [m]")],
    b: Annotated[float, typer.Option("--b", help="lateral semi-axis [m]")],
    normal_force: Annotated[float, typer.Option(help="normal force N [N]")],
    mu: Annotated[float, typer.Option(help="friction coefficient [-]")] = 0.3,
    shear_modulus: Annotated[float | None, typer.Option(
        help="shear modulus G [Pa]; default: the steel of data/materials/steel.toml")] = None,
    poisson: Annotated[float | None, typer.Option(
        help="Poisson's ratio [-]; default: the steel of data/materials/steel.toml")] = None,
    xi: Annotated[float, typer.Option(help="longitudinal creepage [-]")] = 0.0,
    eta: Annotated[float, typer.Option(help="lateral creepage [-]")] = 0.0,
    phi: Annotated[float, typer.Option(help="spin creepage [1/m]")] = 0.0,
    method: Annotated[str, typer.Option(
        help="fastsim (blended flexibilities, the vehicle's default) | paper | linear | "
             "fastsim-classic")] = "fastsim",
    grid: Annotated[str | None, typer.Option(
        help="FASTSIM grid N or NYxNX (strips x elements), used as given; default: the "
             "vehicle's, 10 x 10 lengthened along an elongated patch")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON line")] = False,
):
    """Creep forces on one elliptic contact patch (Kalker's simplified theory)."""
    from .creep import creep_force
    from .materials import STEEL

    shear_modulus = STEEL.shear_modulus if shear_modulus is None else shear_modulus
    poisson = STEEL.poisson if poisson is None else poisson
    try:
        r = creep_force(a, b, normal_force, mu, xi=xi, eta=eta, phi=phi,
                        shear_modulus=shear_modulus, poisson=poisson, method=method, grid=grid)
    except DerailError as exc:
        _fail(exc)
    if as_json:
        _echo_json(r.as_json())
        return
    rows = [("Fx (longitudinal)", r.Fx, "N"), ("Fy (lateral)", r.Fy, "N"),
            ("Mz (spin moment)", r.Mz, "N m"),
            ("|F| / (mu N)", (r.Fx**2 + r.Fy**2) ** 0.5 / (mu * normal_force)
             if mu * normal_force > 0 else float("nan"), "-"),
            ("adhesion fraction", r.adhesion_fraction, "-")]
    typer.echo(f"method {method}, grid {grid or 'vehicle default'}, a = {a:g} m, b = {b:g} m, "
               f"N = {normal_force:g} N, mu = {mu:g}")
    for name, v, unit in rows:
        typer.echo(f"  {name:<20s} {v:>14.6g} {unit}")


@app.command(short_help="Contact geometry tables of a wheel/rail pair.")
def geometry(
    wheel: Annotated[str, typer.Option(help="wheel profile: name or file")] = "s1002",
    rail: Annotated[str, typer.Option(help="rail profile: name or file")] = "uic60",
    inclination: Annotated[float, typer.Option(help="rail inclination as a slope (0.025 = "
                                                    "1:40); 0 for pre-canted files")] = 0.025,
    gauge: Annotated[float, typer.Option(help="track gauge [m]")] = 1.435,
    back_to_back: Annotated[float, typer.Option(help="flange-back distance [m]")] = 1.360,
    wheel_radius: Annotated[float, typer.Option(help="nominal rolling radius r0 [m]")] = 0.46,
    step: Annotated[float, typer.Option(help="table step in y_wr [m]")] = 2e-5,
    out: Annotated[Path, typer.Option("-o", "--out", help="output folder")] = (
        Path("results/geometry")),
    plot: Annotated[bool, typer.Option(help="write the figure")] = True,
    as_json: Annotated[bool, typer.Option("--json", help="print the tables as JSON")] = False,
):
    """Contact geometry tables for a wheel/rail pair: HDF5, CSV and a figure."""
    from .geometry import TrackSetup, contact_tables

    try:
        setup = TrackSetup(wheel=wheel, rail=rail, inclination=inclination, gauge=gauge,
                           back_to_back=back_to_back, wheel_radius=wheel_radius, step=step)
        tables = contact_tables(setup)
        out.mkdir(parents=True, exist_ok=True)
        tables.to_hdf5(out / "geometry.h5")
        tables.to_csv(out / "geometry.csv")
        fig = None
        if plot:
            from .plot import geometry_figure

            fig = geometry_figure(tables, out / "geometry.png")
    except DerailError as exc:
        _fail(exc)
    except OSError as exc:
        _fail(f"cannot write to {out}: {exc.strerror or exc}")
    if as_json:
        doc = {"branches": {b: {"y_wr_m": tables.y_wr.tolist(),
                                "gamma_rad": tables.branches[b]["gamma"].tolist(),
                                "delta_r_m": tables.branches[b]["delta_r"].tolist(),
                                "valid": tables.branches[b]["valid"].astype(int).tolist()}
                            for b in ("tread", "flange")},
               "y_jump_m": tables.y_jump, "y_tip_m": tables.y_tip}
        _echo_json(doc)
        return
    s = tables.summary()
    typer.echo(f"{wheel} on {rail}, inclination {inclination:g}, gauge {gauge:g} m, "
               f"back-to-back {back_to_back:g} m")
    typer.echo(f"  flange take-over y_J        {s['y_jump_m'] * 1e3:8.3f} mm")
    typer.echo(f"  flange tip over crown y_tip {s['y_tip_m'] * 1e3:8.3f} mm")
    typer.echo(f"  rigid height at y_tip       {s['height_tip_m'] * 1e3:8.3f} mm")
    typer.echo(f"  largest flange angle        {s['flange_angle_rad'] * 57.29577951:8.3f} deg")
    typer.echo(f"  half contact spacing b      {s['b_contact_m'] * 1e3:8.3f} mm")
    for amp in (0.001, 0.002, 0.003, 0.004):
        if amp < tables.y_jump:
            gam = tables.equivalent_conicity(amp)
            typer.echo(f"  equivalent conicity at {amp * 1e3:.0f} mm {gam:8.4f}")
    typer.echo(f"wrote {out / 'geometry.h5'}, {out / 'geometry.csv'}"
               + (f", {fig}" if fig else ""))


def _record_input(record, highpass, window, scale_pga, scale_pgd, structure):
    """The processed record (on the deck of ``structure`` = (T, zeta) if T > 0: the track's
    input) and its summary (the ground's peaks, and the deck's)."""
    from . import excitation as ex

    rec = ex.read_record(record)
    lo, hi = window
    win = None
    if lo is not None or hi is not None:
        win = (lo or 0.0, hi if hi is not None else rec.dt * (rec.npts - 1))
    th = ex.process_record(rec, highpass_hz=highpass or None, window=win, scale_pga=scale_pga,
                           scale_pgd=scale_pgd)
    summary = {"npts": rec.npts, "dt_s": rec.dt, **{k: v for k, v in th.summary().items()
                                                      if k in ("pga_m_s2", "pgd_m", "pgv_m_s")}}
    if structure[0]:
        from .structure import deck_motion

        th = deck_motion(th, *structure)
        summary.update(deck_pga_m_s2=th.summary()["pga_m_s2"], deck_pgd_m=th.summary()["pgd_m"])
    return th, summary


@app.command(short_help="Preview a track input: history, spectrum, figure.")
def excitation(
    record: Annotated[Path | None, typer.Option(help="ground-motion record: PEER .AT2, "
                                                     "K-NET/KiK-net ASCII or CSV")] = None,
    wave: Annotated[str, typer.Option(help="artificial | sine | irregularity (ignored with "
                                           "--record)")] = "artificial",
    amplitude: Annotated[float, typer.Option(help="wave amplitude [m]")] = 0.05,
    frequency: Annotated[float, typer.Option(help="wave frequency [Hz]")] = 1.5,
    duration: Annotated[float | None, typer.Option(help="length of the history [s]")] = None,
    dt: Annotated[float, typer.Option(help="time step of a wave [s]")] = 1e-3,
    highpass: Annotated[float, typer.Option(help="record high-pass corner [Hz], 0 = none")] = 0.05,
    window_start: Annotated[float | None, typer.Option(help="record window start [s]")] = None,
    window_end: Annotated[float | None, typer.Option(help="record window end [s]")] = None,
    scale_pga: Annotated[float | None, typer.Option(help="scale to this PGA [m/s^2]")] = None,
    scale_pgd: Annotated[float | None, typer.Option(help="scale to this PGD [m]")] = None,
    structure_period: Annotated[float, typer.Option(help="record on a viaduct deck of this "
                                                         "period [s] (0: the ground)")] = 0.0,
    structure_damping: Annotated[float, typer.Option(help="the deck's damping ratio")] = 0.05,
    spectrum: Annotated[str, typer.Option(help="irregularity spectrum, e.g. paper-lateral, "
                                               "ore-low-alignment")] = "paper-lateral",
    length: Annotated[float, typer.Option(help="irregularity length [m]")] = 2000.0,
    dx: Annotated[float, typer.Option(help="irregularity sampling [m]")] = 0.05,
    min_wavelength: Annotated[float, typer.Option(help="shortest wavelength [m]")] = 2.0,
    max_wavelength: Annotated[float, typer.Option(help="longest wavelength [m]")] = 100.0,
    seed: Annotated[int, typer.Option(help="random seed of the irregularity")] = 0,
    out: Annotated[Path, typer.Option("-o", "--out", help="output folder")] = (
        Path("results/excitation")),
    plot: Annotated[bool, typer.Option(help="write the figure")] = True,
    as_json: Annotated[bool, typer.Option("--json", help="print a JSON summary")] = False,
):
    """Preview a track input: time history and spectrum (figure, CSV, JSON summary)."""
    import numpy as np

    from . import excitation as ex
    from .plot import excitation_figure, irregularity_figure

    try:
        if record is not None or wave == "record":
            if record is None:
                raise DerailError("--wave record needs --record FILE")
            th, summary = _record_input(record, highpass, (window_start, window_end),
                                        scale_pga, scale_pgd,
                                        (structure_period, structure_damping))
        elif wave in ("artificial", "sine"):
            if wave == "artificial":
                th = ex.artificial_wave(amplitude, frequency, dt, duration=duration)
            else:
                th = ex.sine(amplitude, frequency, duration or 5.0 / frequency, dt)
            summary = th.summary()
        elif wave == "irregularity":
            from .irregularity import synthesize

            x, v, slope = synthesize(spectrum, length, dx, (min_wavelength, max_wavelength),
                                     seed)
            from .irregularity import Irregularity

            irr = Irregularity(dx, v, np.zeros_like(v), np.zeros_like(v), slope)
            out.mkdir(parents=True, exist_ok=True)
            np.savetxt(out / "irregularity.csv", np.column_stack([x, v, np.zeros_like(v),
                       np.zeros_like(v)]), delimiter=",", comments="",
                       header="x_m,lateral_m,vertical_left_m,vertical_right_m", fmt="%.9e")
            fig = irregularity_figure(irr, {"lateral": (spectrum, v)},
                                      out / "irregularity.png") if plot else None
            summary = {"npts": int(v.size), "dx_m": dx, "rms_m": float(np.std(v)),
                       "max_m": float(np.max(np.abs(v))), "spectrum": spectrum}
            if as_json:
                _echo_json(summary)
                return
            typer.echo(f"{spectrum}: {v.size} points every {dx:g} m, rms "
                       f"{summary['rms_m'] * 1e3:.3f} mm, max {summary['max_m'] * 1e3:.3f} mm")
            typer.echo(f"wrote {out / 'irregularity.csv'}" + (f", {fig}" if fig else ""))
            return
        else:
            raise DerailError(f"--wave must be artificial, sine, irregularity or record, got "
                              f"{wave!r}")
        out.mkdir(parents=True, exist_ok=True)  # only once the input is known good
        np.savetxt(out / "excitation.csv", np.column_stack([th.time, th.disp, th.vel, th.acc]),
                   delimiter=",", comments="", header="time_s,disp_m,vel_m_s,acc_m_s2",
                   fmt="%.9e")
        fig = excitation_figure(th, out / "excitation.png") if plot else None
    except DerailError as exc:
        _fail(exc)
    except OSError as exc:
        _fail(f"cannot write to {out}: {exc.strerror or exc}")
    if as_json:
        _echo_json(summary)
        return
    s = th.summary()
    typer.echo(f"{th.name}: {s['npts']} points, dt {s['dt_s']:g} s, PGA {s['pga_m_s2']:.4g} "
               f"m/s^2, PGV {s['pgv_m_s']:.4g} m/s, PGD {s['pgd_m']:.4g} m")
    typer.echo(f"wrote {out / 'excitation.csv'}" + (f", {fig}" if fig else ""))


@app.command(short_help="Equivalent rail springs of the paper's 60 kg track.")
def rail(
    wheel_mass: Annotated[float, typer.Option(
        help="mass that moves laterally with the rail in tread contact, the wheel's half of "
             "the wheelset [kg]")] = 890.0,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON (strict: the rigid "
                                                         "support's infinite k_rz' is null)")]
    = False,
):
    """Equivalent rail springs of the paper's 60 kg rail track and their frequencies."""
    import math

    from .rail import RAIL_60KG

    if not (math.isfinite(wheel_mass) and 0 < wheel_mass <= 1e5):
        _fail(DerailError(f"--wheel-mass must be a mass in kg, > 0 and at most 1e5, got "
                          f"{wheel_mass}"))
    rep = RAIL_60KG.report(wheel_mass)
    if as_json:
        _echo_json(rep)
        return
    typer.echo("60 kg rail track (paper section 6), Hoshino's torsion solution:")
    typer.echo(f"  anti-tilt coefficient k_f      {rep['k_f_N']:12.4g} N m/(rad m)")
    typer.echo(f"  torsional compliance d         {rep['d_rad_per_Nm']:12.4g} rad/(N m)")
    typer.echo(f"  lateral spring k_ry            {rep['k_ry_N_m']:12.4g} N/m")
    typer.echo(f"  lateral damper c_ry            {rep['c_ry_Ns_m']:12.4g} N s/m")
    typer.echo(f"  rail alone, lateral            {rep['rail_alone_hz']:12.4g} Hz")
    typer.echo(f"  rail with the wheel's mass     {rep['with_wheel_hz']:12.4g} Hz")
    typer.echo(f"  k_ry, pad lifting (analysis)   {rep['k_ry_loaded_N_m']:12.4g} N/m at "
               f"Q = {rep['loaded_case_Q_N'] / 1e3:g} kN, P = {rep['loaded_case_P_N'] / 1e3:g} "
               "kN (the vehicle uses the linear k_ry)")


@app.command(short_help="Simulate a scenario to derailment; write HDF5.")
def run(
    scenario: Annotated[Path, typer.Argument(help="scenario TOML file")],
    output: Annotated[Path, typer.Option("-o", "--out", "--output",
                                         help="trajectory file (HDF5)")] = Path("results/run.h5"),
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
    overwrite: Annotated[bool, typer.Option(help="replace OUTPUT and its figure")] = False,
    quiet: Annotated[bool, typer.Option(help="no progress bar")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print a JSON summary")] = False,
):
    """Simulate a scenario to its end or to derailment; write the trajectory to HDF5."""
    from .simulate import build_model, load_scenario, simulate, static_equilibrium

    try:
        _refuse_overwrite([output] + ([output.with_suffix(".png")] if plot else []), overwrite)
        if duration is not None and not (duration > 0 and duration < 1e5):
            raise DerailError(f"--duration must be a number of seconds > 0, got {duration}")
        sets = _parse_sets(set_)
        if creep_method is not None:
            sets["track.creep_method"] = creep_method
        for key, v in (("period", structure_period), ("damping", structure_damping)):
            if v is not None:
                sets[f"structure.{key}"] = v
        sc = load_scenario(scenario, sets)
        if duration is not None:
            sc.data["duration"] = duration
        model = static_equilibrium(build_model(sc))
        t_end = float(sc.data["duration"])
        bar = None
        if not quiet and not as_json and t_end > 1.0 and sys.stderr.isatty():
            bar = typer.progressbar(length=1000, label="simulating", file=sys.stderr)
            bar.__enter__()
            state = {"done": 0}

            def progress(t, total):
                k = int(1000 * t / total)
                bar.update(k - state["done"])
                state["done"] = k
        else:
            progress = None
        try:
            res = simulate(sc, model=model, progress=progress)
        finally:
            if bar is not None:
                bar.__exit__(None, None, None)
        res.to_hdf5(output)
        fig = None
        if plot:
            from .plot import trajectory_figure

            fig = trajectory_figure(res, output.with_suffix(".png"))
    except KeyboardInterrupt:
        typer.echo("interrupted: no trajectory written (an interrupted run is not a result)",
                   err=True)
        raise typer.Exit(130) from None
    except DerailError as exc:
        _fail(exc)
    except OSError as exc:
        _fail(f"cannot write {output}: {exc.strerror or exc}")
    if as_json:
        _echo_json({"derailed": res.derailed, "derail_mode": res.derail_mode,
                    "rocking": res.derail_rocking, "derail_time_s": res.derail_time,
                    "derail_wheel": res.derail_wheel, "status": res.status,
                    "message": res.message, "output": str(output)})
    else:
        typer.echo(res.message)
        typer.echo(f"wrote {output}" + (f", {fig}" if fig else "")
                   + f" ({res.info['wall_s']:.2f} s wall)")
    if res.status not in (0, 1):
        raise typer.Exit(3)


@app.command(name="plot", short_help="Figures of a run (the paper's Figs. 11-13).")
def plot_cmd(
    trajectory: Annotated[Path, typer.Argument(help="trajectory file from derail run")],
    wheelset: Annotated[int | None, typer.Option(help="wheelset to show, 1 to 4 (1 the front, "
                                                      "as the paper counts)")] = None,
    output: Annotated[Path | None, typer.Option("-o", "--out", "--output",
                                                help="figure file")] = None,
    overwrite: Annotated[bool, typer.Option(help="replace the figure if it exists")] = False,
):
    """Figures of a run, like the paper's Figures 11 to 13."""
    from .plot import trajectory_figure
    from .simulate import read_result

    target = output or trajectory.with_suffix(".png")
    try:
        if wheelset is not None and not 1 <= wheelset <= 4:
            raise DerailError(f"--wheelset must be 1 to 4 (1 the front), got {wheelset}")
        res = read_result(trajectory)
        _refuse_overwrite([target], overwrite)
        fig = trajectory_figure(res, target, None if wheelset is None else wheelset - 1)
    except DerailError as exc:
        _fail(exc)
    except OSError as exc:
        _fail(f"cannot write {target}: {exc.strerror or exc}")
    typer.echo(f"wrote {fig}")


@app.command(name="limit-curve", short_help="Derailment-limit curve against frequency (Fig. 14).")
def limit_curve_cmd(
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
    workers: Annotated[int | None, typer.Option(help="local threads (default: all cores)")] = None,
    scheduler: Annotated[str | None, typer.Option(help="Dask scheduler tcp://HOST:PORT, or "
                                                       "'local' for a local cluster")] = None,
    out: Annotated[Path, typer.Option("-o", "--out", help="output folder")] = (
        DEFAULT_CURVE_OUT),
    compare: Annotated[list[Path] | None, typer.Option(
        metavar="FILE", help="another limit_curve.h5 to draw beside (repeatable)")] = None,
    quick: Annotated[bool, typer.Option(help="coarse curve: 1.0, 1.5, 2.0 Hz to 10 mm, into "
                                             f"{QUICK_CURVE_OUT} by default")] = False,
    fresh: Annotated[bool, typer.Option(help="start over: replace OUT/limit_curve.h5 even if "
                                             "it holds other inputs")] = False,
    quiet: Annotated[bool, typer.Option(help="no progress bar")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print the curve as JSON")] = False,
):
    """Derailment-limit curve: per frequency the smallest derailing amplitude (Figure 14)."""
    import time as _t

    from . import limit as lc
    from .plot import limit_curve_figure

    if quick and out == DEFAULT_CURVE_OUT:
        out = QUICK_CURVE_OUT  # a first look never replaces the full curve
    path = out / "limit_curve.h5"
    try:
        freqs = lc.parse_frequencies("1.0,1.5,2.0" if quick else frequencies)
        opts = lc.CurveOptions(
            frequencies=freqs, amp_min=amp_min, amp_max=amp_max,
            tol=1e-2 if quick else tol, wave=wave, speed_kmh=speed, guard=guard,
            vertical_ratio=vertical_ratio, model=model, creep_method=creep_method,
            criterion=criterion, grid_amplitudes=_amplitudes(grid),
            check_monotonic=not quick, search=search, chain=chain, qp_limit=qp_limit,
            scenario={"vehicle": {"name": vehicle},
                      "track": {"wheel": wheel, "rail": rail}})
        # every input is checked before any output, progress bar or run
        opts.validated()
        if workers is not None and workers < 1:
            raise DerailError(f"--workers must be 1 or more, got {workers}")
        lc.check_scheduler(scheduler)
        others = {}
        for c in compare or []:
            doc = lc.read_curve(c)
            others[_curve_label(doc["options"], c)] = doc["points"]
        out.mkdir(parents=True, exist_ok=True)
        t0 = _t.perf_counter()
        with _CurveProgress(len(freqs), enabled=not (as_json or quiet)) as bar:
            points = lc.limit_curve(opts, path, workers=workers, scheduler=scheduler,
                                    progress=bar.update, resume=not fresh)
        lc.to_csv(points, out / "limit_curve.csv")
        fig = limit_curve_figure(
            points, out / "limit_curve.png", others=others,
            title=(f"derailment limit: {vehicle}, {wheel} wheel on {rail} rail, {wave} wave, "
                   f"{speed:g} km/h, {_curve_label(dataclasses.asdict(opts), None)}"))
        wall = _t.perf_counter() - t0
    except KeyboardInterrupt:
        _interrupted_curve(path)
    except DerailError as exc:
        _fail(exc)
    except OSError as exc:
        _fail(f"cannot write to {out}: {exc.strerror or exc}")
    if as_json:
        _echo_json({k: [p[k] for p in points] for k in ("frequency_hz", "limit_amplitude_m",
                                                         "mode", "rocking")})
        return
    _curve_table(points)
    typer.echo(f"wrote {path}, {out / 'limit_curve.csv'}, {fig} ({wall:.1f} s)")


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
    workers: Annotated[int | None, typer.Option(help="threads (default: all cores)")] = None,
    quiet: Annotated[bool, typer.Option(help="no progress bar")] = False,
    out: Annotated[Path, typer.Option("-o", "--out", help="output folder")] = (
        Path("results/mounting")),
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
):
    """Single-wheelset flange mounting under ramped loads (the paper's Figures 8 to 10)."""
    from . import mounting as mt
    from .limit import parse_frequencies
    from .plot import mounting_figures

    try:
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
        out.mkdir(parents=True, exist_ok=True)
        with _CurveProgress(len(angles) * len(mu_list), enabled=not (quiet or as_json),
                            label="mounting cases") as bar:
            recs = mt.sweep(angles, mu_list, workers=workers, out=out / "mounting.h5",
                            speed_kmh=speed, creep_method=creep_method,
                            progress=lambda d, n: bar.update(d, n, f"{d} of {n} cases"))
        figs = mounting_figures(recs, out) if len(recs) > 1 else []
    except DerailError as exc:
        _fail(exc)
    except (ValueError, OSError) as exc:
        _fail(exc)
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


from .cli_studies import register  # noqa: E402  (paper, the seismic studies, modes)

register(app)


def main() -> None:
    try:
        app()
    except KeyboardInterrupt:
        typer.echo("interrupted", err=True)
        sys.exit(130)
    except Exception as exc:  # an error we did not foresee: one line, the traceback on ask
        if _DEBUG["on"]:
            raise
        typer.echo(f"error: unexpected {type(exc).__name__}: {exc} (rerun with derail --debug "
                   "... for the traceback, and please report it)", err=True)
        sys.exit(1)


if __name__ == "__main__":
    main()
