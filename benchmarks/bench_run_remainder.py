"""What is left of a default curve's time (issue 39), in one sitting.

    python benchmarks/bench_run_remainder.py [--rounds 3]

Two parts, with this tree's code, warm caches:

1. The default curve on two threads as it is, and with what the profile names as the last
   shares that a cheaper numerics could take, each a fresh process, alternated round by round:
   the step in contact without the stability rule's cost (``fine_step_rule = "fixed"``,
   ``fine_steps = 2``: the rule's usual count, without its two extra contact evaluations per
   wheel in flange contact) and a coarser FASTSIM grid (8 x 8 instead of 10 x 10). Their
   limits are compared with the default's.
2. The same curve on one thread, every run's own wall time (the run loop) summed per point and
   per chain: where the two-thread wall comes from (the longest chain against the rest), and
   the start-up before the first run (imports, model, static equilibrium).

Rewrites the ``run-remainder`` section of RESULTS.md.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

CURVE = r"""
import json, sys, time
t0 = time.perf_counter()
try:  # this tree's layout; the commits before issue 54 held the three in one module
    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.curves.limit_curve import limit_curve
    from derail.studies.engine.fields import parse_frequencies
except ImportError:
    from derail.studies.limit_curve import CurveOptions, limit_curve, parse_frequencies
opts = CurveOptions(frequencies=parse_frequencies("0.5:3.0:0.25"),
                    scenario=json.loads(sys.argv[1]))
workers = int(sys.argv[2])
t1 = time.perf_counter()
res = limit_curve(opts, workers=workers)
t2 = time.perf_counter()
print(json.dumps({"wall_s": t2 - t0, "import_s": t1 - t0, "runs": sum(len(p.runs) for p in res),
                  "limits_mm": [round(p.limit_amplitude_m * 1e3, 3) for p in res],
                  "modes": [p.mode for p in res],
                  "points": [{"f": p.frequency_hz, "runs": len(p.runs),
                              "run_wall_s": sum(r["wall_s"] for r in p.runs),
                              "safe_runs": sum(not r["derailed"] for r in p.runs)}
                             for p in res]}))
"""

VARIANTS = {
    "as it is": {},
    "no stability rule (2 fixed sub-steps)": {"solver": {"fine_step_rule": "fixed",
                                                         "fine_steps": 2}},
    "FASTSIM grid 8 x 8": {"solver": {"grid": 8}},
}


def timed(scenario: dict, workers: int) -> dict:
    out = subprocess.run([sys.executable, "-c", CURVE, json.dumps(scenario), str(workers)],
                         env=dict(os.environ), cwd=ROOT, check=True, capture_output=True,
                         text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    from _machine import machine_info, save_results, write_section

    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, check=True,
                          capture_output=True, text=True).stdout.strip()
    for sc in VARIANTS.values():  # warm the caches, untimed
        timed(sc, 2)
    walls = {name: [] for name in VARIANTS}
    last = {}
    names = list(VARIANTS)
    for k in range(args.rounds):
        order = names if k % 2 == 0 else names[::-1]
        for name in order:
            r = timed(VARIANTS[name], 2)
            walls[name].append(r["wall_s"])
            last[name] = r
    one = timed({}, 1)
    m = machine_info()
    save_results("run_remainder", {"machine": m, "head": head, "walls": walls, "last": last,
                                   "one_thread": one})

    def med(v):
        v = sorted(v)
        return v[len(v) // 2]

    base = walls["as it is"]
    lines = [
        "<!-- run-remainder: written by benchmarks/bench_run_remainder.py -->",
        "",
        "## What is left of a run's time (issue 39)",
        "",
        f"Machine: {m['cpu']}, {m['logical_cores']} cores, Python {m['python']}, numba "
        f"{m['numba']}; `python benchmarks/bench_run_remainder.py` at {head}, warm caches, "
        f"each curve a fresh process, the variants alternated ({args.rounds} rounds).",
        "",
        "The default curve on two threads, as it is and with the cheaper numerics the profile "
        "leaves as the last candidates:",
        "",
        "| variant | wall, median (every round) | / as it is, per round | limits that moved |",
        "|---|---|---|---|",
    ]
    ref = last["as it is"]["limits_mm"]
    for name in names:
        w = walls[name]
        moved = [f"{f:g} Hz {a:g} -> {b:g} mm" for f, a, b in
                 zip([0.5 + 0.25 * i for i in range(len(ref))], ref, last[name]["limits_mm"],
                     strict=True) if a != b]
        lines.append(f"| {name} | {med(w):.1f} s ({', '.join(f'{x:.1f}' for x in w)}) | "
                     f"{', '.join(f'{a / b:.2f}' for a, b in zip(w, base, strict=True))} | "
                     f"{'; '.join(moved) or 'none'} |")
    pts = one["points"]
    total = sum(p["run_wall_s"] for p in pts)
    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.engine.driver import chains as cut

    by_f = {p["f"]: p for p in pts}  # the curve's own chains, as the sweep cuts them
    chains = [[by_f[f] for f in c] for c in cut(by_f, CurveOptions(frequencies=[1.0]).chain)]
    chain_s = [sum(p["run_wall_s"] for p in c) for c in chains]
    lines += [
        "",
        f"The same curve on one thread: {one['wall_s']:.1f} s, of which {one['import_s']:.2f} s "
        f"importing and {total:.1f} s in the run loops of its {one['runs']} runs. Per point "
        "(runs, of them safe, run-loop seconds):",
        "",
        "| " + " | ".join(f"{p['f']:g} Hz" for p in pts) + " |",
        "|" + "---|" * len(pts),
        "| " + " | ".join(f"{p['runs']} ({p['safe_runs']}), {p['run_wall_s']:.1f} s"
                          for p in pts) + " |",
        "",
        "Chains (`engine.chains`, as the sweep cuts them): "
        + ", ".join(f"{c[0]['f']:g}-{c[-1]['f']:g} Hz {s:.1f} s" for c, s in
                    zip(chains, chain_s, strict=True))
        + f"; on two threads the wall is at least the longest chain ({max(chain_s):.1f} s) and "
        f"at least half of all ({total / 2:.1f} s).",
        "",
        "<!-- /run-remainder -->",
    ]
    write_section("run-remainder", lines)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
