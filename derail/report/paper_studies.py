"""The studies of the paper's report: each runs (or reads) what one part of section 6 shows
and sets our number beside the paper's statement, a ``Row`` per statement (agree, differ, or
no value where the paper states no number), with its figures."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path

from derail._data import DATA
from derail.errors import PlausibilityWarning


@dataclass
class Row:
    """One statement of the paper: the quantity, the paper's value, ours, the verdict
    (agree / differ / no value), the unit and a note (the tolerance)."""

    quantity: str
    paper: str
    ours: float | str
    verdict: str  # agree / differ / no value
    unit: str = ""
    note: str = ""


@dataclass
class Study:
    """One study of the report: its rows, figures, the docs page that explains a difference,
    its wall time and whether it was read back from the cache."""

    key: str
    title: str
    figures_of_paper: str
    rows: list = field(default_factory=list)
    figures: list = field(default_factory=list)
    explained_in: str = ""
    wall_s: float = 0.0
    cached: bool = False


#: the paper's time axis of the Kobe run starts about this far into the PEER record (judged
#: by the main pulse, docs/model.md "The Kobe run")
KOBE_PAPER_AXIS_S = 3.0
SCENARIOS = DATA / "scenarios"
#: the representative car every study runs unless told otherwise
DEFAULT_CAR = "shinkansen"


def _within(ours, paper, rel):
    return "agree" if math.isfinite(ours) and abs(ours - paper) <= rel * abs(paper) else "differ"


# ------------------------------------------------------------------------------ studies
def geometry_study(out: Path, quick: bool, vehicle: str = DEFAULT_CAR) -> Study:
    from derail.contact.geometry import contact_tables
    from derail.contact.profiles import profile_label
    from derail.plot.input_figures import geometry_figure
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


def mounting_study(out: Path, quick: bool, vehicle: str = DEFAULT_CAR) -> Study:
    from derail.plot.mounting_figures import mounting_figures
    from derail.studies.analyses import mounting as mt

    st = Study("mounting", "Single-wheelset flange mounting (section 6(1))", "Figs. 8-10",
               explained_in="docs/mounting.md")
    angles = [-0.05, 0.0, 0.05] if quick else [round(-0.05 + 0.01 * k, 3) for k in range(11)]
    mus = [0.25] if quick else [0.1, 0.25]
    for method in ("fastsim", "paper"):
        recs = own_file(mt.sweep, angles, mus, creep_method=method,
                        out=out / f"mounting_{method}.h5")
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


def _run_scenario(name, out_file, sets=None, duration=None, paper_axis_s=None):
    from derail.plot.run_figure import trajectory_figure
    from derail.run.assembly import build_model, static_equilibrium
    from derail.run.scenario import load_scenario
    from derail.run.simulate import simulate

    sc = load_scenario(SCENARIOS / name, sets or {})
    if duration is not None:
        sc.data["duration"] = duration
    res = simulate(sc, model=static_equilibrium(build_model(sc)))
    res.to_hdf5(out_file)
    trajectory_figure(res, out_file.with_suffix(".png"), paper_axis_s=paper_axis_s)
    return res


def irregularity_study(out: Path, quick: bool, vehicle: str = DEFAULT_CAR) -> Study:
    import numpy as np

    st = Study("irregularity", "Track irregularity run, 250 km/h (section 6(2))", "Fig. 11",
               explained_in="docs/track.md")
    res = _run_scenario("irregularity_250kmh.toml", out / "fig11_irregularity.h5",
                        {"vehicle.name": vehicle}, duration=1.0 if quick else None)
    st.figures.append("fig11_irregularity.png")
    qp = float(np.max(res.indices()["max_q_over_p"]))
    st.rows += [
        Row("derailed", "no value (Fig. 11 shows the response; no derailment reported)",
            "yes" if res.derailed else "no", "no value"),
        Row("largest Q/P of any wheel", "no value (Fig. 11 plots it)", qp, "no value"),
    ]
    return st


def kobe_study(out: Path, quick: bool, vehicle: str = DEFAULT_CAR) -> Study:
    from derail.run.result import wheel_label
    from derail.run.simulate import outcome_name

    st = Study("kobe", "1995 Hyogo-ken Nanbu record, JMA Kobe NS + UD, 200 km/h (6(3))",
               "Figs. 12-13", explained_in="docs/model.md")
    for pol in (-1, 1):
        res = _run_scenario("kobe_200kmh.toml", out / f"fig12_13_kobe_polarity{pol:+d}.h5",
                            {"excitation.lateral.polarity": pol, "vehicle.name": vehicle},
                            duration=9.0 if quick else None, paper_axis_s=KOBE_PAPER_AXIS_S)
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
#: the 3DOF curve's bracket [m]: the plane model has no overturning and, at 0.5 Hz, a car
#: with a soft air spring does not reach Q/P 2 below 1 m (the paper-fit car: 2.5 m)
PLANE_AMP_MAX_M = 4.0


def _curve(out: Path, name: str, quick: bool, vehicle: str = DEFAULT_CAR, **kw):
    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.curves.limit_curve import limit_curve
    from derail.studies.engine.fields import parse_frequencies

    f = [1.0, 1.5, 2.0] if quick else parse_frequencies("0.5:3.0:0.25")
    sc = {} if vehicle == DEFAULT_CAR else {"scenario": {"vehicle": {"name": vehicle}}}
    opts = CurveOptions(frequencies=f, tol_m=0.01 if quick else 1e-3, **sc, **kw)
    return own_file(limit_curve, opts, out / f"limit_curve_{name}.h5")


def own_file(study, *args, **kw):
    """A study into a file the report owns: resumed when it holds the same inputs (an
    interrupted report), replaced when it holds others (the report's cache for these
    inputs is gone, so the file is of an earlier code or input)."""
    from derail.studies.engine.store import OtherInputs

    try:
        return study(*args, **kw)
    except OtherInputs:
        return study(*args, fresh=True, **kw)


def limit_curve_study(out: Path, quick: bool, vehicle: str = DEFAULT_CAR) -> Study:
    from derail.plot.curve_figure import limit_curve_figure
    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.uncertainty.uncertainty_file import PAPER_POINTS

    st = Study("limit-curve", "Derailment-limit curve, artificial lateral wave (6(4))",
               "Fig. 14", explained_in="docs/limit-curves.md")
    base = _curve(out, "39dof", quick, vehicle)
    guard = _curve(out, "guard", quick, vehicle, guard=True)
    nine = _curve(out, "9dof", quick, vehicle, model="9dof")
    with warnings.catch_warnings():  # the 4 m bracket is meant: no plausibility warning
        warnings.simplefilter("ignore", PlausibilityWarning)
        three = _curve(out, "3dof", quick, vehicle, model="3dof", qp_limit=QP_LIMIT_3DOF,
                       amp_max_m=PLANE_AMP_MAX_M)
    # the axis to the 39-DOF curves and the paper's marks: the plane models' larger limits at
    # low frequency are named at the top edge
    top = 1.3 * max([p["limit_amplitude_m"] for c in (base, guard, nine) for p in c
                     if math.isfinite(p["limit_amplitude_m"])] + [a for _, a, _ in PAPER_POINTS])
    limit_curve_figure(base, out / "fig14_limit_curve.png",
                       title=f"derailment limit (Fig. 14): {Path(vehicle).stem} car, "
                             f"{CurveOptions.speed_kmh:g} km/h, artificial lateral wave; "
                             "39-DOF model, with guard, 9DOF and 3DOF",
                       label="39-DOF", top_m=top,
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


def band_study(out: Path, quick: bool, band: Path | None = None,
               band_3dof: Path | None = None) -> Study:
    """The paper's statements against the band of the uncertain values: read from the files
    ``derail uncertainty`` wrote in the folders ``band`` (the 39DOF band) and ``band_3dof``
    (the same samples' 3DOF band); this study runs nothing: a band costs a curve per
    sample."""
    from derail.plot.band_figures import band_figure
    from derail.studies.uncertainty import band as bands
    from derail.studies.uncertainty import uncertainty_study as uq
    from derail.studies.uncertainty.uncertainty_file import PAPER_POINTS

    st = Study("band", "The paper's statements inside the band of the uncertain values",
               "Fig. 14", explained_in="docs/uncertainty.md")
    if band is None:
        st.rows.append(Row("the band of the uncertain values", "no value", "no band folder "
                           "given (`band`: the folder of `derail uncertainty`)", "no value"))
        return st
    path = Path(band) / "uncertainty.h5"
    how = f"derail uncertainty -o {band}"
    if not path.exists():
        st.rows.append(Row("the band of the uncertain values", "no value", f"not computed: "
                           f"run `{how}` first", "no value"))
        return st
    res = uq.read_uncertainty(path)
    b = bands.band(res)
    n = b["samples"]
    band_figure(b, out / "fig14_band.png", paper_points=PAPER_POINTS,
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
        return bands.share_of_samples(res, test)

    low = share(lambda pts: all(p.mode == "jumping" for f, p in pts.items() if f < 1.2))
    high = share(lambda pts: all(p.mode == "mounting" for f, p in pts.items() if f > 1.5))
    st.rows += [Row("every limit below 1.2 Hz by jumping: share of samples", "jumping",
                    low * 100, "agree" if low >= 0.5 else "differ", "%",
                    "agree: at least half the samples"),
                Row("every limit above 1.5 Hz by mounting: share of samples", "mounting",
                    high * 100, "agree" if high >= 0.5 else "differ", "%",
                    "agree: at least half the samples")]
    if band_3dof is not None:
        st.rows.append(_above_3dof(res, Path(band_3dof) / "uncertainty.h5", band_3dof))
    return st


def _above_3dof(res, path: Path, folder) -> Row:
    """The share of samples whose 39DOF limit is above their 3DOF limit at every frequency
    (the same samples: the same vehicle file, seed, size and frequencies)."""
    from derail.studies.uncertainty import uncertainty_study as uq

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
#: studies whose numbers do not depend on the car's values (the profiles' geometry; a single
#: wheelset under preset loads, the default car's wheelset): run once, shown for every car
SAME_FOR_EVERY_CAR = ("geometry", "mounting", "band")
