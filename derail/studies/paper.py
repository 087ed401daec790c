"""The paper's studies in one command (``derail paper``, ``python3 tasks.py paper``): every
study of section 6 on the default inputs, our number beside the paper's statement (MODEL
section 13), written to ``OUT/report.md`` with its figures.

Each study is cached in ``OUT/cache`` by a digest of its inputs, the package's code and the data
files it reads: a rerun with nothing changed reads it back, a changed input reruns it, an
interrupted study leaves nothing behind (the cache entry is written after the study has
finished). The limit curves also resume point by point (``derail.studies.limit_curve``).
``quick`` runs every study on a reduced set (fewer attack angles and frequencies, a coarse
tolerance, the Kobe run cut after its strong motion) in about a minute on two cores, for CI;
its numbers are marked as quick in the report and are not the paper comparison.

A comparison is *agree* when our number is within the tolerance the row names (the paper's
values are read off its figures and text: "about 2.0", "near 5.3 s"), *differ* otherwise, and
*no value* where the paper shows a figure but states no number. Every *differ* links the docs
page that explains it.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

from derail._data import DATA, DOCS
from derail.errors import InputError
from derail.io import atomic_write, write_text
from derail.provenance import code_digest, digest

#: the paper's time axis of the Kobe run starts about this far into the PEER record (judged
#: by the main pulse, docs/model.md "The Kobe run")
KOBE_PAPER_AXIS_S = 3.0
SCENARIOS = DATA / "scenarios"


@dataclass
class Row:
    quantity: str
    paper: str
    ours: float | str
    verdict: str  # agree / differ / no value
    unit: str = ""
    note: str = ""


@dataclass
class Study:
    key: str
    title: str
    figures_of_paper: str
    rows: list = field(default_factory=list)
    figures: list = field(default_factory=list)
    explained_in: str = ""
    wall_s: float = 0.0
    cached: bool = False


def _within(ours, paper, rel):
    return "agree" if math.isfinite(ours) and abs(ours - paper) <= rel * abs(paper) else "differ"


# ------------------------------------------------------------------------------ studies
def geometry_study(out: Path, quick: bool) -> Study:
    from derail.contact.geometry import contact_tables
    from derail.contact.profiles import profile_label
    from derail.plot.figures import geometry_figure
    from derail.run.assembly import track_setup

    setup = track_setup()  # the default car on its own track, as its runs build the tables
    t = contact_tables(setup)
    st = Study("geometry", f"Contact geometry, {profile_label(setup.wheel)} wheel on "
               f"{profile_label(setup.rail)} rail (1:{1 / setup.inclination:.0f})", "Figs. 2-3",
               explained_in="docs/model.md")
    st.figures.append(geometry_figure(t, out / "fig02_03_geometry.png").name)
    ang = math.degrees(t.flange_angle)
    st.rows += [
        Row("largest flange contact angle", "70 deg (the wheel's flange)", ang,
            "agree" if abs(ang - 70.0) <= 2.0 else "differ", "deg", "within 2 deg"),
        Row("flange height over the rail crown", "about 30 mm", t.height_tip * 1e3,
            _within(t.height_tip * 1e3, 30.0, 0.1), "mm", "within 10 %"),
        Row("flange take-over y_J", "no value (Fig. 3 shows the jump)", t.y_jump * 1e3,
            "no value", "mm"),
        Row("flange tip over the crown y_tip", "no value", t.y_tip * 1e3, "no value", "mm"),
    ]
    return st


def mounting_study(out: Path, quick: bool) -> Study:
    from derail.plot.figures import mounting_figures
    from derail.studies import mounting as mt

    st = Study("mounting", "Single-wheelset flange mounting (section 6(1))", "Figs. 8-10",
               explained_in="docs/mounting.md")
    angles = [-0.05, 0.0, 0.05] if quick else [round(-0.05 + 0.01 * k, 3) for k in range(11)]
    mus = [0.25] if quick else [0.1, 0.25]
    for method in ("fastsim", "paper"):
        recs = mt.sweep(angles, mus, creep_method=method, out=out / f"mounting_{method}.h5")
        folder = out / f"mounting_{method}"
        folder.mkdir(exist_ok=True)
        st.figures += [str(Path(p).relative_to(out)) for p in mounting_figures(recs, folder)]

        def at(a, m=0.25, recs=recs):
            r = min(recs, key=lambda r: (abs(r["attack_angle_rad"] - a), abs(r["mu"] - m)))
            return r

        r0, rp, rn = at(0.0), at(0.05), at(-0.05)
        st.rows += [
            Row(f"{method}: mounting-limit Q/P at 0 rad, mu 0.25", "about 2.0",
                r0["limit_q_over_p"], _within(r0["limit_q_over_p"], 2.0, 0.15), "",
                "within 15 %"),
            Row(f"{method}: at +0.05 rad, over Nadal's value", "approaches 1 (Nadal)",
                rp["limit_q_over_p"] / rp["nadal_q_over_p"],
                _within(rp["limit_q_over_p"] / rp["nadal_q_over_p"], 1.0, 0.15), "",
                "within 15 % of Nadal"),
            Row(f"{method}: at -0.05 rad", "4 to 9", rn["limit_q_over_p"],
                "agree" if 4.0 <= rn["limit_q_over_p"] <= 9.0 else "differ", "",
                "inside the range"),
        ]
    return st


def _run_scenario(name, out_file, sets=None, duration=None):
    from derail.plot.figures import trajectory_figure
    from derail.run.simulate import build_model, load_scenario, simulate, static_equilibrium

    sc = load_scenario(SCENARIOS / name, sets or {})
    if duration is not None:
        sc.data["duration"] = duration
    res = simulate(sc, model=static_equilibrium(build_model(sc)))
    res.to_hdf5(out_file)
    trajectory_figure(res, out_file.with_suffix(".png"))
    return res


def irregularity_study(out: Path, quick: bool) -> Study:
    import numpy as np

    st = Study("irregularity", "Track irregularity run, 250 km/h (section 6(2))", "Fig. 11",
               explained_in="docs/track.md")
    res = _run_scenario("irregularity_250kmh.toml", out / "fig11_irregularity.h5",
                        duration=1.0 if quick else None)
    st.figures.append("fig11_irregularity.png")
    qp = float(np.max(res.indices()["max_Q_over_P"]))
    st.rows += [
        Row("derailed", "no value (Fig. 11 shows the response; no derailment reported)",
            "yes" if res.derailed else "no", "no value"),
        Row("largest Q/P of any wheel", "no value (Fig. 11 plots it)", qp, "no value"),
    ]
    return st


def kobe_study(out: Path, quick: bool) -> Study:
    from derail.run.result import wheel_label
    from derail.run.simulate import outcome_name

    st = Study("kobe", "1995 Hyogo-ken Nanbu record, JMA Kobe NS + UD, 200 km/h (6(3))",
               "Figs. 12-13", explained_in="docs/model.md")
    for pol in (-1, 1):
        res = _run_scenario("kobe_200kmh.toml", out / f"fig12_13_kobe_polarity{pol:+d}.h5",
                            {"excitation.lateral.polarity": pol},
                            duration=9.0 if quick else None)
        st.figures.append(f"fig12_13_kobe_polarity{pol:+d}.png")
        wheel = wheel_label(res.derail_wheel) if res.derailed else "none"
        st.rows += [
            Row(f"polarity {pol:+d}: outcome", "jumping derailment",
                outcome_name(res.derail_mode, res.derail_rocking) or (
                    "no derailment" + (f" (rocked {max(res.info['side_lift_m']) * 1e3:.0f} mm"
                                       ", landed)" if res.info["rocking"] else "")),
                "agree" if res.derail_mode == "jumping" else "differ"),
            Row(f"polarity {pol:+d}: wheel", "the right wheel of wheelset 2", wheel,
                "agree" if wheel == "the right wheel of wheelset 2" else "differ"),
            Row(f"polarity {pol:+d}: time on the paper's axis", "near 5.3 s",
                res.derail_time - KOBE_PAPER_AXIS_S if res.derailed else "no derailment",
                _within(res.derail_time - KOBE_PAPER_AXIS_S, 5.3, 0.1) if res.derailed
                else "differ",
                "s", f"within 10 %; ours is the PEER record's time less "
                     f"{KOBE_PAPER_AXIS_S:g} s (docs/model.md)"),
        ]
    return st


#: the paper's criterion for its 3DOF model: "only the ratio of Q/P (< 2)"
QP_LIMIT_3DOF = 2.0


def _curve(out: Path, name: str, quick: bool, **kw):
    from derail.studies.limit_curve import CurveOptions, limit_curve, parse_frequencies

    f = [1.0, 1.5, 2.0] if quick else parse_frequencies("0.5:3.0:0.25")
    opts = CurveOptions(frequencies=f, tol_m=0.01 if quick else 1e-3, **kw)
    return limit_curve(opts, out / f"limit_curve_{name}.h5")


def limit_curve_study(out: Path, quick: bool) -> Study:
    from derail.plot.figures import limit_curve_figure
    from derail.studies.uncertainty import PAPER_POINTS

    st = Study("limit-curve", "Derailment-limit curve, artificial lateral wave (6(4))",
               "Fig. 14", explained_in="docs/limit-curves.md")
    base = _curve(out, "39dof", quick)
    guard = _curve(out, "guard", quick, guard=True)
    nine = _curve(out, "9dof", quick, model="9dof")
    three = _curve(out, "3dof", quick, model="3dof", qp_limit=QP_LIMIT_3DOF)
    limit_curve_figure(base, out / "fig14_limit_curve.png",
                       title="derailment limit: 39-DOF model, guard, 9DOF and 3DOF",
                       others={"39-DOF with guard": guard, "9DOF plane model": nine,
                               f"3DOF plane model (Q/P > {QP_LIMIT_3DOF:g})": three},
                       paper_points=PAPER_POINTS)
    st.figures.append("fig14_limit_curve.png")
    tol = 0.01 if quick else 1e-3

    def modes(lo, hi):
        ms = sorted({p["mode"] for p in base if lo <= p["frequency_hz"] <= hi})
        return ", ".join(ms) or "(no point)"

    low, high = modes(0.0, 1.19), modes(1.51, 99.0)
    at15 = next((p["limit_amplitude_m"] * 1e3 for p in base if p["frequency_hz"] == 1.5),
                float("nan"))
    helped = [p["frequency_hz"] for p, g in zip(base, guard, strict=True)
              if g["limit_amplitude_m"] > p["limit_amplitude_m"] + tol]
    where = (f"{min(helped):g} to {max(helped):g} Hz" if helped else "nowhere")
    rocked = sum(1 for p in base if p.get("rocking"))
    st.rows += [
        Row("criteria of the curves", "39DOF direct; 3DOF only Q/P (< 2)",
            f"39DOF and guard: direct (flange tip past the crown, overturning by the body's "
            f"roll); 9DOF: Nadal's Q/P held 15 ms or lift over the flange height; 3DOF: Q/P "
            f"above {QP_LIMIT_3DOF:g} held 15 ms (zero load with Q counts)", "no value"),
        Row("mode below 1.2 Hz", "jumping", low, "agree" if low == "jumping" else "differ"),
        Row("mode above 1.5 Hz", "mounting", high, "agree" if high == "mounting" else "differ"),
        Row("limit at 1.5 Hz", "about 80 mm", at15, _within(at15, 80.0, 0.15), "mm",
            "within 15 %"),
        Row("where the guard raises the limit", "1.2 to 2.1 Hz only", where,
            "agree" if helped and min(helped) >= 1.2 and max(helped) <= 2.1 else "differ"),
        Row("limits a whole side's lift preceded (rocking)", "no value (no such outcome)",
            f"{rocked} of {len(base)}", "no value"),
    ]
    low9 = [(p["limit_amplitude_m"], q["limit_amplitude_m"])
            for p, q in zip(base, nine, strict=True) if p["frequency_hz"] < 1.5]
    dev = max((abs(a / b - 1.0) for a, b in low9), default=float("nan")) * 100
    above3 = all(p["limit_amplitude_m"] > q["limit_amplitude_m"]
                 for p, q in zip(base, three, strict=True))
    st.rows += [
        Row("39DOF against 9DOF below 1.5 Hz, largest difference", "almost the same", dev,
            "agree" if dev <= 20.0 else "differ", "%", "within 20 %"),
        Row("39DOF limit above the 3DOF limit at every frequency", "yes",
            "yes" if above3 else "no", "agree" if above3 else "differ"),
    ]
    for name, pts in (("9DOF", nine), ("3DOF", three)):
        v = next((p["limit_amplitude_m"] * 1e3 for p in pts if p["frequency_hz"] == 1.5),
                 float("nan"))
        st.rows.append(Row(f"{name} plane model: limit at 1.5 Hz", "no value (Fig. 14 plots "
                           "it)", v, "no value", "mm"))
    return st


#: where ``derail uncertainty`` writes the band of the default car, and its 3DOF twin
BAND_DIR = Path("results/uncertainty")
BAND_3DOF_DIR = Path("results/uncertainty-3dof")


def band_study(out: Path, quick: bool, band: Path = BAND_DIR,
               band_3dof: Path = BAND_3DOF_DIR) -> Study:
    """The paper's statements against the band of the uncertain values: read from the files
    ``derail uncertainty`` wrote (this study runs nothing: a band costs a curve per sample)."""
    from derail.plot.band_figures import band_figure
    from derail.studies import uncertainty as uq

    st = Study("band", "The paper's statements inside the band of the uncertain values",
               "Fig. 14", explained_in="docs/uncertainty.md")
    path = Path(band) / "uncertainty.h5"
    how = f"derail uncertainty -o {band}"
    if not path.exists():
        st.rows.append(Row("the band of the uncertain values", "no value", f"not computed: "
                           f"run `{how}` first", "no value"))
        return st
    res = uq.read_uncertainty(path)
    b = uq.band(res)
    n = b["samples"]
    band_figure(b, out / "fig14_band.png", paper_points=uq.PAPER_POINTS,
                title=f"derailment limit: nominal and the band of {n} samples")
    st.figures.append("fig14_band.png")
    fs = b["frequency_hz"]
    if 1.5 in fs:
        j = fs.index(1.5)
        lo, hi = b["p05_m"][j] * 1e3, b["p95_m"][j] * 1e3
        st.rows.append(Row("limit at 1.5 Hz: 5-95 % band", "about 80 mm",
                           f"{lo:.0f} to {hi:.0f} mm ({n} samples)",
                           "agree" if lo <= 80.0 <= hi else "differ", "",
                           "agree: the paper's value inside the band"))

    def share(test):
        return uq.share_of_samples(res, test)

    low = share(lambda pts: all(p.mode == "jumping" for f, p in pts.items() if f < 1.2))
    high = share(lambda pts: all(p.mode == "mounting" for f, p in pts.items() if f > 1.5))
    st.rows += [Row("every limit below 1.2 Hz by jumping: share of samples", "jumping",
                    low * 100, "agree" if low >= 0.5 else "differ", "%",
                    "agree: at least half the samples"),
                Row("every limit above 1.5 Hz by mounting: share of samples", "mounting",
                    high * 100, "agree" if high >= 0.5 else "differ", "%",
                    "agree: at least half the samples")]
    st.rows.append(_above_3dof(res, Path(band_3dof) / "uncertainty.h5", band_3dof))
    return st


def _above_3dof(res, path: Path, folder) -> Row:
    """The share of samples whose 39DOF limit is above their 3DOF limit at every frequency
    (the same samples: the same vehicle file, seed, size and frequencies)."""
    from derail.studies import uncertainty as uq

    q = "39DOF limit above the 3DOF limit at every frequency: share of samples"
    o = res["options"]
    c = o.curve
    cmd = (f"derail uncertainty --model 3dof --qp-limit {QP_LIMIT_3DOF:g} --samples "
           f"{o.samples} --seed {o.seed} --frequencies "
           f"{','.join(f'{f:g}' for f in sorted(c.frequencies))} --tol {c.tol_m:g} "
           f"--amp-max {c.amp_max_m:g} --speed-kmh {c.speed_kmh:g} -o {folder}")
    if not path.exists():
        return Row(q, "yes", f"no 3DOF band: run `{cmd}`", "no value")
    other = uq.read_uncertainty(path)
    oo = other["options"]
    if ((oo.samples, oo.seed, sorted(oo.curve.frequencies)) != (o.samples, o.seed,
                                                                 sorted(o.curve.frequencies))
            or [s.values for s in other["samples"]] != [s.values for s in res["samples"]]):
        return Row(q, "yes", f"the 3DOF band is of other samples: run `{cmd}`", "no value")
    three = {s.sample: {p.frequency_hz: p.limit_amplitude_m for p in s.points}
             for s in other["samples"]}
    if set(three) != {s.sample for s in res["samples"]}:
        return Row(q, "yes", f"the 3DOF band is of other samples: run `{cmd}`", "no value")
    sh = sum(all(p.limit_amplitude_m > three[s.sample][p.frequency_hz] for p in s.points)
             for s in res["samples"]) / len(res["samples"])
    return Row(q, "yes", sh * 100, "agree" if sh >= 0.5 else "differ", "%",
               "agree: at least half the samples")


STUDIES = {"geometry": geometry_study, "mounting": mounting_study,
           "irregularity": irregularity_study, "kobe": kobe_study,
           "limit-curve": limit_curve_study, "band": band_study}
#: studies that only read files other commands wrote: never cached, always read afresh
READ_ONLY = ("band",)


# --------------------------------------------------------------------------- driver
def _inputs(key: str, quick: bool) -> dict:
    """What a study's numbers depend on: its name and size, the package's code, every data
    file (profiles, vehicles, materials, scenarios, records)."""
    files = sorted(p for p in DATA.rglob("*") if p.is_file() and p.suffix not in (".py", ".pyc"))
    return {"study": key, "quick": str(bool(quick)), "package code": code_digest(),
            "data files": digest(*[x for p in files
                                   for x in (str(p.relative_to(DATA)), p.read_bytes())])}


def _store(path: Path, inputs: dict):
    from derail.studies.store import Store

    return Store(path, "paper study", inputs, key=lambda p: p["key"])


def _load(path: Path, inputs: dict):
    """The study cached in ``path``, or None (absent, damaged, or of other inputs)."""
    store = _store(path, inputs)
    try:
        store.load()
    except InputError:
        return None
    d = store.points.get(inputs["study"])
    if d is None:
        return None
    try:
        d = {**d, "rows": [Row(**r) for r in d["rows"]], "cached": True}
        return Study(**d)
    except (TypeError, KeyError):
        return None


def _save(st: Study, path: Path, inputs: dict) -> None:
    import dataclasses

    _store(path, inputs).add(dataclasses.asdict(st))


def run_report(out, *, quick: bool = False, only=None, progress=None, band=BAND_DIR,
               band_3dof=BAND_3DOF_DIR) -> dict:
    """Run (or read back) every study, write ``out/report.md``; returns
    {"studies": [Study], "wall_s": s, "report": path}. ``band``, ``band_3dof``: the folders
    of ``derail uncertainty`` the band study reads."""
    out = Path(out)
    names = list(STUDIES) if not only else list(only)
    bad = [n for n in names if n not in STUDIES]
    if bad:
        raise InputError(f"unknown study {bad[0]!r}: choose from {', '.join(STUDIES)}")
    (out / "cache").mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    studies = []
    for k, name in enumerate(names):
        if name in READ_ONLY:
            t1 = time.perf_counter()
            st = band_study(out, quick, band, band_3dof)
            st.wall_s = time.perf_counter() - t1
            studies.append(st)
            if progress is not None:
                progress(k + 1, len(names), f"{name} read")
            continue
        inputs = _inputs(name, quick)
        cache = out / "cache" / f"{name}-{digest(json.dumps(inputs, sort_keys=True))}.h5"
        st = _load(cache, inputs)
        if st is None:
            if progress is not None:
                progress(k, len(names), f"running {name}")
            t1 = time.perf_counter()
            st = STUDIES[name](out, quick)
            st.wall_s = time.perf_counter() - t1
            _save(st, cache, inputs)
        studies.append(st)
        if progress is not None:
            progress(k + 1, len(names), f"{name} done")
    wall = time.perf_counter() - t0
    report = out / "report.md"
    write_text(report, render(studies, quick, wall, out))
    return {"studies": studies, "wall_s": wall, "report": report}


def _fmt(v) -> str:
    if isinstance(v, float):
        return "nan" if not math.isfinite(v) else f"{v:.3g}" if abs(v) < 100 else f"{v:.1f}"
    return str(v)


def docs_link(page: str, out: Path | None = None) -> str:
    """The link from the report in ``out`` to ``page`` ("docs/model.md"): the page, with the
    figures it shows, is copied into ``out``/docs, so that the link holds wherever the
    results folder goes and from an installed wheel (which ships the pages as derail.docs)."""
    import re

    name = Path(page).name
    src = DOCS / name
    if out is None or not src.exists():
        return page
    dst = Path(out) / "docs"
    (dst / "figures").mkdir(parents=True, exist_ok=True)
    text = src.read_text()
    for fig in set(re.findall(r"\(figures/([^)\s]+\.png)\)", text)):
        if (DOCS / "figures" / fig).exists():
            with atomic_write(dst / "figures" / fig, binary=True) as f:
                f.write((DOCS / "figures" / fig).read_bytes())
    write_text(dst / name, text)
    return f"docs/{name}"


def render(studies, quick: bool, wall: float, out: Path | None = None) -> str:
    from derail import __version__

    lines = ["# derail reproduces the paper: report", "",
             f"derail {__version__}, code {code_digest()}; "
             + ("**quick variant** (reduced sets, coarse tolerance: a smoke test, not the "
                "paper comparison)" if quick else "full studies on the default inputs") + ".",
             "Agree: our number is within the tolerance of the row; differ: it is not (the "
             "linked page explains why); no value: the paper shows a figure but states no "
             "number.", "", "## Summary", "",
             "| study | paper's figures | quantity | paper | ours | verdict |",
             "|---|---|---|---|---|---|"]
    for st in studies:
        for r in st.rows:
            unit = f" {r.unit}" if r.unit and isinstance(r.ours, float) else ""
            lines.append(f"| {st.key} | {st.figures_of_paper} | {r.quantity} | {r.paper} | "
                         f"{_fmt(r.ours)}{unit} | {r.verdict} |")
    for st in studies:
        lines += ["", f"## {st.title} ({st.figures_of_paper})", ""]
        lines += ["| quantity | paper | ours | verdict | tolerance |", "|---|---|---|---|---|"]
        for r in st.rows:
            unit = f" {r.unit}" if r.unit and isinstance(r.ours, float) else ""
            lines.append(f"| {r.quantity} | {r.paper} | {_fmt(r.ours)}{unit} | {r.verdict} | "
                         f"{r.note} |")
        if any(r.verdict == "differ" for r in st.rows):
            lines += ["", f"Where we differ, [{st.explained_in}]({docs_link(st.explained_in, out)})"
                          " explains why."]
        lines += [""] + [f"![{f}]({f})" for f in st.figures]
        lines += ["", f"Study wall time: {st.wall_s:.1f} s"
                  + (" (read back from the cache)" if st.cached else "") + "."]
    lines += ["", f"Report wall time: {wall:.1f} s."]
    return "\n".join(lines) + "\n"
