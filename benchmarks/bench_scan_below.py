"""What the check below the limit costs and what it changes (issue 36): the default and the
guard curve (0.5 to 3.0 Hz, 1 mm, margin search) with the check (the default, scan_step
5 mm) and without it (scan_step 0), and the guarded limit at 1.5 Hz from three sets of
frequencies, all in one run on this machine's cores.

    python benchmarks/bench_scan_below.py

Rewrites its section of RESULTS.md. Compiled kernels are warmed first.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))


def curve(freqs: str, guard: bool, scan_step: float) -> dict:
    from derail.studies.curves import limit_curve as lc
    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.engine import fields

    o = CurveOptions(frequencies=fields.parse_frequencies(freqs), guard=guard,
                        scan_step_m=scan_step)
    t0 = time.perf_counter()
    pts = lc.limit_curve(o)
    wall = time.perf_counter() - t0
    return {"frequencies": freqs, "guard": guard, "scan_step_mm": scan_step * 1e3,
            "runs": sum(len(p.runs) for p in pts), "points": len(pts), "wall_s": wall,
            "limits_mm": {f"{p.frequency_hz:g}": round(p.limit_amplitude_m * 1e3, 3)
                          for p in pts},
            "non_monotonic": [p.frequency_hz for p in pts if p.non_monotonic]}


def main() -> None:
    from _machine import machine_info, save_results, write_section

    from derail.run.simulate import simulate

    simulate("artificial_wave", duration_s=0.2)  # compile or load the kernels first
    full = "0.5:3.0:0.25"
    cases = [curve(full, guard, step) for guard in (False, True) for step in (0.005, 0.0)]
    at15 = [curve(f, True, step) for f in ("1.0:2.0:0.5", "1.5") for step in (0.005, 0.0)]
    res = {"machine": machine_info(), "curves": cases, "guard_1p5": at15}
    save_results("scan_below", res)
    m = res["machine"]
    lines = ["<!-- scan-below: written by benchmarks/bench_scan_below.py -->", "",
             "## The check below the limit: cost and effect (issue 36)", "",
             f"Machine: {m['cpu']}, {m['logical_cores']} cores, Python {m['python']}, numba "
             f"{m['numba']}; threads: one per core; margin search, 1 mm, in one run "
             "(`python benchmarks/bench_scan_below.py`). The check runs the 5 mm grid below a "
             "limit while the safe runs' climb margin is at least 0.5.", "",
             "| curve | check below | runs | runs per point | wall [s] | non-monotonic at "
             "[Hz] | limits [mm] |", "|---|---|---|---|---|---|---|"]
    for c in cases:
        lim = " / ".join(f"{v:g}" for v in c["limits_mm"].values())
        lines.append(f"| {'guard' if c['guard'] else 'default'} 0.5-3.0 Hz | "
                     f"{'5 mm' if c['scan_step_mm'] else 'none'} | {c['runs']} | "
                     f"{c['runs'] / c['points']:.2f} | {c['wall_s']:.1f} | "
                     f"{', '.join(f'{f:g}' for f in c['non_monotonic']) or '-'} | {lim} |")
    lines += ["", "The guarded limit at 1.5 Hz by the frequencies asked for (the full curve "
              "above):", "", "| frequencies | check below | limit at 1.5 Hz [mm] | runs |",
              "|---|---|---|---|"]
    for c in at15 + [x for x in cases if x["guard"]]:
        lines.append(f"| {c['frequencies']} | {'5 mm' if c['scan_step_mm'] else 'none'} | "
                     f"{c['limits_mm']['1.5']:g} | {c['runs']} |")
    lines += ["", "<!-- /scan-below -->"]
    write_section("scan-below", lines)


if __name__ == "__main__":
    main()
