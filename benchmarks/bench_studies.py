"""Study benchmark (issue 30): runs per point and wall of the studies, the previous search
beside the current one in the same run on this machine.

* record limit, Kobe NS + UD, both polarities: bisection of [0, scale_max] per polarity
  (previous) against the margin search with the mirror image (current);
* running-safety diagram T = 0.1 to 2.0 s every 0.1 s, both polarities: alike;
* default curve (0.5 to 3.0 Hz, 1 mm): the margin search (unchanged, for the table);
* uncertainty study, 16 samples (``--band``): from the nominal limit (current) against the
  same samples' curves by the plain sweep (previous);
* the full paper report, every study computed (``--paper``).

    python benchmarks/bench_studies.py [--quick] [--band] [--paper]

``--quick``: periods 0.5, 1.0, 1.5 s only. Rewrites its section of RESULTS.md (not with
--quick). Compiled kernels are warmed first (a run each), so the walls are steady state.
"""

from __future__ import annotations

import argparse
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
    from derail.studies.record_limit import (
        RecordOptions,
        parse_periods,
        record_limit,
        safety_diagram,
    )

    ns, ud = str(K / "RSN1106_KOBE_KJM000.AT2"), str(K / "RSN1106_KOBE_KJM-UP.AT2")
    out = {}
    for name, search, mirror in (("previous", "bisection", False), ("current", "margin", True)):
        o = RecordOptions(ns, ud, search=search)
        wall, res = timed(lambda o=o, m=mirror: record_limit(o, mirror=m))
        out[f"record_limit_{name}"] = {"wall_s": wall, **_scale_points(res["points"])}
    periods = [0.5, 1.0, 1.5] if quick else parse_periods("0.1:2.0:0.1")
    with tempfile.TemporaryDirectory() as tmp:
        for name, search, mirror in (("previous", "bisection", False),
                                     ("current", "margin", True)):
            o = RecordOptions(ns, ud, search=search, tol=0.02)
            wall, pts = timed(lambda o=o, n=name, m=mirror: safety_diagram(
                o, periods, Path(tmp) / f"{n}.h5", mirror=m))
            out[f"safety_diagram_{name}"] = {"wall_s": wall, **_scale_points(pts)}
    return out


def curve_case() -> dict:
    from derail.studies import limit_curve as lc

    with tempfile.TemporaryDirectory() as tmp:
        opts = lc.CurveOptions(frequencies=lc.parse_frequencies("0.5:3.0:0.25"))
        wall, pts = timed(lambda: lc.limit_curve(opts, Path(tmp) / "c.h5"))
    runs = sum(len(p.runs) for p in pts)
    return {"wall_s": wall, "points": len(pts), "runs": runs, "runs_per_point": runs / len(pts),
            "limits_mm": [round(p.limit_amplitude_m * 1e3, 1) for p in pts]}


def band_case() -> dict:
    """The 16-sample study (each sample's searches start from the nominal limit) and, as the
    baseline, the same 16 samples' curves by the plain curve sweep (chains of neighbouring
    frequencies, each chain's first point from scratch)."""
    from derail.studies import limit_curve as lc
    from derail.studies import uncertainty as uq

    uo = uq.UncertaintyOptions(lc.CurveOptions(frequencies=lc.parse_frequencies(
        "0.5:3.0:0.25")), samples=16, seed=1)
    with tempfile.TemporaryDirectory() as tmp:
        wall, res = timed(lambda: uq.uncertainty(uo, Path(tmp) / "u.h5"))
    pts = [p for s in res["samples"] for p in s.points]
    runs = sum(len(p.runs) for p in pts)
    nominal = sum(len(p.runs) for p in res["nominal"])
    values = uq.draw(uq.vehicle_of(uo.curve), 16, 1)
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


def paper_case() -> dict:
    """The full paper report in a new folder (every study computed; kernels warm)."""
    from derail.studies.paper import run_report

    with tempfile.TemporaryDirectory() as tmp:
        wall, rep = timed(lambda: run_report(Path(tmp), band=Path(tmp) / "none",
                                             band_3dof=Path(tmp) / "none"))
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
    simulate("artificial_wave", duration=0.2)  # compile or load the kernels first
    res = {"machine": machine_info(), "warm_up_s": time.perf_counter() - t0}
    res.update(record_cases(a.quick))
    res["default_curve"] = curve_case()
    if a.band:
        res["uncertainty_16"] = band_case()
    if a.paper:
        res["paper_report"] = paper_case()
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
    for key, what in (("record_limit", "record limit, Kobe NS + UD, both polarities"),
                      ("safety_diagram", "safety diagram T = 0.1-2.0 s, both polarities")):
        for name, how in (("previous", "bisection, both polarities run"),
                          ("current", "margin search, mirror image")):
            x = r[f"{key}_{name}"]
            lines.append(f"| {what} | {how} | {x['points']} ({x['points_run']}) | {x['runs']} "
                         f"| {x['runs_per_point']:.2f} | {x['wall_s']:.1f} |")
    c = r["default_curve"]
    lines.append(f"| default curve 0.5-3.0 Hz, 1 mm | margin search (unchanged) | "
                 f"{c['points']} | {c['runs']} | {c['runs_per_point']:.2f} | "
                 f"{c['wall_s']:.1f} |")
    if "uncertainty_16" in r:
        u = r["uncertainty_16"]
        lines.append(f"| uncertainty, 16 samples x 11 frequencies | each curve by the plain "
                     f"sweep | {u['sample_points']} | {u['plain_runs']} | "
                     f"{u['plain_runs_per_point']:.2f} | {u['plain_wall_s']:.1f} |")
        lines.append(f"| uncertainty, 16 samples x 11 frequencies | from the nominal limit | "
                     f"{u['sample_points']} | {u['sample_runs']} + {u['nominal_runs']} "
                     f"(nominal) | {u['runs_per_sample_point']:.2f} | {u['wall_s']:.1f} |")
    if "paper_report" in r:
        p = r["paper_report"]
        lines.append(f"| full paper report, every study computed | current | | | | "
                     f"{p['wall_s']:.1f} |")
    d0, d1 = r["safety_diagram_previous"], r["safety_diagram_current"]
    lines += ["", f"Safety diagram wall, current / previous: {d1['wall_s'] / d0['wall_s']:.2f}. "
              f"Record-limit scales, previous {r['record_limit_previous']['scales']}, current "
              f"{r['record_limit_current']['scales']} (bisection's grid is scale_max / 2^n, "
              "the margin search's k x tol: both proven within tol)."
              + (f" Sample limits that differ between the plain sweep and the continuation: "
                 f"{r['uncertainty_16']['limits_that_differ']} of "
                 f"{r['uncertainty_16']['sample_points']}." if "uncertainty_16" in r else "")
              + (f" Paper report by study [s]: {r['paper_report']['studies']}."
                 if "paper_report" in r else ""), "",
              "<!-- /studies -->"]
    write_section("studies", lines)


if __name__ == "__main__":
    main()
