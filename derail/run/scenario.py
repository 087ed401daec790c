"""Scenarios: TOML files (examples in ``data/scenarios/``) or dicts of the same shape, merged
over DEFAULTS, checked for unknown keys and bad values, and the track inputs they describe
(shaking in time, irregularity in space)."""

from __future__ import annotations

import copy
import dataclasses
import math
import os
from pathlib import Path

import numpy as np

from derail._data import DATA
from derail.constants import GRAVITY
from derail.errors import InputError, finite_number
from derail.io import named_file, read_toml
from derail.kernels import layout as L
from derail.track import off_rail
from derail.track.curve import CURVE_KEYS, curve_of

SCENARIO_DIR = DATA / "scenarios"

DEFAULTS = {
    "name": "",
    "duration": 5.0,
    "speed_kmh": 200.0,
    "vehicle": {"name": "shinkansen", "overrides": {}},
    "track": {"wheel": "shinkansen", "rail": "jis60", "inclination": 0.025, "gauge": 1.435,
              "back_to_back": 1.360, "friction": 0.25, "table_step": 2e-5,
              "creep_method": "fastsim",
              "rail_parameters": {}, "guard": {"enabled": False},
              # after a derailment (solver.after_derailment > 0; derail.track.off_rail):
              # the bed and the rail head's faces a wheel meets, and the offset from the
              # track a wheelset may reach (0: none given)
              "bed": {}, "faces": {}, "containment_offset": 0.0},
    "excitation": {"lateral": {"type": "none"}, "vertical": {"type": "none"}},
    "irregularity": {},
    # L-shaped guides on the axle boxes (derail.track.off_rail.Guides)
    "guides": {"enabled": False},
    "solver": {"dt_tread": 1e-3, "fine_steps": 3, "fine_step_rule": "stability",
               "contact_steps": 2,
               "output_dt": 1e-3,
               "stop_on_derailment": True, "grid": 10, "grid_rule": "elongated",
               "creep_forces": "table",  # or "grid": the grid summed per patch
               # normal_tolerance: of P / cos(gamma); 100 times below the N error the flange
               # grid makes through T tan(gamma) (0.017 mu N, docs/contact.md; docs/model.md)
               "slender_strips": 6, "normal_tolerance": 1e-4,
               "two_point_floor": 2e-5,
               # seconds the run goes on after a derailment (0: it stops there)
               "after_derailment": 0.0},
    "external": {},
    "derailment": {"criterion": "direct"},
    # a viaduct deck between the ground and the track (derail.track.structure): period 0 = none
    "structure": {"period": 0.0, "damping": 0.05, "vertical_period": 0.0},
}
#: the fastest a rail vehicle has run (574.8 km/h, TGV V150, 2007), rounded up: above it a
#: speed is a typo, not a study
MAX_SPEED_KMH = 600.0
#: FASTSIM elements per axis: the coarsest grid measured is 5 x 5 (13.9 % of mu N in the worst
#: spin case, docs/contact.md), the reference 400 x 400; outside, the creep force is not
#: resolved (0 makes every creep force zero) or costs without a gain
GRID_RANGE = (5, 400)
#: samples per period a wave table needs: linear interpolation of a sine sampled n times a
#: period errs by at most (pi / n)^2 / 2 of its amplitude, 1.2 % at 20
WAVE_SAMPLES_PER_PERIOD = 20
#: the finest sampling of a wave [s]: it resolves waves up to 50 kHz at 20 samples a period,
#: far above any track motion (a finer one only fills the memory: 1e-12 s asked for terabytes)
MIN_WAVE_DT = 1e-6
#: tables whose keys are free (names of vehicle values, rail parameters): replaced whole
OPAQUE = ("overrides", "rail_parameters")


def merge(base: dict, over: dict) -> dict:
    """A deep copy of ``base`` with ``over`` merged in: nested tables merge key by key, other
    values (and the OPAQUE tables) replace."""
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict) and k not in OPAQUE:
            out[k] = merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def kmh_to_m_s(speed_kmh: float) -> float:
    """km/h to m/s."""
    return float(speed_kmh) / 3.6


@dataclasses.dataclass
class Scenario:
    data: dict
    path: str = ""

    @property
    def base_dir(self) -> Path:
        """The folder the scenario's relative file names are read from (its file's, else here)."""
        return Path(self.path).parent if self.path else Path.cwd()

    def get(self, dotted: str):
        """The value at a dotted key (``solver.dt_tread``)."""
        node = self.data
        for part in dotted.split("."):
            node = node[part]
        return node


def bundled_scenarios() -> list[str]:
    """The names of the scenarios the package ships (``data/scenarios/NAME.toml``)."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.toml"))


def load_scenario(spec, overrides: dict | None = None) -> Scenario:
    """A scenario, checked, with every default filled in.

    Parameters
    ----------
    spec : str, Path, dict or Scenario
        A TOML file, a bundled scenario's name (``data/scenarios/NAME.toml``) or a dict of
        the same sections.
    overrides : dict, optional
        Dotted keys to values (``{"solver.dt_tread": 5e-4}``), applied after the file.

    Returns
    -------
    Scenario
        ``.data``: the scenario as a dict (SI units; speed in km/h, as its key says).

    Raises
    ------
    InputError
        An unknown key or section, a value out of range (named with file and key).

    Examples
    --------
    >>> from derail import load_scenario
    >>> load_scenario("kobe_200kmh", {"speed_kmh": 150.0}).data["speed_kmh"]
    150.0
    """
    if isinstance(spec, Scenario):
        sc = Scenario(copy.deepcopy(spec.data), spec.path)
    elif isinstance(spec, dict):  # the API's dict: the same checks as a file's
        _check_top(spec, None)
        sc = Scenario(merge(DEFAULTS, spec))
    else:
        path = named_file(spec, SCENARIO_DIR)
        if not path.exists():
            raise InputError("no such scenario file, nor a bundled scenario of that name "
                             f"(bundled: {', '.join(bundled_scenarios())})", path=str(spec))
        raw = read_toml(path, "no such scenario file")
        _check_top(raw, str(path))
        sc = Scenario(merge(DEFAULTS, raw), str(path))
    for key, value in (overrides or {}).items():
        head, _, rest = str(key).partition(".")
        if head == "vehicle" and "." in rest:  # vehicle.car_body.cg_height: a vehicle value
            sc.data["vehicle"]["overrides"] = {**(sc.data["vehicle"].get("overrides") or {}),
                                               rest: value}
            continue
        _check_override(key)
        node = sc.data
        parts = key.split(".")
        for p in parts[:-1]:
            if not isinstance(node.get(p), dict):
                raise InputError(f"`overrides` {key}: the scenario has no section "
                                 f"{key.rsplit('.', 1)[0]!r}")
            node = node[p]
        node[parts[-1]] = value
    _validate(sc)
    return sc


def _check_top(raw: dict, where) -> None:
    unknown = set(raw) - set(DEFAULTS)
    if unknown:
        raise InputError(f"unknown top-level keys {sorted(unknown)}; expected "
                         f"{sorted(DEFAULTS)}", path=where)
    for k, v in raw.items():
        if isinstance(DEFAULTS[k], dict) and not isinstance(v, dict):
            raise InputError(f"[{k}] must be a table, got {v!r}", path=where)


#: the scenario's switches: a boolean only (a string "false" would be taken as true)
BOOLEANS = ("track.guard.enabled", "solver.stop_on_derailment", "guides.enabled")
#: the scenario's other numbers (key, lower bound, bound excluded)
NUMBERS = (("track.inclination", 0.0, False), ("track.gauge", 0.0, True),
           ("track.back_to_back", 0.0, True), ("track.table_step", 0.0, True),
           ("solver.normal_tolerance", 0.0, True), ("solver.two_point_floor", 0.0, False),
           ("solver.after_derailment", 0.0, False), ("track.containment_offset", 0.0, False),
           ("duration", 0.0, True))
#: s: the shortest coarse step taken (a run of seconds at 1e-8 s is already hours)
MIN_STEP_S = 1e-8
#: the most coarse steps of one call of the run loop, which is handed whole records and
#: answers a signal between its calls: MAX_CALL_STEPS, and fewer where a step costs more,
#: its Q/P held over 15 ms taking a minimum over QP_HOLD / dt values a wheel
#: (MAX_CALL_HOLD_VALUES of them per call): 0.1-0.7 s of wall time a call
MAX_CALL_STEPS = 10_000
MAX_CALL_HOLD_VALUES = 20_000_000


def steps_per_call(dt: float) -> int:
    """The most coarse steps of ``dt`` one call of the run loop takes."""
    hold = max(1, int(round(L.QP_HOLD / dt)))
    return max(1, min(MAX_CALL_STEPS, MAX_CALL_HOLD_VALUES // hold))


#: upper bounds of some of them (key: (bound, unit, why))
UPPER = {"solver.after_derailment": (60.0, "s", "the car is on the bed or on its side well "
                                                 "within a minute"),
         "track.containment_offset": (20.0, "m", "a parapet or the next track is a few metres "
                                                 "away"),
         "duration": (1e5, "s", "a day of simulated time, 1e8 steps of the default 1 ms: a "
                                "typo rather than a study")}
#: names of files or of the package's data: text only
TEXTS = ("name", "vehicle.name", "track.wheel", "track.rail")

ALLOWED = {
    "vehicle": {"name", "file", "overrides"},
    "track": {"wheel", "rail", "inclination", "gauge", "back_to_back", "friction", "table_step",
              "rail_parameters", "guard", "creep_method", "bed", "faces",
              "containment_offset", "curve"},
    "excitation": {"lateral", "vertical", "apparent_velocity"},
    "excitation.lateral": {"type", "amplitude", "frequency", "t_start", "dt", "file",
                           "highpass_hz", "window", "scale_pga", "scale_pgd", "factor",
                           "polarity"},
    "irregularity": {"lateral", "vertical", "cross_level", "seed", "band", "dx", "file",
                     "fade_in_m"},
    "solver": {"dt_tread", "fine_steps", "fine_step_rule", "contact_steps", "output_dt",
               "creep_forces", "stop_on_derailment", "grid", "grid_rule", "slender_strips",
               "normal_tolerance", "two_point_floor", "after_derailment"},
}
ALLOWED["excitation.vertical"] = ALLOWED["excitation.lateral"]


def _check_override(key: str) -> None:
    """An override's key (``--set KEY=VALUE``) names a key a scenario may have: a typo is the
    override's error, not the scenario file's."""
    section, _, leaf = str(key).rpartition(".")
    if not section and leaf not in DEFAULTS:
        raise InputError(f"`overrides` {key}: no such scenario key; expected one of "
                         f"{sorted(DEFAULTS)} or SECTION.KEY")
    if section in ALLOWED and leaf not in ALLOWED[section]:
        raise InputError(f"`overrides` {key}: [{section}] has no key {leaf!r}; expected one of "
                         f"{sorted(ALLOWED[section])}")
    top = section.split(".")[0]
    if section and top not in DEFAULTS:
        raise InputError(f"`overrides` {key}: the scenario has no section {top!r}; expected one "
                         f"of {sorted(k for k in DEFAULTS if isinstance(DEFAULTS[k], dict))}")
ALLOWED.update({"derailment": {"criterion"}, "track.curve": set(CURVE_KEYS),
                "structure": {"period", "damping", "vertical_period"}})
#: the tables a derailed wheel meets, one per dataclass of derail.track.off_rail (its keys)
OFF_RAIL_TABLES = (("track.bed", off_rail.Bed), ("track.faces", off_rail.Faces),
                   ("guides", off_rail.Guides))
ALLOWED.update({section: off_rail.keys(cls) for section, cls in OFF_RAIL_TABLES})


def _check_keys(sc: Scenario) -> None:
    """A misspelt key would be ignored and the run silently use a default: refuse it."""
    for section, allowed in ALLOWED.items():
        try:
            node = sc.get(section)
        except KeyError:
            continue
        if not isinstance(node, dict):
            raise InputError(f"[{section}] must be a table", path=sc.path or None)
        unknown = sorted(set(node) - allowed)
        if unknown:
            raise InputError(f"[{section}] has unknown keys {unknown}; expected some of "
                             f"{sorted(allowed)}", path=sc.path or None)


def _plausible(sc: Scenario) -> None:
    """Values a scenario may hold but the field does not use: said, not refused."""
    from derail.errors import implausible

    mu = _leaf(sc, "track.friction")
    if isinstance(mu, int | float) and not isinstance(mu, bool) and mu > 1.0:
        implausible("track.friction", mu, "0.1 to 0.6 for steel on steel")
    from derail.track.excitation import wave_plausible

    if _leaf(sc, "solver.stop_on_derailment") is False and not _leaf(
            sc, "solver.after_derailment"):
        import warnings

        from derail.errors import PlausibilityWarning

        warnings.warn("solver.stop_on_derailment = false with solver.after_derailment = 0: the "
                      "run goes on past its derailment on the contact tables alone, which do "
                      "not hold a wheel past its rail (it floats where it would fall); give "
                      "solver.after_derailment to go on with the contact past the tables "
                      "(docs/post-derailment.md)", PlausibilityWarning, stacklevel=3)

    def number(v):
        return isinstance(v, int | float) and not isinstance(v, bool)

    for side in ("lateral", "vertical"):
        ex = sc.data.get("excitation", {}).get(side) or {}
        a = ex.get("amplitude")
        if number(a) and abs(a) > 1.0:
            implausible(f"excitation.{side}.amplitude", a, "up to a few hundred mm",
                        f"amplitudes are in metres: did you mean {a / 1000:g} m?")
        f = ex.get("frequency")
        if ex.get("type") in ("sine", "artificial") and number(f) and f > 0:
            wave_plausible(f"excitation.{side}.frequency", f, a if number(a) else None)


def _leaf(sc: Scenario, key: str):
    try:
        return sc.get(key)
    except (KeyError, TypeError):
        return None


def _check_steps(dt: float, output_dt: float, where) -> None:
    """The coarse step and the records' interval: a step not so small that a run takes years,
    records a whole number of steps apart, and no more of them between two records than one
    call of the run loop takes (it answers a signal between calls)."""
    if dt < MIN_STEP_S:
        raise InputError(f"solver.dt_tread must be at least {MIN_STEP_S:g} s (the default is "
                         f"1e-3; a run of seconds at {dt:g} s would take years), got {dt:g}",
                         path=where)
    ratio = output_dt / dt
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise InputError("solver.output_dt must be a whole multiple of solver.dt_tread",
                         path=where)
    most = steps_per_call(dt)
    if round(ratio) > most:
        raise InputError(f"solver.output_dt / solver.dt_tread = {round(ratio)} steps between "
                         f"two records; at most {most} at this step (a run answers Ctrl-C "
                         f"between records): solver.output_dt at most {most * dt:.3g} s",
                         path=where)


def _validate(sc: Scenario) -> None:
    d = sc.data
    where = sc.path or None
    _check_keys(sc)

    def num(key, lo=0.0, strict=True):
        v = sc.get(key)
        if not finite_number(v):
            raise InputError(f"{key} must be a number, got {v!r}", path=where)
        if (v <= lo) if strict else (v < lo):
            raise InputError(f"{key} must be {'>' if strict else '>='} {lo}, got {v}",
                             path=where)
        return float(v)

    def choice(key, allowed):
        v = sc.get(key)
        if v not in allowed:
            raise InputError(f"{key} must be one of {', '.join(allowed)}, got {v!r}", path=where)

    for key in BOOLEANS:
        v = _leaf(sc, key)
        if v is not None and not isinstance(v, bool):
            raise InputError(f"{key} must be true or false, got {v!r}", path=where)
    for key, lo, strict in NUMBERS:
        if _leaf(sc, key) is not None:
            v = num(key, lo, strict)
            top, unit, why = UPPER.get(key, (math.inf, "", ""))
            if v > top:
                raise InputError(f"{key} must be at most {top:g} {unit} ({why}), got {v:g}",
                                 path=where)
    for key in TEXTS:
        v = _leaf(sc, key)
        if v is not None and not isinstance(v, str | os.PathLike):
            raise InputError(f"{key} must be a name or a file path (text), got {v!r}",
                             path=where)
    from derail.vehicle.parameters import check_value

    for k, v in (d["vehicle"].get("overrides") or {}).items():
        check_value(k, v, where, f"vehicle.overrides.{k}")  # as the file's own values
    _plausible(sc)
    num("speed_kmh")
    num("track.friction", strict=False)
    _check_steps(num("solver.dt_tread"), num("solver.output_dt"), where)
    for key in ("fine_steps", "contact_steps"):
        fs = d["solver"][key]
        if not isinstance(fs, int) or isinstance(fs, bool) or not 1 <= fs <= 100:
            raise InputError(f"solver.{key} must be an integer from 1 to 100, got {fs!r}",
                             path=where)
    choice("track.creep_method", L.VEHICLE_CREEP_METHODS)
    choice("solver.grid_rule", L.GRID_RULE_NAMES)
    choice("solver.creep_forces", L.CREEP_FORCE_NAMES)
    choice("solver.fine_step_rule", L.FINE_RULE_NAMES)
    ss = d["solver"]["slender_strips"]
    if not isinstance(ss, int) or isinstance(ss, bool) or not 0 <= ss <= 400:
        raise InputError(f"solver.slender_strips must be an integer from 0 (the base grid's) "
                         f"to 400, got {ss!r}", path=where)
    choice("derailment.criterion", L.CRITERION_NAMES)
    off_rail_tables(sc)
    _numerical(sc)
    _check_irregularity(sc)
    curve_of(d["track"], where)  # [track.curve]
    from derail.track.structure import check_structure

    st = d.get("structure") or {}
    label = f"{sc.path or 'scenario'} [structure]"
    check_structure(st.get("period", 0.0), st.get("damping", 0.05), label)
    check_structure(st.get("vertical_period", 0.0), st.get("damping", 0.05), label)
    for side in ("lateral", "vertical"):
        ex = d["excitation"].get(side, {"type": "none"})
        if ex.get("type", "none") not in ("none", "sine", "artificial", "record"):
            raise InputError(f"excitation.{side}.type must be none, sine, artificial or record,"
                             f" got {ex.get('type')!r}", path=where)
        for key in ("amplitude", "frequency", "t_start", "dt", "highpass_hz", "scale_pga",
                    "scale_pgd", "factor"):
            if key in ex and ex[key] is not None:
                v = ex[key]
                if not finite_number(v):
                    raise InputError(f"excitation.{side}.{key} must be a finite number, got "
                                     f"{v!r}", path=where)
        win = ex.get("window")
        if win is not None and not (isinstance(win, list) and len(win) == 2 and all(
                isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)
                for x in win) and 0 <= win[0] < win[1]):
            raise InputError(f"excitation.{side}.window must be [start, end] in seconds of "
                             f"the record, 0 <= start < end, got {win!r}", path=where)
        pol = ex.get("polarity", 1)
        if isinstance(pol, bool) or pol not in (1, -1):
            raise InputError(f"excitation.{side}.polarity must be 1 or -1 (the sign of the "
                             f"record's component along the track's axis), got {pol!r}",
                             path=where)


def off_rail_tables(sc: Scenario) -> tuple:
    """(Bed, Faces, Guides) of ``derail.track.off_rail`` from the scenario's tables (their
    keys checked by ``_check_keys``; a bad value named with the file)."""
    try:
        return tuple(cls(**(_leaf(sc, section) or {})) for section, cls in OFF_RAIL_TABLES)
    except InputError as exc:
        raise InputError(str(exc), path=sc.path or None) from None


def _check_irregularity(sc: Scenario) -> None:
    """The irregularity's seed a whole number, its band two wavelengths and its sampling a
    length (each named with what is valid)."""
    irr, where = sc.data.get("irregularity") or {}, sc.path or None
    seed = irr.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InputError(f"irregularity.seed must be a whole number >= 0, got {seed!r}",
                         path=where)
    band = irr.get("band", [2.0, 100.0])
    if not (isinstance(band, list | tuple) and len(band) == 2 and all(
            isinstance(x, int | float) and not isinstance(x, bool) and x > 0 for x in band)
            and band[0] < band[1]):
        raise InputError(f"irregularity.band must be [shortest, longest] wavelength in m, "
                         f"0 < shortest < longest, got {band!r}", path=where)
    for key, default in (("dx", 0.05), ("fade_in_m", 20.0)):
        v = irr.get(key, default)
        if not (finite_number(v) and v > 0):
            raise InputError(f"irregularity.{key} must be a length > 0 m, got {v!r}",
                             path=where)


def _numerical(sc: Scenario) -> None:
    """Numerical settings only within what they must resolve (a setting outside changes the
    answer while the run reports success): the speed within the model's validity, the FASTSIM
    grid within GRID_RANGE, a wave's sampling against its own frequency. The step against
    the rail's mode is checked where the rail is known (``assembly.check_step``)."""
    d, where = sc.data, sc.path or None
    v = d["speed_kmh"]
    if v > MAX_SPEED_KMH:
        raise InputError(f"speed_kmh must be at most {MAX_SPEED_KMH:g} km/h (the fastest rail "
                         f"run, 574.8 km/h, rounded up), got {v:g}", path=where)
    grid = d["solver"]["grid"]
    cells = grid if isinstance(grid, list) else [grid]
    lo, hi = GRID_RANGE
    if (len(cells) not in (1, 2) or any(isinstance(c, bool) or not isinstance(c, int)
                                         or not lo <= c <= hi for c in cells)):
        raise InputError(f"solver.grid must be a whole number of FASTSIM elements per axis, "
                         f"or [strips, elements], each from {lo} to {hi} (5 x 5 errs by up to "
                         f"14 % of mu N, docs/contact.md), got {grid!r}", path=where)
    span = float(d["duration"]) + 1.0
    for side in ("lateral", "vertical"):
        ex = d["excitation"].get(side) or {}
        if ex.get("type") not in ("sine", "artificial"):
            continue
        f, dt = ex.get("frequency"), ex.get("dt", 1e-3)
        if not isinstance(f, int | float) or isinstance(f, bool) or not f > 0:
            raise InputError(f"excitation.{side}.frequency must be > 0 Hz, got {f!r}",
                             path=where)
        if not (finite_number(dt) and dt > 0):
            raise InputError(f"excitation.{side}.dt must be > 0 s, got {dt!r}", path=where)
        most = 1.0 / (WAVE_SAMPLES_PER_PERIOD * f)
        if dt > most:
            raise InputError(f"excitation.{side}.dt = {dt:g} s samples the {f:g} Hz wave "
                             f"{1.0 / (dt * f):.3g} times a period; it needs at least "
                             f"{WAVE_SAMPLES_PER_PERIOD} (dt <= {most:.3g} s; default 0.001)",
                             path=where)
        if dt < MIN_WAVE_DT:
            raise InputError(f"excitation.{side}.dt = {dt:g} s would need {span / dt:.3g} "
                             f"samples for {span:g} s; at least {MIN_WAVE_DT:g} s (it "
                             "resolves 50 kHz; 0.001 s is the default)", path=where)


def excitation_history(sc: Scenario, side: str):
    """The scenario's track motion on one axis (``excitation.lateral`` or ``.vertical``) as a
    TimeHistory in the track's frame (``polarity`` -1 flips it: the orientation of a record's
    component to the track's y, left, or z, up), or None."""
    spec = dict(sc.data["excitation"].get(side, {}))
    if spec.get("type", "none") == "none":
        return None
    th = _history(sc, side, spec)
    st = sc.data.get("structure") or {}
    period = st.get("period", 0.0) if side == "lateral" else st.get("vertical_period", 0.0)
    if period:
        from derail.track.structure import deck_motion

        th = deck_motion(th, period, st.get("damping", 0.05))
    polarity = spec.get("polarity", 1)
    return th if polarity == 1 else th.scaled(-1.0)


def _history(sc: Scenario, side: str, spec: dict):
    from derail.track import excitation

    kind = spec.get("type", "none")
    key = f"excitation.{side}"
    try:
        if kind == "artificial":
            return excitation.artificial_wave(float(spec["amplitude"]), float(spec["frequency"]),
                                      dt=float(spec.get("dt", 1e-3)),
                                      t_start=float(spec.get("t_start", 0.5)),
                                      duration=float(sc.data["duration"]) + 1.0)
        if kind == "sine":
            return excitation.sine(float(spec["amplitude"]), float(spec["frequency"]),
                           float(sc.data["duration"]) + 1.0, float(spec.get("dt", 1e-3)),
                           float(spec.get("t_start", 0.0)))
        path = Path(spec["file"])
        if not path.is_absolute():
            path = sc.base_dir / path
        rec = excitation.read_record(path)
        window = tuple(spec["window"]) if "window" in spec else None
        th = excitation.process_record(rec, highpass_hz=spec.get("highpass_hz", 0.05) or None,
                               window=window, scale_pga=spec.get("scale_pga"),
                               scale_pgd=spec.get("scale_pgd"),
                               factor=float(spec.get("factor", 1.0)))
        # a factor of 1e6 is 8e5 g: a result, but of what
        excitation.acceleration_plausible(f"{key}'s peak acceleration in g (the record scaled)",
                                  th.summary()["pga_m_s2"] / GRAVITY)
        return th
    except KeyError as exc:
        raise InputError(f"{key}: missing {exc.args[0]!r} for type {kind!r}",
                         path=sc.path or None) from None


def irregularity_for(sc: Scenario, length: float, x0: float):
    """The scenario's irregularity over ``length`` metres from ``x0``, faded in, or None."""
    from derail.track.irregularity import make_irregularity, read_irregularity_csv

    spec = sc.data.get("irregularity") or {}
    if not spec:
        return None
    if "file" in spec:
        path = Path(spec["file"])
        if not path.is_absolute():
            path = sc.base_dir / path
        return read_irregularity_csv(path)
    irr = make_irregularity(length, float(spec.get("dx", 0.05)), lateral=spec.get("lateral"),
                            vertical=spec.get("vertical"), cross_level=spec.get("cross_level"),
                            band=tuple(spec.get("band", (2.0, 100.0))),
                            seed=int(spec.get("seed", 0)))
    irr.x0 = x0
    # fade in over the first metres that the leading wheelset runs: the vehicle starts in
    # static equilibrium on ideal track (every wheelset at x <= 0) and runs into the
    # irregularity smoothly
    ramp = float(spec.get("fade_in_m", 20.0))
    x = irr.x
    w = np.clip(x / ramp, 0.0, 1.0) if ramp > 0 else (x >= 0).astype(float)
    taper = 0.5 * (1.0 - np.cos(np.pi * w))
    dtaper = np.where((x > 0) & (x < ramp), 0.5 * np.pi / ramp * np.sin(np.pi * w), 0.0)
    for val, slope in (("lateral", "lateral_slope"), ("vertical_left", "vertical_left_slope"),
                       ("vertical_right", "vertical_right_slope")):
        v0 = getattr(irr, val)
        s0 = getattr(irr, slope)
        setattr(irr, slope, taper * s0 + dtaper * v0)
        setattr(irr, val, taper * v0)
    return irr


def scenario_inputs(scenario: dict) -> dict:
    """The digests of what a scenario dict reads: its vehicle file, its wheel and rail
    profiles, the material file and every other file it names."""
    from derail.contact.materials import MATERIAL_DIR
    from derail.contact.profiles import load_profile
    from derail.provenance import file_digest, named_files
    from derail.vehicle.parameters import load_vehicle

    veh = scenario.get("vehicle", {})
    vehicle = load_vehicle(veh.get("file") or veh.get("name", "shinkansen"))
    tr = scenario.get("track", {})
    out = {"vehicle file": file_digest(vehicle.path),
           "wheel profile": load_profile(tr.get("wheel", "shinkansen"), "wheel").digest(),
           "rail profile": load_profile(tr.get("rail", "jis60"), "rail").digest(),
           "material file": file_digest(MATERIAL_DIR / "steel.toml")}
    for where, f in named_files(scenario):
        out[f"{where} file"] = file_digest(f)
    return out
