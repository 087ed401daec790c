"""Study benchmark (issue 30): runs per point and wall of the studies, the previous search
beside the current one in the same run on this machine.

* record limit, Kobe NS + UD, both polarities: bisection of [0, scale_max] per polarity
  (previous) against the margin search with the mirror image (current);
* running-safety diagram T = 0.1 to 2.0 s every 0.1 s, both polarities: alike, and the
  current search with chains of two periods (the previous chain length) for comparison;
* default curve and guard curve (0.5 to 3.0 Hz, 1 mm): bisection of every point on its own
  (previous) against the margin search in chains (current);
* uncertainty study, 16 samples (``--band``): from the nominal limit (current) against the
  same samples' curves by the plain sweep (previous);
* the full paper report, every study computed (``--paper``), its limit curves by bisection
  (previous) and by the margin search (current).

    python benchmarks/bench_studies.py [--quick] [--band] [--paper]

``--quick``: periods 0.5, 1.0, 1.5 s only. Rewrites its section of RESULTS.md (not with
--quick). Compiled kernels are warmed first (a run each), so the walls are steady state.
"""

from __future__ import annotations

import argparse
import functools
import json
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
K = ROOT / "data" / "records" / "kobe_kjma_rsn1106"


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def _scale_points(pts) -> dict:
    ran = [p for p in pts if "mirror image" not in p.note]
    runs = sum(len(p.runs) for p in ran)
    return {"points": len(pts), "points_run": len(ran), "runs": runs,
            "runs_per_point": runs / len(pts),
            "scales": [round(p.critical_scale, 4) for p in pts]}


def record_cases(quick: bool) -> dict:
    from derail.studies.records import record_limit as rl
    from derail.studies.records import safety_diagram as sd
    from derail.studies.records.record_options import RecordOptions

    ns, ud = str(K / "RSN1106_KOBE_KJM000.AT2"), str(K / "RSN1106_KOBE_KJM-UP.AT2")
    out = {}
    for name, search, mirror in (("previous", "bisection", False), ("current", "margin", True)):
        o = RecordOptions(ns, ud, search=search)
        wall, res = timed(lambda o=o, m=mirror: rl.record_limit(o, mirror=m))
        out[f"record_limit_{name}"] = {"wall_s": wall, **_scale_points(res["points"])}
    periods = [0.5, 1.0, 1.5] if quick else sd.parse_periods("0.1:2.0:0.1")
    chain = sd.DIAGRAM_CHAIN
    with tempfile.TemporaryDirectory() as tmp:
        for name, search, mirror, length in (("previous", "bisection", False, chain),
                                             ("current", "margin", True, chain),
                                             ("chains_of_two", "margin", True, 2)):
            o = RecordOptions(ns, ud, search=search, tol=0.02)
            sd.DIAGRAM_CHAIN = length
            try:
                wall, pts = timed(lambda o=o, n=name, m=mirror: sd.safety_diagram(
                    o, periods, Path(tmp) / f"{n}.h5", mirror=m))
            finally:
                sd.DIAGRAM_CHAIN = chain
            out[f"safety_diagram_{name}"] = {"wall_s": wall, "chain": length,
                                             **_scale_points(pts)}
    return out


def curve_cases() -> dict:
    """The default curve and the guard curve, each by bisection of every point on its own
    (previous) and by the margin search in chains (current)."""
    from derail.studies.curves import limit_curve as lc
    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.engine import fields

    out = {}
    for curve, guard in (("default_curve", False), ("guard_curve", True)):
        for name, search in (("previous", "bisection"), ("current", "margin")):
            opts = CurveOptions(frequencies=fields.parse_frequencies("0.5:3.0:0.25"),
                                   guard=guard, search=search)
            with tempfile.TemporaryDirectory() as tmp:
                wall, pts = timed(lambda o=opts, t=tmp: lc.limit_curve(o, Path(t) / "c.h5"))
            runs = sum(len(p.runs) for p in pts)
            out[f"{curve}_{name}"] = {
                "wall_s": wall, "points": len(pts), "runs": runs,
                "runs_per_point": runs / len(pts),
                "limits_mm": [round(p.limit_amplitude_m * 1e3, 3) for p in pts]}
    return out


def band_case() -> dict:
    """The 16-sample study (each sample's searches start from the nominal limit) and, as the
    baseline, the same 16 samples' curves by the plain curve sweep (chains of neighbouring
    frequencies, each chain's first point from scratch)."""
    from derail.studies.curves import limit_curve as lc
    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.engine import fields
    from derail.studies.uncertainty import sampling, uncertainty_options
    from derail.studies.uncertainty import uncertainty_study as uq
    from derail.studies.uncertainty.uncertainty_options import UncertaintyOptions

    uo = UncertaintyOptions(CurveOptions(frequencies=fields.parse_frequencies(
        "0.5:3.0:0.25")), samples=16, seed=1)
    with tempfile.TemporaryDirectory() as tmp:
        wall, res = timed(lambda: uq.uncertainty(uo, Path(tmp) / "u.h5"))
    pts = [p for s in res["samples"] for p in s.points]
    runs = sum(len(p.runs) for p in pts)
    nominal = sum(len(p.runs) for p in res["nominal"])
    values = sampling.draw(uncertainty_options.vehicle_of(uo.curve), 16, 1)
    t0 = time.perf_counter()
    plain = [lc.limit_curve(uq.sample_options(uo.curve, v)) for v in values]
    wall_plain = time.perf_counter() - t0
    plain_runs = sum(len(p.runs) for c in plain for p in c)
    differ = sum(p.limit_amplitude_m != q.limit_amplitude_m
                 for s, c in zip(res["samples"], plain, strict=True)
                 for p, q in zip(s.points, c, strict=True))
    return {"wall_s": wall, "samples": 16, "sample_points": len(pts), "sample_runs": runs,
            "runs_per_sample_point": runs / len(pts), "nominal_runs": nominal,
            "nominal_runs_per_point": nominal / len(res["nominal"]),
            "plain_wall_s": wall_plain, "plain_runs": plain_runs,
            "plain_runs_per_point": plain_runs / len(pts), "limits_that_differ": differ}


def paper_case(search: str) -> dict:
    """The full paper report in a new folder (every study computed; kernels warm), its limit
    curves by ``search`` (bisection: the previous search; the other studies do not search)."""
    from derail.report.paper import run_report
    from derail.studies.curves import curve_options

    plain = curve_options.CurveOptions
    curve_options.CurveOptions = functools.partial(plain, search=search)  # read by _curve
    try:
        with tempfile.TemporaryDirectory() as tmp:
            wall, rep = timed(lambda: run_report(Path(tmp), band=Path(tmp) / "none",
                                                 band_3dof=Path(tmp) / "none"))
    finally:
        curve_options.CurveOptions = plain
    return {"wall_s": wall, "studies": {st.key: round(st.wall_s, 1) for st in rep["studies"]}}


def main() -> None:
    from _machine import machine_info

    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--band", action="store_true")
    ap.add_argument("--paper", action="store_true")
    a = ap.parse_args()
    from derail.run.simulate import simulate

    t0 = time.perf_counter()
    simulate("artificial_wave", duration_s=0.2)  # compile or load the kernels first
    res = {"machine": machine_info(), "warm_up_s": time.perf_counter() - t0}
    res.update(record_cases(a.quick))
    res.update(curve_cases())
    if a.band:
        res["uncertainty_16"] = band_case()
    if a.paper:
        res["paper_report_previous"] = paper_case("bisection")
        res["paper_report"] = paper_case("margin")
    print(json.dumps(res, indent=1))
    if not a.quick:
        (HERE / "results").mkdir(exist_ok=True)
        (HERE / "results" / "studies.json").write_text(json.dumps(res, indent=1))
        write_markdown(res)


def write_markdown(r) -> None:
    from _machine import write_section

    m = r["machine"]
    lines = ["<!-- studies: written by benchmarks/bench_studies.py -->", "",
             "## Studies at the fewest runs (issue 30)", "",
             f"Machine: {m['cpu']}, {m['logical_cores']} cores, Python {m['python']}, numba "
             f"{m['numba']}; threads: one per core. Previous and current search in the same "
             "run, one after the other (`python benchmarks/bench_studies.py"
             + (" --band" if "uncertainty_16" in r else "")
             + (" --paper" if "paper_report" in r else "") + "`).", "",
             "| study | search | points (run) | runs | runs per point | wall [s] |",
             "|---|---|---|---|---|---|"]
    rows = (("record_limit", "record limit, Kobe NS + UD, both polarities",
             (("previous", "bisection, both polarities run"),
              ("current", "margin search, mirror image"))),
            ("safety_diagram", "safety diagram T = 0.1-2.0 s, both polarities",
             (("previous", "bisection, both polarities run"),
              ("chains_of_two", "margin search from the neighbour, mirror image, chains of 2"),
              ("current", "margin search from the neighbour, mirror image, chains of "
                          f"{r['safety_diagram_current']['chain']}"))),
            ("default_curve", "default curve 0.5-3.0 Hz, 1 mm",
             (("previous", "bisection of every point"), ("current", "margin search, chains"))),
            ("guard_curve", "guard curve 0.5-3.0 Hz, 1 mm",
             (("previous", "bisection of every point"), ("current", "margin search, chains"))))
    for key, what, hows in rows:
        for name, how in hows:
            x = r[f"{key}_{name}"]
            run = f"{x['points']} ({x['points_run']})" if "points_run" in x else x["points"]
            lines.append(f"| {what} | {how} | {run} | {x['runs']} "
                         f"| {x['runs_per_point']:.2f} | {x['wall_s']:.1f} |")
    if "uncertainty_16" in r:
        u = r["uncertainty_16"]
        lines.append(f"| uncertainty, 16 samples x 11 frequencies | each curve by the plain "
                     f"sweep | {u['sample_points']} | {u['plain_runs']} | "
                     f"{u['plain_runs_per_point']:.2f} | {u['plain_wall_s']:.1f} |")
        lines.append(f"| uncertainty, 16 samples x 11 frequencies | from the nominal limit | "
                     f"{u['sample_points']} | {u['sample_runs']} + {u['nominal_runs']} "
                     f"(nominal) | {u['runs_per_sample_point']:.2f} | {u['wall_s']:.1f} |")
    for key, how in (("paper_report_previous", "curves by bisection"),
                     ("paper_report", "curves by the margin search")):
        if key in r:
            lines.append(f"| full paper report, every study computed | {how} | | | | "
                         f"{r[key]['wall_s']:.1f} |")
    d0, d1 = r["safety_diagram_previous"], r["safety_diagram_current"]
    same = {c: sum(abs(a - b) <= 1.0 + 1e-9 for a, b in zip(
        r[f"{c}_previous"]["limits_mm"], r[f"{c}_current"]["limits_mm"], strict=True))
        for c in ("default_curve", "guard_curve")}
    lines += ["", f"Safety diagram wall, current / previous: {d1['wall_s'] / d0['wall_s']:.2f} "
              f"(chains of two: {r['safety_diagram_chains_of_two']['wall_s'] / d0['wall_s']:.2f})."
              f" Record-limit scales, previous {r['record_limit_previous']['scales']}, current "
              f"{r['record_limit_current']['scales']} (bisection's grid is scale_max / 2^n, "
              "the margin search's k x tol: both proven within tol). Curve limits within the "
              "tolerance (1 mm) of bisection's: default "
              f"{same['default_curve']} of {r['default_curve_current']['points']}, guard "
              f"{same['guard_curve']} of {r['guard_curve_current']['points']}."
              + (f" Sample limits that differ between the plain sweep and the continuation: "
                 f"{r['uncertainty_16']['limits_that_differ']} of "
                 f"{r['uncertainty_16']['sample_points']}." if "uncertainty_16" in r else "")
              + (f" Paper report by study [s], curves by bisection "
                 f"{r['paper_report_previous']['studies']}, by the margin search "
                 f"{r['paper_report']['studies']}." if "paper_report" in r else ""), "",
              "<!-- /studies -->"]
    write_section("studies", lines)


if __name__ == "__main__":
    main()
