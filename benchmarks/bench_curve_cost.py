"""What a point of the default curve costs against what the curve reports (issue 30): runs per
point of the default curve (0.5 to 3.0 Hz, margin search) for tolerances of 1, 2, 5 and 10 mm,
each with and without the persistence check at 1.5 x the limit, all in one run.

    python benchmarks/bench_curve_cost.py

Rewrites its section of RESULTS.md. Compiled kernels are warmed first.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

TOLERANCES_MM = (1, 2, 5, 10)


def cases() -> list:
    from derail.studies.curves import limit_curve as lc
    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.engine import fields

    out = []
    for tol in TOLERANCES_MM:
        for check in (True, False):
            o = CurveOptions(frequencies=fields.parse_frequencies("0.5:3.0:0.25"),
                                tol_m=tol * 1e-3, check_monotonic=check)
            t0 = time.perf_counter()
            pts = lc.limit_curve(o)
            wall = time.perf_counter() - t0
            runs = sum(len(p.runs) for p in pts)
            out.append({"tol_mm": tol, "check": check, "runs": runs,
                        "runs_per_point": runs / len(pts), "wall_s": wall,
                        "limits_mm": [round(p.limit_amplitude_m * 1e3, 3) for p in pts]})
    return out


def main() -> None:
    from _machine import machine_info, save_results, write_section

    from derail.run.simulate import simulate

    simulate("artificial_wave", duration_s=0.2)  # compile or load the kernels first
    res = {"machine": machine_info(), "cases": cases()}
    save_results("curve_cost", res)
    m = res["machine"]
    lines = ["<!-- curve-cost: written by benchmarks/bench_curve_cost.py -->", "",
             "## What a point of the default curve costs (issue 30)", "",
             f"Machine: {m['cpu']}, {m['logical_cores']} cores, Python {m['python']}, numba "
             f"{m['numba']}; threads: one per core; the default curve (0.5-3.0 Hz, margin "
             "search) in one run (`python benchmarks/bench_curve_cost.py`).", "",
             "| tolerance [mm] | check at 1.5 x | runs | runs per point | wall [s] | limits [mm] |",
             "|---|---|---|---|---|---|"]
    for c in res["cases"]:
        lines.append(f"| {c['tol_mm']} | {'yes' if c['check'] else 'no'} | {c['runs']} | "
                     f"{c['runs_per_point']:.2f} | {c['wall_s']:.1f} | "
                     f"{' / '.join(f'{x:g}' for x in c['limits_mm'])} |")
    lines += ["", "<!-- /curve-cost -->"]
    write_section("curve-cost", lines)


if __name__ == "__main__":
    main()
