"""Helpers of the command line: one-line errors, strict JSON, refusal to overwrite, the
limit curve's progress bar and table."""

from __future__ import annotations

import json
import os
import sys
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated

import typer

from derail.errors import DerailError, InputError

CREEP_HELP = ("creep forces in the vehicle: fastsim (Kalker's FASTSIM with blended "
              "flexibilities, closest to exact theory) | paper (the paper's direct variant, "
              "reproduces its figures) | fastsim-classic (three flexibilities)")

from .flags import as_flags  # noqa: E402  (beside its one use)


def _fail(exc: Exception) -> None:
    typer.echo(f"error: {as_flags(str(exc))}", err=True)
    raise typer.Exit(2)


def elapsed(work_s: float, what: str = "integration") -> str:
    """'integration 9.6 s; 43.5 s with start-up and compilation': the time of the work a
    command did beside the time since the command started."""
    import time

    from ._app import STARTED

    total = time.perf_counter() - STARTED
    return f"{what} {work_s:.1f} s; {total:.1f} s with start-up and compilation"


def _refuse_overwrite(paths, overwrite: bool, inputs=()) -> None:
    """No output is replaced silently: an existing file needs --overwrite; a folder where an
    output file goes is refused before anything runs (the command would fail at its end,
    with some outputs written and others not)."""
    for p in paths:
        if Path(p).is_dir():
            raise DerailError(f"{p} is a folder: an output file goes there; give another path")
        for src in inputs:  # as cp refuses to copy a file onto itself, by any path to it
            if src is not None and Path(p).exists() and Path(src).exists() and \
                    os.path.samefile(p, src):
                raise DerailError(f"{p} is the command's own input {src}: give another "
                                  "output path (--overwrite or not)")
    if overwrite:
        return
    for p in paths:
        if Path(p).exists():
            raise DerailError(f"{p} exists; give --overwrite to replace it, or another path")


def quick_alone(ctx, quick: bool, *flags: str) -> None:
    """--quick sets ``flags`` itself (the command's parameter names: "tol"): one of them
    given on the command line beside it is refused, never silently replaced. ``ctx``: the
    command's typer.Context."""
    if not quick:
        return
    clash = [f"--{f.replace('_', '-')}" for f in flags
             if getattr(ctx.get_parameter_source(f), "name", "") == "COMMANDLINE"]
    if clash:
        raise DerailError(f"--quick sets {', '.join(clash)} itself: give --quick or "
                          f"{' and '.join(clash)}, not both")


def _finite_json(value):
    """JSON has no NaN or Infinity: such a value becomes null, and its place is listed."""
    import math

    missing = {}

    def walk(v, where):
        if hasattr(v, "to_dict"):  # a study's record (derail.studies.engine.points)
            v = v.to_dict()
        if isinstance(v, float) and not math.isfinite(v):
            missing[where] = "nan" if v != v else ("inf" if v > 0 else "-inf")
            return None
        if isinstance(v, dict):
            return {k: walk(x, f"{where}.{k}" if where else str(k)) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [walk(x, f"{where}[{i}]") for i, x in enumerate(v)]
        return v

    doc = walk(value, "")
    if missing and isinstance(doc, dict):
        doc["non_finite"] = missing  # what each null stood for
    return doc


def _echo_json(value) -> None:
    """One line of strict JSON (RFC 8259: no NaN, no Infinity)."""
    typer.echo(json.dumps(_finite_json(value), allow_nan=False))


def _parse_sets(items):
    """--set key=value pairs; values parsed as TOML scalars (numbers, true/false, strings)."""
    import tomllib

    out = {}
    for item in items or []:
        key, eq, raw = item.partition("=")
        if not eq or not key:
            raise DerailError(f"--set expects KEY=VALUE, got {item!r}")
        try:
            out[key.strip()] = tomllib.loads(f"v = {raw}")["v"]
        except tomllib.TOMLDecodeError:
            out[key.strip()] = raw
    return out


def _curve_label(options: dict, path=None) -> str:
    """What a curve is: its model, guard, creep method, criterion, vehicle and speed (not its
    folder)."""
    parts = [options.get("model", "39dof")]
    if options.get("guard"):
        parts.append("guard")
    if options.get("creep_method", "fastsim") != "fastsim":
        parts.append(f"{options['creep_method']} creep")
    if options.get("criterion", "direct") != "direct":
        parts.append(f"{options['criterion']} criterion")
    if options.get("qp_limit") is not None:
        parts.append(f"Q/P > {options['qp_limit']:g} only")
    elif options.get("model") == "3dof":
        parts.append("Nadal or unloading")
    elif options.get("model") == "9dof":
        parts.append("Nadal or lift")
    veh = ((options.get("scenario") or {}).get("vehicle") or {}).get("name", "shinkansen")
    if veh != "shinkansen":
        parts.append(Path(str(veh)).stem)
    if options.get("speed_kmh", 200.0) != 200.0:
        parts.append(f"{options['speed_kmh']:g} km/h")
    v = ((options.get("scenario") or {}).get("excitation") or {}).get("apparent_velocity")
    if v is not None:
        parts.append(f"passing at {v:g} m/s")
    curve = ((options.get("scenario") or {}).get("track") or {}).get("curve")
    if curve:
        parts.append(f"R {curve.get('radius', float('inf')):g} m, cant "
                     f"{curve.get('cant', 0.0) * 1e3:g} mm {curve.get('hand', 'right')}")
    return ", ".join(parts + _train_label(options.get("train")))


def _train_label(train) -> list:
    """A curve's train in its label: "3 cars", "joined by nothing", "phases 0/180/0 deg"."""
    if not train:
        return []
    n = train["cars"]
    out = ["train of one car" if n == 1 else f"{n} cars" if n else "the train file's cars"]
    if train.get("train", "shinkansen_3car") != "shinkansen_3car":
        out.append(Path(str(train["train"])).stem)
    if not train.get("joints", True):
        out.append("joined by nothing")
    for key, unit in (("car_phase_deg", "deg"), ("car_delay_s", "s")):
        if train.get(key) is not None:
            out.append(f"{key.split('_')[1]}s {'/'.join(f'{x:g}' for x in train[key])} {unit}")
    return out


def _amplitudes(grid):
    if not grid:
        return None
    import math

    from derail.studies.engine.fields import MAX_LIST_VALUES

    try:
        vals = [float(x) for x in grid.split(",")]
        if not all(map(math.isfinite, vals)) or len(vals) > MAX_LIST_VALUES:
            raise ValueError
        return vals
    except ValueError:
        raise DerailError(f"--grid takes amplitudes in m as a comma list, like 0.05,0.1,0.2; "
                          f"got {grid!r}") from None


def _interrupted_curve(path: Path) -> None:
    """Ctrl-C: the runs in flight were stopped and not counted; say where the finished points
    are (or that there are none) and exit 130."""
    n = 0
    if path.exists():
        try:
            from derail.studies.curves.curve_file import read_curve

            n = len(read_curve(path)["points"])
        except DerailError:
            n = 0
    if n:
        typer.echo(f"interrupted: {n} finished point(s) are kept in {path}; the runs in flight "
                   "were dropped; the same command resumes", err=True)
    else:
        typer.echo("interrupted before any point finished: nothing written", err=True)
    raise typer.Exit(130)


class _CurveProgress:
    """Progress over the points: on a terminal a bar with the point and run in hand (a status
    line on stderr); in a log or a pipe one line per finished point with the elapsed time and
    an estimate of the rest, so that a CI log shows the sweep moving. Advanced from worker
    threads under the sweep's lock."""

    def __init__(self, total=None, enabled=True, label="limit curve"):
        self.total = total  # None: the study's own, from its first progress call
        self.label = label
        self.enabled = enabled
        self.tty = enabled and sys.stderr.isatty()
        self.bar = None
        self.n = 0
        self.t0 = None
        self.first = 0

    def __enter__(self):
        import time

        self.t0 = time.perf_counter()
        if self.total is not None:
            self._start_bar()
        return self

    def _start_bar(self) -> None:
        if self.tty and self.bar is None:
            self.bar = typer.progressbar(length=self.total, label=self.label,
                                         file=sys.stderr, show_eta=True, show_pos=True,
                                         item_show_func=lambda note: note)
            self.bar.__enter__()

    def update(self, done, total, note=""):
        """``done`` of ``total`` finished (the study counts both: the bar takes its total
        from the first call when it was given none); ``note`` is the status shown beside the
        bar. The note goes through the bar's ``current_item``: typer's bundled progress bar
        takes the steps alone (``update(n_steps)``), and a note without a step is drawn at
        once."""
        if self.total is None:
            self.total = total
            self._start_bar()
        if self.bar is not None:
            self.bar.current_item = note
            if done > self.n:
                self.bar.update(done - self.n)
            else:
                self.bar.render_progress()
        elif self.enabled and not self.tty:
            self._log(done, total, note)
        self.n = done

    def _log(self, done, total, note) -> None:
        import time

        el = time.perf_counter() - self.t0
        if "read back" in note:  # resumed points: not part of the pace
            self.first = done
            typer.echo(f"{self.label}: {note}", err=True)
            return
        if done <= self.n:
            return  # a run's note: only finished points are logged
        fresh = done - self.first
        eta = (f", about {el / fresh * (total - done):.0f} s to go"
               if fresh > 0 and done < total else "")
        typer.echo(f"{self.label}: {done}/{total} {note} ({el:.0f} s{eta})", err=True)

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.__exit__(*exc)
        return False


def _wheel_short(i, car=0) -> str:
    """'2R': the right wheel of wheelset 2 (counted from 1, front first), in a train '3:2R'
    (car 3), '-' for none."""
    i = int(i)
    if i < 0:
        return "-"
    return f"{f'{car}:' if car else ''}{i // 2 + 1}{'R' if i % 2 == 0 else 'L'}"


def _curve_table(points) -> None:
    """The printed table of a curve; its last column says what else holds of a point
    (rocking: a whole side lifted before it derailed; non-monotonic: a run above the limit
    was safe, docs/limit-curves.md)."""
    typer.echo(f"{'f [Hz]':>7} {'limit [mm]':>10} {'mode':>11} {'wheel':>5} {'t [s]':>6} "
               f"{'Q/P':>5} {'Q/P 15ms':>8} {'unload':>6} {'lift [mm]':>9} {'runs':>4}  notes")
    for p in points:
        flag = ", ".join(n for n, on in (("rocking", p.get("rocking")),
                                         ("non-monotonic", p["non_monotonic"])) if on)
        flag = f"  {flag}" if flag else ""
        typer.echo(f"{p['frequency_hz']:7.3g} {p['limit_amplitude_m'] * 1e3:10.1f} "
                   f"{p['mode']:>11} {_wheel_short(p['wheel'], p.get('car', 0)):>5} "
                   f"{p['time_s']:6.2f} "
                   f"{p['max_q_over_p']:5.2f} {p.get('max_q_over_p_15ms', float('nan')):8.2f} "
                   f"{p.get('max_unloading', float('nan')):6.2f} "
                   f"{p['max_lift_m'] * 1e3:9.1f} {len(p['runs']):4d}{flag}")


#: every command's one flag to start over (README: every command refuses to replace an output
#: without it): a command's output is replaced; a study's files in OUT are replaced and the
#: study runs afresh (without it a study resumes from its own files of the same inputs and
#: adds to them, and refuses files of other inputs)
#: every study's --workers and --scheduler
Workers = Annotated[int | None, typer.Option(help="local threads (default: all cores)")]
Scheduler = Annotated[str | None, typer.Option(help="Dask scheduler tcp://HOST:PORT, or 'local' "
                                                    "for a cluster on this machine")]
StartOver = Annotated[bool, typer.Option(
    "--overwrite", help="start over: replace the outputs in OUT (without it a study resumes "
                        "from its own files of the same inputs, and refuses others)")]

#: every study's --apparent-velocity (``passing``: its part of the study's scenario)
ApparentVelocity = Annotated[float | None, typer.Option(
    "--apparent-velocity", metavar="M_PER_S",
    help="shake as a wave passing along the track at this velocity relative to the car "
         "[m/s]: it reaches the front wheelset first (negative: the rear one), each behind "
         "later by its distance over the velocity (default: every wheelset at once)")]


Cars = Annotated[int | None, typer.Option(
    help="a train of this many of the car, joined by --train's couplers and inter-car "
         "dampers (docs/trains.md); its wheels named by car (default: the car alone)")]
TrainName = Annotated[str | None, typer.Option(
    "--train", metavar="NAME|FILE", help="train file or bundled name (default "
                                        "shinkansen_3car: its cars unless --cars)")]
Joints = Annotated[bool, typer.Option(
    "--joints/--no-joints", help="a train's cars joined by its couplers and inter-car dampers "
                                 "(--no-joints: by nothing, each car alone)")]
CarPhase = Annotated[str | None, typer.Option(
    metavar="DEG,DEG,...", help="each car's phase of the periodic wave [deg], front first "
                                "(RTRI's anti-phase middle car: 0,180,0)")]
CarDelay = Annotated[str | None, typer.Option(
    metavar="S,S,...", help="each car's delay of the shaking [s], front first")]


def per_car_list(text: str | None, flag: str, unit: str) -> list | None:
    """A comma list of numbers of a per-car flag (``--car-phase 0,180,0``), or an InputError
    naming the flag."""
    if text is None:
        return None
    try:
        return [float(x) for x in str(text).split(",")]
    except ValueError:
        raise InputError(f"{flag} must be {unit}, one per car, comma separated, got "
                         f"{text!r}") from None


def train_of_flags(cars, train, joints=True, car_phase=None, car_delay=None) -> dict | None:
    """A study's train (``CurveOptions.train``) from the flags: None (the car alone) unless
    --cars, --train, --no-joints, --car-phase or --car-delay is given."""
    if cars is None and train is None and joints and car_phase is None and car_delay is None:
        return None
    return {"cars": cars, "train": train or "shinkansen_3car", "joints": joints,
            "car_phase_deg": per_car_list(car_phase, "--car-phase", "degrees"),
            "car_delay_s": per_car_list(car_delay, "--car-delay", "seconds")}


TrackScenario = Annotated[str | None, typer.Option(
    "--scenario", metavar="NAME|FILE", help="run on the curve of this scenario ([track.curve]: "
                                            "curve_4000m_200mm; docs/track.md)")]
CurveSets = Annotated[list[str] | None, typer.Option(
    "--set", metavar="KEY=VALUE", help="a curve value, track.curve.radius=4000 (repeatable)")]


def curve_of_flags(scenario, sets) -> dict:
    """A study's ``{"curve": ...}`` of its track: the ``[track.curve]`` of --scenario (a bundled
    name or a TOML file) with --set track.curve.KEY=VALUE on it; {} for straight track."""
    curve = {}
    if scenario is not None:
        from derail.io import named_file, read_toml
        from derail.run.scenario import SCENARIO_DIR

        path = named_file(scenario, SCENARIO_DIR)
        doc = read_toml(path, "no such scenario file, nor a bundled scenario of that name")
        curve = dict((doc.get("track") or {}).get("curve") or {})
        if not curve:
            raise InputError("has no [track.curve]: a study takes a scenario's curve",
                             path=str(path))
    for key, value in _parse_sets(sets).items():
        if not key.startswith("track.curve."):
            raise InputError(f"--set {key}: a study takes track.curve.KEY=VALUE only "
                             "(radius, cant, hand)")
        curve[key.removeprefix("track.curve.")] = value
    return {"curve": curve} if curve else {}


def passing(apparent_velocity: float | None) -> dict:
    """The scenario's part of --apparent-velocity: nothing for uniform shaking."""
    if apparent_velocity is None:
        return {}
    return {"excitation": {"apparent_velocity": apparent_velocity}}


RUNS_INTERRUPTED = ("interrupted: the runs in flight are not kept (an interrupted run is not "
                    "a result)")
RUN_INTERRUPTED = "interrupted: no trajectory written (an interrupted run is not a result)"


@contextmanager
def signals_deferred():
    """Ctrl-C and SIGTERM wait for the block (a file's write: it completes, or its atomic
    writer rolls it back), then act as they would have: KeyboardInterrupt, SIGTERM noted for
    exit 143. Only in the main thread, where signal handlers live."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    got = []
    sigs = (signal.SIGINT, signal.SIGTERM)
    old = {s: signal.signal(s, lambda signum, frame: got.append(signum)) for s in sigs}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
    if got:
        if signal.SIGTERM in got:
            from ._app import _TERMINATED

            _TERMINATED["on"] = True
        raise KeyboardInterrupt
PAPER_INTERRUPTED = ("interrupted: the study in flight is not kept; finished studies are "
                     "cached and a rerun goes on from them")


#: what a cold start costs (benchmarks/RESULTS.md, "Vehicle": compile and first run)
FIRST_COMPILE_NOTE = ("compiling the vehicle's kernels: the first run after an install or "
                      "an update takes 15-30 s more; later runs load them from the cache")


def note_first_compile(quiet: bool = False) -> None:
    """Say so on a terminal's stderr when this command's runs will compile the kernels
    first (a log or a pipe gets no note, as it gets no progress bar)."""
    import sys

    from derail.kernels._cache import has_compiled

    if not quiet and sys.stderr.isatty() and not has_compiled("train"):
        typer.echo(FIRST_COMPILE_NOTE, err=True)


@contextmanager
def sigint_held():
    """Ctrl-C waits for the block (it yields a list that holds the signal if one came): a
    worker process interrupted while its nanny spawns it prints the spawn's own traceback
    from a process of its own, which no handler can quiet. Only in the main thread."""
    import signal
    import threading

    got = []
    if threading.current_thread() is not threading.main_thread():
        yield got
        return
    old = signal.signal(signal.SIGINT, lambda signum, frame: got.append(signum))
    try:
        yield got
    finally:
        signal.signal(signal.SIGINT, old)


def use_scheduler(scheduler) -> None:
    """A command on Dask (``scheduler`` not None): its address checked, and the cluster's
    loggers in this process set to what is critical. The command says in one line what
    happened (a lost scheduler or worker, Ctrl-C); the teardown of a cluster after it, and
    the client's dropped connections, would print tracebacks a user cannot act on. Process
    state is the command line's to set, not the library's."""
    import logging

    from derail.studies.engine.executor import check_scheduler

    check_scheduler(scheduler)
    if scheduler is None:
        return
    from derail.studies.engine import executor

    executor.cluster_start_guard = sigint_held  # a local cluster starts whole, then Ctrl-C
    roots = ("distributed", "tornado", "asyncio")
    try:
        import distributed  # noqa: F401  (its loggers exist once it is imported)
    except ImportError:  # the executor says in one line that the package is needed
        return

    # distributed gives some of its loggers levels of their own (distributed.client): each
    # one is set, not only the roots
    names = [n for n in list(logging.root.manager.loggerDict)
             if n.split(".")[0] in roots] + list(roots)
    for name in names:
        logging.getLogger(name).setLevel(logging.CRITICAL)


@contextmanager
def command_errors(out, interrupted=RUNS_INTERRUPTED, quiet: bool = False, lock=None):
    """A command's endings: Ctrl-C exits 130 saying what is kept (``interrupted``: the line,
    or a function that says it), bad input and
    unwritable output exit 2 with one line. First the output ``lock`` is taken for the
    command's life (``derail.io.output_lock``: a second command on it stops at once), and a
    note is given when its runs will compile the kernels."""
    from contextlib import ExitStack

    from derail.io import output_lock

    held = ExitStack()
    try:
        if lock is not None:
            held.enter_context(output_lock(lock))
        note_first_compile(quiet)
        yield
    except KeyboardInterrupt:
        from ._app import INTERRUPT_SAID

        INTERRUPT_SAID["on"] = True
        if callable(interrupted):  # a function that says what is kept
            interrupted()
        else:
            typer.echo(interrupted, err=True)
        raise typer.Exit(130) from None
    except DerailError as exc:
        _fail(exc)
    except OSError as exc:
        _fail(f"cannot write to {out}: {exc.strerror or exc}")
    finally:
        held.close()
