"""Before and after, in one sitting (issue 39): the default curve and ``derail uncertainty
--quick`` with this tree's code and with another commit's, run alternately.

    python benchmarks/bench_run_cost.py --base REV [--base REV2 ...] [--rounds 3]

The other commit is checked out in a temporary git worktree and imported from there
(``PYTHONPATH``); both use the same interpreter and packages, warm caches (one untimed run of
each command first), two threads. Each timed command is a fresh process; the order of the two
codes flips every round, so that a drift of the host's speed falls on both. Rewrites the
``run-cost`` section of RESULTS.md.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

CURVE = r"""
import json, time
try:  # this tree's layout; the commits before issue 54 held the three in one module
    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.curves.limit_curve import limit_curve
    from derail.studies.engine.fields import parse_frequencies
except ImportError:
    from derail.studies.limit_curve import CurveOptions, limit_curve, parse_frequencies
t0 = time.perf_counter()
res = limit_curve(CurveOptions(frequencies=parse_frequencies("0.5:3.0:0.25")), workers=2)
print(json.dumps({"wall_s": time.perf_counter() - t0, "runs": sum(len(p.runs) for p in res),
                  "limits_mm": [round(p.limit_amplitude_m * 1e3, 3) for p in res],
                  "modes": [p.mode for p in res]}))
"""


def timed(code_root: Path, what: str, scratch: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(code_root))
    if what == "curve":
        out = subprocess.run([sys.executable, "-c", CURVE], env=env, cwd=code_root,
                             check=True, capture_output=True, text=True).stdout
        return json.loads(out.strip().splitlines()[-1])
    folder = scratch / f"band-{time.monotonic_ns()}"
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "derail.cli", "uncertainty", "--quick", "--out",
                    str(folder), "--json"], env=env, cwd=code_root, check=True,
                   capture_output=True, text=True)
    wall = time.perf_counter() - t0
    shutil.rmtree(folder, ignore_errors=True)
    return {"wall_s": wall}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--base", required=True, action="append",
                    help="a commit to compare against (given again: several, one sitting)")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    from _machine import machine_info, save_results, write_section

    def rev(r):
        return subprocess.run(["git", "rev-parse", "--short", r], cwd=ROOT, check=True,
                              capture_output=True, text=True).stdout.strip()

    bases = [rev(b) for b in args.base]
    head = rev("HEAD")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        codes = {"after": ROOT}
        try:
            for b in bases:
                wt = tmp / f"base-{b}"
                subprocess.run(["git", "worktree", "add", "-q", "--detach", str(wt), b],
                               cwd=ROOT, check=True)
                codes[b] = wt
            for code in codes.values():  # warm the caches, untimed
                for what in ("curve", "band"):
                    timed(code, what, tmp)
            walls = {(c, w): [] for c in codes for w in ("curve", "band")}
            last = {}
            names = [*bases, "after"]
            for k in range(args.rounds):
                order = names if k % 2 == 0 else names[::-1]
                for what in ("curve", "band"):
                    for c in order:
                        r = timed(codes[c], what, tmp)
                        walls[(c, what)].append(r["wall_s"])
                        last[(c, what)] = r
        finally:
            for c, wt in codes.items():
                if c != "after":
                    subprocess.run(["git", "worktree", "remove", "--force", str(wt)],
                                   cwd=ROOT, check=False)
    m = machine_info()
    res = {"machine": m, "bases": bases, "head": head,
           "walls": {f"{c}/{w}": v for (c, w), v in walls.items()},
           "curves": {c: last[(c, "curve")] for c in codes}}
    save_results("run_cost", res)

    def cell(c, w):
        v = walls[(c, w)]
        return f"{min(v):.1f} s ({', '.join(f'{x:.1f}' for x in v)})"

    def ratios(w):
        return "; ".join(f"{min(walls[('after', w)]) / min(walls[(b, w)]):.2f} of {b}"
                         for b in bases)

    after = last[("after", "curve")]
    lines = [
        "<!-- run-cost: written by benchmarks/bench_run_cost.py -->",
        "",
        "## Before and after, one sitting (issues 39, 50)",
        "",
        f"Machine: {m['cpu']}, {m['logical_cores']} cores, Python {m['python']}, numba "
        f"{m['numba']}; two threads, warm caches; `python benchmarks/bench_run_cost.py "
        f"{' '.join('--base ' + b for b in bases)} --rounds {args.rounds}` at {head}: each "
        f"command a fresh process, the codes alternated ({args.rounds} rounds, the order "
        "reversed every round). Best (every round):",
        "",
        "| command | " + " | ".join(f"{b}" for b in bases) + f" | {head} | {head}, best "
        "against best |",
        "|---|" + "---|" * (len(bases) + 2),
        "| default curve (0.5-3.0 Hz, 1 mm) | " + " | ".join(cell(b, "curve") for b in bases)
        + f" | {cell('after', 'curve')} | {ratios('curve')} |",
        "| `derail uncertainty --quick` | " + " | ".join(cell(b, "band") for b in bases)
        + f" | {cell('after', 'band')} | {ratios('band')} |",
        "",
    ]
    for b in bases:
        cb = last[(b, "curve")]
        same = cb["limits_mm"] == after["limits_mm"] and cb["modes"] == after["modes"]
        worst = max(abs(x - y) for x, y in zip(cb["limits_mm"], after["limits_mm"], strict=True))
        lines.append(f"Default curve at {b}: {cb['runs']} runs ({after['runs']} at {head}); "
                     f"limits and modes the same: {'yes' if same else 'no'} (largest limit "
                     f"difference {worst:g} mm).")
    lines += ["", f"Limits at {head}: " + " / ".join(f"{x:g}" for x in after["limits_mm"])
              + " mm.", "", "<!-- /run-cost -->"]
    write_section("run-cost", lines)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
