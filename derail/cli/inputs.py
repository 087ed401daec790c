"""Commands that look at one input: a contact patch's creep forces, the geometry tables,
a track input, the rail's springs."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from derail.errors import DerailError

from ._app import app
from .util import _echo_json, _fail, _finite_json, _refuse_overwrite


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
    out: Annotated[Path | None, typer.Option("-o", "--out", help="also write the result "
                                             "as JSON to this file")] = None,
    overwrite: Annotated[bool, typer.Option(help="replace OUT if it exists")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON line")] = False,
):
    """Creep forces on one elliptic contact patch (Kalker's simplified theory)."""
    from derail.contact.creep import creep_force
    from derail.contact.materials import STEEL

    shear_modulus = STEEL.shear_modulus if shear_modulus is None else shear_modulus
    poisson = STEEL.poisson if poisson is None else poisson
    try:
        if out is not None:
            _refuse_overwrite([out], overwrite)
        r = creep_force(a, b, normal_force, mu, xi=xi, eta=eta, phi=phi,
                        shear_modulus=shear_modulus, poisson=poisson, method=method, grid=grid)
        _write_json(out, r.as_json())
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
    wheel: Annotated[str | None, typer.Option(
        help="wheel profile: name or file; default: the default car's (shinkansen)")] = None,
    rail: Annotated[str | None, typer.Option(
        help="rail profile: name or file; default: the default car's track (jis60)")] = None,
    inclination: Annotated[float | None, typer.Option(
        help="rail inclination as a slope (0.025 = 1:40); 0 for pre-canted files; default: "
             "the default track's")] = None,
    gauge: Annotated[float | None, typer.Option(
        help="track gauge [m]; default: the default track's")] = None,
    back_to_back: Annotated[float | None, typer.Option(
        help="flange-back distance [m]; default: the default track's")] = None,
    wheel_radius: Annotated[float | None, typer.Option(
        help="nominal rolling radius r0 [m]; default: the default car's")] = None,
    step: Annotated[float | None, typer.Option(
        help="table step in y_wr [m]; default: the scenario default's")] = None,
    out: Annotated[Path, typer.Option("-o", "--out", help="output folder")] = (
        Path("results/geometry")),
    plot: Annotated[bool, typer.Option(help="write the figure")] = True,
    overwrite: Annotated[bool, typer.Option(help="replace the files in OUT if they exist")] = (
        False),
    as_json: Annotated[bool, typer.Option("--json", help="print the tables as JSON")] = False,
):
    """Contact geometry tables for a wheel/rail pair: HDF5, CSV and a figure. Every input not
    given is the default car's on its own track, as a run of the default scenario builds
    them (so the numbers printed are the ones the runs use)."""
    import dataclasses

    from derail.contact.geometry import contact_tables
    from derail.run.assembly import track_setup

    try:
        given = {"wheel": wheel, "rail": rail, "inclination": inclination, "gauge": gauge,
                 "back_to_back": back_to_back, "wheel_radius": wheel_radius, "step": step}
        setup = dataclasses.replace(track_setup(),
                                    **{k: v for k, v in given.items() if v is not None})
        files = [out / "geometry.h5", out / "geometry.csv"] + (
            [out / "geometry.png"] if plot else [])
        _refuse_overwrite(files, overwrite)
        tables = contact_tables(setup)
        out.mkdir(parents=True, exist_ok=True)
        tables.to_hdf5(out / "geometry.h5")
        tables.to_csv(out / "geometry.csv")
        fig = None
        if plot:
            from derail.plot.input_figures import geometry_figure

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
    typer.echo(f"{setup.wheel} on {setup.rail}, inclination {setup.inclination:g}, gauge "
               f"{setup.gauge:g} m, back-to-back {setup.back_to_back:g} m, wheel radius "
               f"{setup.wheel_radius:g} m")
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
    from derail.track import excitation as ex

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
        from derail.track.structure import deck_motion

        th = deck_motion(th, *structure)
        summary.update(deck_pga_m_s2=th.summary()["pga_m_s2"], deck_pgd_m=th.summary()["pgd_m"])
    return th, summary


@app.command(short_help="Preview a track input: history, spectrum, figure.")
def excitation(
    record: Annotated[Path | None, typer.Option(
        help="ground-motion record: PEER .AT2, K-NET/KiK-net ASCII or CSV, or a bundled "
             "record's name (kobe-ns; `derail records` lists them)")] = None,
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
    overwrite: Annotated[bool, typer.Option(help="replace the files in OUT if they exist")] = (
        False),
    as_json: Annotated[bool, typer.Option("--json", help="print a JSON summary")] = False,
):
    """Preview a track input: time history and spectrum (figure, CSV, JSON summary)."""
    import numpy as np

    from derail.io import write_csv
    from derail.plot.input_figures import excitation_figure, irregularity_figure
    from derail.track import excitation as ex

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
            from derail.track.irregularity import synthesize

            x, v, slope = synthesize(spectrum, length, dx, (min_wavelength, max_wavelength),
                                     seed)
            from derail.track.irregularity import Irregularity

            irr = Irregularity(dx, v, np.zeros_like(v), np.zeros_like(v), slope)
            _refuse_overwrite([out / "irregularity.csv"]
                              + ([out / "irregularity.png"] if plot else []), overwrite)
            out.mkdir(parents=True, exist_ok=True)
            write_csv(out / "irregularity.csv",
                      ["x_m", "lateral_m", "vertical_left_m", "vertical_right_m"],
                      np.column_stack([x, v, np.zeros_like(v), np.zeros_like(v)]), fmt="%.9e")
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
        _refuse_overwrite([out / "excitation.csv"] + ([out / "excitation.png"] if plot else []),
                          overwrite)
        out.mkdir(parents=True, exist_ok=True)  # only once the input is known good
        write_csv(out / "excitation.csv", ["time_s", "disp_m", "vel_m_s", "acc_m_s2"],
                  np.column_stack([th.time, th.disp, th.vel, th.acc]), fmt="%.9e")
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
    out: Annotated[Path | None, typer.Option("-o", "--out", help="also write the report as "
                                             "JSON to this file")] = None,
    overwrite: Annotated[bool, typer.Option(help="replace OUT if it exists")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON (strict: the rigid "
                                                         "support's infinite k_rz' is null)")]
    = False,
):
    """Equivalent rail springs of the paper's 60 kg rail track and their frequencies."""
    import math

    from derail.track.rail import RAIL_60KG

    if not (math.isfinite(wheel_mass) and 0 < wheel_mass <= 1e5):
        _fail(DerailError(f"--wheel-mass must be a mass in kg, > 0 and at most 1e5, got "
                          f"{wheel_mass}"))
    rep = RAIL_60KG.report(wheel_mass)
    try:
        if out is not None:
            _refuse_overwrite([out], overwrite)
        _write_json(out, rep)
    except DerailError as exc:
        _fail(exc)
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


def _write_json(path, doc) -> None:
    """``doc`` as strict JSON into ``path`` (nothing if None), written whole or not at all."""
    if path is None:
        return

    from derail.io import write_text

    text = json.dumps(_finite_json(doc), allow_nan=False, indent=1) + "\n"
    try:
        write_text(path, text)
    except OSError as exc:
        raise DerailError(f"cannot write {path}: {exc.strerror or exc}") from None


@app.command(short_help="The bundled earthquake records and their provenance.")
def records(
    as_json: Annotated[bool, typer.Option("--json", help="print the list as JSON")] = False,
):
    """The ground-motion records the package ships: their short names (which every command
    that takes a record accepts, as it accepts their file names), components and sources."""
    from derail.track.excitation import bundled_records

    try:
        cat = bundled_records()
    except DerailError as exc:
        _fail(exc)
    if as_json:
        _echo_json({name: {k: (str(v) if isinstance(v, Path) else v) for k, v in e.items()}
                    for name, e in cat.items()})
        return
    for name, e in cat.items():
        alias = f" (also {', '.join(e['aliases'])})" if e.get("aliases") else ""
        typer.echo(f"{name}{alias}: {e['event']}, {e['station']}, {e['component']}")
        typer.echo(f"    file {Path(e['file']).name}; {e['source']}")


@app.command(short_help="The bundled vehicles: what each car is and its description.")
def vehicles(
    as_json: Annotated[bool, typer.Option("--json", help="print the list as JSON")] = False,
):
    """The cars the package ships (data/vehicles; every command that takes --vehicle accepts
    their names, or a TOML file of one's own): the representative car, its model-form
    variants and the inferred cars, each with its description. docs/vehicles.md says which
    to use for what."""
    from derail.vehicle.parameters import bundled_vehicles

    try:
        cars = bundled_vehicles()
    except DerailError as exc:
        _fail(exc)
    if as_json:
        _echo_json({name: {"label": label, "description": text}
                    for name, (label, text) in cars.items()})
        return
    for name, (label, text) in cars.items():
        typer.echo(f"{name} ({label})")
        typer.echo(f"    {text}")


@app.command(short_help="Where derail keeps its caches; --clear empties them.")
def cache(
    clear: Annotated[bool, typer.Option(help="remove the cached contact and creep tables and "
                                             "compiled kernels (they are made again when "
                                             "needed)")]
    = False,
):
    """derail's caches: the contact-geometry and creep-force tables (DERAIL_CACHE_DIR,
    default ~/.cache/derail) and the compiled kernels (NUMBA_CACHE_DIR, default the kernels'
    __pycache__ or ~/.cache/derail/numba). All are rebuilt when needed."""
    import shutil

    from derail.contact.geometry import cache_dir
    from derail.kernels._cache import folder as kernel_folder

    numba_dir = Path(kernel_folder()).parent
    places = [("contact tables", cache_dir(), "geometry-*.h5"),
              ("creep tables", cache_dir(), "creep-*.npy"),
              ("compiled kernels", numba_dir, "derail-*")]
    for what, folder, pattern in places:
        if not str(folder) or not folder.is_dir():
            typer.echo(f"{what}: {folder or '(none)'} (empty)")
            continue
        items = sorted(folder.glob(pattern))
        size = sum(f.stat().st_size for p in items for f in ([p] if p.is_file()
                                                             else p.rglob("*")) if f.is_file())
        typer.echo(f"{what}: {folder} ({len(items)} entries, {size / 2**20:.1f} MiB)")
        if clear:
            for p in items:
                try:
                    shutil.rmtree(p) if p.is_dir() else p.unlink()
                except OSError as exc:
                    _fail(f"cannot remove {p}: {exc.strerror or exc}")
            typer.echo(f"  cleared {len(items)} entries")
