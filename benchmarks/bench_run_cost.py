"""Before and after, in one sitting (issue 39): the default curve and ``derail uncertainty
--quick`` with this tree's code and with another commit's, run alternately.

    python benchmarks/bench_run_cost.py --base REV [--rounds 3]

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
    ap.add_argument("--base", required=True, help="the commit to compare against")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    from _machine import machine_info, save_results, write_section

    base_rev = subprocess.run(["git", "rev-parse", "--short", args.base], cwd=ROOT, check=True,
                              capture_output=True, text=True).stdout.strip()
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, check=True,
                          capture_output=True, text=True).stdout.strip()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        wt = tmp / "base"
        subprocess.run(["git", "worktree", "add", "-q", "--detach", str(wt), args.base],
                       cwd=ROOT, check=True)
        try:
            codes = {"before": wt, "after": ROOT}
            for code in codes.values():  # warm the caches, untimed
                for what in ("curve", "band"):
                    timed(code, what, tmp)
            walls = {(c, w): [] for c in codes for w in ("curve", "band")}
            last = {}
            for k in range(args.rounds):
                order = ("before", "after") if k % 2 == 0 else ("after", "before")
                for what in ("curve", "band"):
                    for c in order:
                        r = timed(codes[c], what, tmp)
                        walls[(c, what)].append(r["wall_s"])
                        last[(c, what)] = r
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(wt)], cwd=ROOT,
                           check=False)
    m = machine_info()
    res = {"machine": m, "base": base_rev, "head": head,
           "walls": {f"{c}/{w}": v for (c, w), v in walls.items()},
           "curve_before": last[("before", "curve")], "curve_after": last[("after", "curve")]}
    save_results("run_cost", res)

    def cell(c, w):
        v = sorted(walls[(c, w)])
        return f"{v[len(v) // 2]:.1f} s ({', '.join(f'{x:.1f}' for x in walls[(c, w)])})"

    def ratio(w):
        return [a / b for a, b in zip(walls[("after", w)], walls[("before", w)], strict=True)]

    same = (last[("before", "curve")]["limits_mm"] == last[("after", "curve")]["limits_mm"]
            and last[("before", "curve")]["modes"] == last[("after", "curve")]["modes"])
    limits = " / ".join(f"{x:g}" for x in last[("after", "curve")]["limits_mm"])
    lines = [
        "<!-- run-cost: written by benchmarks/bench_run_cost.py -->",
        "",
        "## Before and after, one sitting (issue 39)",
        "",
        f"Machine: {m['cpu']}, {m['logical_cores']} cores, Python {m['python']}, numba "
        f"{m['numba']}; two threads, warm caches; `python benchmarks/bench_run_cost.py --base "
        f"{base_rev}` at {head}: each command a fresh process, the two codes alternated "
        f"({args.rounds} rounds, the order flipped every round). Median (every round):",
        "",
        f"| command | before ({base_rev}) | after ({head}) | after / before, per round |",
        "|---|---|---|---|",
        f"| default curve (0.5-3.0 Hz, 1 mm) | {cell('before', 'curve')} | "
        f"{cell('after', 'curve')} | {', '.join(f'{x:.2f}' for x in ratio('curve'))} |",
        f"| `derail uncertainty --quick` | {cell('before', 'band')} | {cell('after', 'band')} "
        f"| {', '.join(f'{x:.2f}' for x in ratio('band'))} |",
        "",
        f"Default curve: {last[('before', 'curve')]['runs']} runs before, "
        f"{last[('after', 'curve')]['runs']} after; limits and modes the same: "
        f"{'yes' if same else 'NO'} ({limits} mm).",
        "",
        "<!-- /run-cost -->",
    ]
    write_section("run-cost", lines)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
