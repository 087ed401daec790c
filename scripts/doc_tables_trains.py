"""The tables of docs/trains.md that run studies of trains (minutes each on two cores): the
3-car set's limit curve against the car's, its joints on and off one by one, the limit against
the apparent velocity, and Kobe on the train. Each runs ``derail limit-curve`` or ``derail
record-limit`` into a folder of doc_tables_long.STUDIES (a rerun resumes from the command's
own files) and builds its table from what the command printed; scripts/doc_tables.py writes
them with the long tables.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import doc_tables_long as long
from doc_tables_long import _hz, derail_json

ROOT = Path(__file__).resolve().parents[1]
FIGURE = ROOT / "docs" / "figures" / "train_curve.png"
TRAIN = ROOT / "data" / "trains" / "shinkansen_3car.toml"
ANTI = "0,180,0"  # RTRI 2023: the middle car in anti-phase


def curve(folder: str, *args) -> dict:
    """``derail limit-curve ARGS -o STUDIES/trains/folder``: its JSON (a rerun resumes)."""
    return derail_json("limit-curve", *args, "-o", str(long.STUDIES / "trains" / folder))


def record_json(*args) -> dict:
    """``derail record-limit ARGS --json`` (it draws no progress bar): its JSON answer."""
    import json
    import subprocess

    out = subprocess.run([long._exe(), "record-limit", *args, "--json"], check=True,
                         capture_output=True, text=True, cwd=ROOT).stdout
    return json.loads(out.strip().splitlines()[-1])


def _wheel(name) -> str:
    """"car 3, wheelset 4 right" as a table writes it: "3: 4R" (a car alone's "4R"; "-" for
    none)."""
    if not name:
        return "-"
    car, _, wheel = name.removeprefix("car ").rpartition(", ")
    ws, side = wheel.removeprefix("wheelset ").split()
    return f"{car + ': ' if car else ''}{ws}{side[0].upper()}"


def _scale_cells(doc) -> list:
    """A record limit's cells per polarity: its critical scale and its first wheel (mode)."""
    cells = []
    for sc, w, m in zip(doc["critical_scale"], doc["wheel"], doc["mode"], strict=True):
        cells += ["none up to 4" if sc is None else f"{sc:.2f}",
                  f"{_wheel(w)} ({m})" if m else "-"]
    return cells


def _mm(a) -> str:
    return f"{a * 1e3:.0f}" if a is not None and a == a else "-"


def train_curve_table() -> str:
    """The limit curve (0.5-3.0 Hz) of the car, of three cars joined, and of three cars with
    the middle one in anti-phase, with the first wheel to derail; their figure."""
    car = curve("car")
    three = curve("3cars", "--cars", "3")
    anti = curve("3cars-anti", "--cars", "3", "--car-phase", ANTI, "--compare",
                 str(long.STUDIES / "trains" / "car" / "limit_curve.h5"), "--compare",
                 str(long.STUDIES / "trains" / "3cars" / "limit_curve.h5"))
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(long.STUDIES / "trains" / "3cars-anti" / "limit_curve.png", FIGURE)
    lines = ["| f [Hz] | car [mm] | 3 cars [mm] | first to derail | mode | middle car in "
             "anti-phase [mm] | first to derail | mode |", "|---|---|---|---|---|---|---|---|"]
    for i, f in enumerate(car["frequency_hz"]):
        lines.append(f"| {_hz(f)} | {_mm(car['limit_amplitude_m'][i])} | "
                     f"{_mm(three['limit_amplitude_m'][i])} | {_wheel(three['wheel'][i])} | "
                     f"{three['mode'][i]} | {_mm(anti['limit_amplitude_m'][i])} | "
                     f"{_wheel(anti['wheel'][i])} | {anti['mode'][i]} |")
    return "\n".join(lines)


#: RTRI 2023's excitation: a steady sine (here five cycles at full amplitude)
SINE_FREQUENCIES = "0.5,0.75,1.0,1.5,2.0"


def sine_table() -> str:
    """The car, the 3 cars in phase and with the middle car in anti-phase under a steady sine
    (``--wave sine``): RTRI 2023's sinusoidal excitation in place of the paper's wave."""
    runs = [("car", []), ("3 cars in phase", ["--cars", "3"]),
            ("3 cars, the middle one in anti-phase", ["--cars", "3", "--car-phase", ANTI])]
    docs = [curve(f"sine-{i}", "--wave", "sine", "--frequencies", SINE_FREQUENCIES, *args)
            for i, (_, args) in enumerate(runs)]
    freqs = docs[0]["frequency_hz"]
    lines = ["| sine, five cycles | " + " | ".join(f"{_hz(f)} Hz [mm]" for f in freqs) + " |",
             "|---" * (len(freqs) + 1) + "|"]
    for (label, _), doc in zip(runs, docs, strict=True):
        lines.append(f"| {label} | " + " | ".join(
            f"{_mm(a)} ({_wheel(w)})" for a, w in zip(doc["limit_amplitude_m"], doc["wheel"],
                                                      strict=True)) + " |")
    return "\n".join(lines)


#: the joints one by one (Goto 2025's question): (label, the train file's values set to 0)
JOINTS = (("couplers and inter-car dampers (the bundled train)", ()),
          ("couplers only", ("yaw_damping", "lateral_damping")),
          ("inter-car dampers only", ("lateral_stiffness", "vertical_stiffness")),
          ("nothing", None))


def variant(zeroed) -> Path:
    """The bundled train file with the values named in ``zeroed`` set to 0 (written into
    STUDIES/trains; the file's own entry rules read it)."""
    lines = TRAIN.read_text().splitlines()
    out = []
    for line in lines:
        key = line.split(" = ", 1)[0]
        if key in zeroed:
            head, rest = line.split("value = ", 1)
            line = head + "value = 0.0" + rest[rest.index(","):]
        out.append(line)
    path = long.STUDIES / "trains" / f"no_{'_'.join(zeroed)}.toml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(out) + "\n")
    return path


def joints_table() -> str:
    """The 3-car limit at 1.0 and 1.5 Hz with its joints on and off, in phase and with the
    middle car in anti-phase."""
    lines = ["| joints | in phase, 1.0 Hz [mm] | 1.5 Hz [mm] | middle car in anti-phase, "
             "1.0 Hz [mm] | 1.5 Hz [mm] |", "|---|---|---|---|---|"]
    for label, zeroed in JOINTS:
        args = ["--cars", "3", "--frequencies", "1.0,1.5"]
        if zeroed is None:
            args.append("--no-joints")
        elif zeroed:
            args += ["--train", str(variant(zeroed))]
        name = "joints-" + ("none" if zeroed is None else "_".join(zeroed) or "all")
        cells = []
        for phase in (None, ANTI):
            doc = curve(name + ("-anti" if phase else ""),
                        *args, *(["--car-phase", phase] if phase else []))
            cells += [f"{_mm(a)} ({_wheel(w)})" for a, w in zip(
                doc["limit_amplitude_m"], doc["wheel"], strict=True)]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


#: the apparent velocities of the train's passing-wave study [m/s] (None: uniform)
VELOCITIES = (100.0, 200.0, 500.0, 1000.0, 3000.0, -100.0, None)


def passing_train_table() -> str:
    """The limit at 1.0 and 1.5 Hz against the apparent velocity, the car and the 3 cars."""
    lines = ["| apparent velocity [m/s] | last wheelset's delay [s] | car, 1.0 Hz [mm] | "
             "1.5 Hz [mm] | 3 cars, 1.0 Hz [mm] | 1.5 Hz [mm] |", "|---|---|---|---|---|---|"]
    for v in VELOCITIES:
        wave = ["--apparent-velocity", f"{v:g}"] if v is not None else []
        tag = f"{v:g}" if v is not None else "uniform"
        car = curve(f"passing-car-{tag}", "--frequencies", "1.0,1.5", *wave)
        three = curve(f"passing-3cars-{tag}", "--cars", "3", "--frequencies", "1.0,1.5",
                      *wave)
        # the last wheelset of three 25 m cars stands 2 x 25 + 20 m behind the first
        delay = "0" if v is None else f"{70.0 / abs(v):.3g}"
        cells = [_mm(a) for a in car["limit_amplitude_m"]] + [
            f"{_mm(a)} ({_wheel(w)})" for a, w in zip(three["limit_amplitude_m"],
                                                       three["wheel"], strict=True)]
        label = "uniform" if v is None else f"{v:g}"
        lines.append(f"| {label} | {delay} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def kobe_train_table() -> str:
    """Kobe (NS with UD) on the car and on the 3-car set: the critical scale per polarity."""
    lines = ["| train | critical scale (+1) | first to derail | critical scale (-1) | first to "
             "derail |", "|---|---|---|---|---|"]
    for label, args in (("car", []), ("3 cars", ["--cars", "3"]),
                        ("3 cars, passing at 500 m/s", ["--cars", "3", "--apparent-velocity",
                                                        "500"])):
        folder = "kobe-" + ("car" if not args else "-".join(a.strip("-") for a in args))
        doc = record_json("kobe-ns", "--vertical", "kobe-ud", *args, "-o",
                          str(long.STUDIES / "trains" / folder))
        lines.append(f"| {label} | " + " | ".join(_scale_cells(doc)) + " |")
    return "\n".join(lines)


#: the curve's study (issue 52): the speeds [km/h] and frequencies [Hz] run
CURVE_SPEEDS = (200.0, 260.0, 300.0)
CURVE_FREQUENCIES = "1.0,1.5,2.0"


def curve_table() -> str:
    """docs/track.md: the limit on R 4,000 m with 200 mm cant (curve_4000m_200mm) below, at
    and above its balance speed, the curve turning right (the wave's first push toward the
    outer rail) and left (toward the inner), against straight track at the same speed shaken
    by the ground's motion resolved into the plane (lateral A cos theta, vertical A sin
    theta: ``--vertical-ratio tan theta``, its limit given as A)."""
    import math

    theta = math.asin(0.2 / 1.5)
    lines = ["| speed [km/h] | cant deficiency [mm] | track | 1.0 Hz [mm] | 1.5 Hz [mm] | "
             "2.0 Hz [mm] |", "|---|---|---|---|---|---|"]
    for v in CURVE_SPEEDS:
        from derail.track.curve import Curve

        dmm = Curve(4000.0, 0.2, "right").cant_deficiency(v / 3.6) * 1e3
        cases = (("right", "curve, turning right", ["--scenario", "curve_4000m_200mm"], 1.0),
                 ("left", "curve, turning left", ["--scenario", "curve_4000m_200mm", "--set",
                                                  "track.curve.hand=left"], 1.0),
                 ("straight", "straight, shaken as in the plane",
                  ["--vertical-ratio", f"{math.tan(theta):.7f}"], 1.0 / math.cos(theta)))
        for tag, label, args, factor in cases:
            doc = curve(f"curve-{v:g}-{tag}", "--speed-kmh", f"{v:g}", "--frequencies",
                        CURVE_FREQUENCIES, *args)
            cells = [f"{_mm(a * factor)} ({_wheel(w)}, {m})" for a, w, m in zip(
                doc["limit_amplitude_m"], doc["wheel"], doc["mode"], strict=True)]
            lines.append(f"| {v:g} | {dmm:+.0f} | {label} | " + " | ".join(cells) + " |")
    curve_figure(1.0 / math.cos(theta))
    return "\n".join(lines)


CURVE_FIGURE = ROOT / "docs" / "figures" / "curve_limits.png"


def curve_figure(straight_factor: float) -> None:
    """docs/figures/curve_limits.png: the right-hand curve's limits at 200, 260 and 300 km/h
    and straight track's at 260 km/h shaken as in the plane (its lateral limit over cos theta:
    the ground's amplitude A), from the files curve_table's commands wrote."""
    import dataclasses

    from derail.plot.curve_figure import limit_curve_figure
    from derail.studies.curves.curve_file import read_curve

    def points(folder, factor=1.0):
        doc = read_curve(long.STUDIES / "trains" / folder / "limit_curve.h5")
        return [dataclasses.replace(p, limit_amplitude_m=p.limit_amplitude_m * factor)
                for p in doc["points"]]

    others = {f"curve, turning right, {v:g} km/h": points(f"curve-{v:g}-right")
              for v in (200.0, 300.0)}
    others["straight at 260 km/h, shaken as in the plane"] = points(
        "curve-260-straight", straight_factor)
    limit_curve_figure(points("curve-260-right"), CURVE_FIGURE, others=others,
                       label="curve, turning right, 260 km/h (balance)",
                       title="derailment limit (the ground's amplitude A)\non R 4,000 m "
                             "with 200 mm cant, the artificial wave, 39-DOF model")


def curve_kobe_table() -> str:
    """docs/track.md: Kobe (NS with UD) on straight track and on curve_4000m_200mm (turning
    right) below, at and above its balance speed: the critical scale per polarity (+1: the
    record's NS toward the track's left, the curve's outer rail)."""
    lines = ["| speed [km/h] | track | critical scale (+1) | first to derail | critical scale "
             "(-1) | first to derail |", "|---|---|---|---|---|---|"]
    for v in CURVE_SPEEDS:
        for label, args in (("straight", []), ("curve, turning right",
                                                ["--scenario", "curve_4000m_200mm"])):
            doc = record_json("kobe-ns", "--vertical", "kobe-ud", "--speed-kmh", f"{v:g}",
                              *args, "-o", str(long.STUDIES / "trains" /
                                               f"kobe-{v:g}-{label.split(',')[0]}"))
            lines.append(f"| {v:g} | {label} | " + " | ".join(_scale_cells(doc)) + " |")
    return "\n".join(lines)


#: NAME: (page, builder)
TABLES = {
    "curve-kobe": ("track.md", curve_kobe_table),
    "curve-limits": ("track.md", curve_table),
    "train-curve": ("trains.md", train_curve_table),
    "train-joints": ("trains.md", joints_table),
    "train-sine": ("trains.md", sine_table),
    "train-passing": ("trains.md", passing_train_table),
    "train-kobe": ("trains.md", kobe_train_table),
}
