"""Sweep benchmark (issue 13): the default limit curve with the margin search (the default)
beside the bracket search and plain bisection (wall, runs per point, limits), the guard
variant alike, wall against workers (1, 2 threads; a local Dask cluster), wall against the
size of a study, the projected time of a 1000-point study, and optionally ``tasks.py run``
from a clean clone (cold and warm caches).
Rewrites its section of RESULTS.md.

    python benchmarks/bench_sweep.py [--quick] [--clone]

Everything is timed in this one process on this machine, one measurement after the other, so
the ratios are taken under the same conditions (the absolute numbers move by a third between
hours on a shared host).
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


def _strip(points):
    return json.dumps([{**{k: v for k, v in p.items() if k != "runs"},
                        "runs": [{k: v for k, v in r.items() if k != "wall_s"}
                                 for r in p["runs"]]} for p in points], default=float)


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def _curve(lc, tmp, name, **kw):
    from derail.studies.curves.curve_options import CurveOptions

    opts = CurveOptions(**kw)
    wall, pts = timed(lambda: lc.limit_curve(opts, tmp / f"{name}.h5"))
    runs = sum(len(p["runs"]) for p in pts)
    run_wall = sum(r["wall_s"] for p in pts for r in p["runs"])
    safe = [r for p in pts for r in p["runs"] if not r["derailed"]]
    # the share of each safe run's simulated time after the wave, of its wall
    settle = sum(r["wall_s"] * opts.settle_s / opts.run_duration(r["frequency_hz"]) for r in safe)
    return {"wall_s": wall, "points": len(pts), "runs": runs, "runs_per_point": runs / len(pts),
            "run_wall_s": run_wall, "safe_runs": len(safe),
            "safe_run_wall_s": sum(r["wall_s"] for r in safe), "safe_settle_wall_s": settle,
            "limits_mm": [round(p["limit_amplitude_m"] * 1e3, 2) for p in pts],
            "modes": [p["mode"] for p in pts]}


def compare_searches(lc, tmp, freqs, **kw):
    """The three searches on the same curve; the largest limit difference to bisection, and
    whether the margin and bracket searches (both on the grid) found the same points."""
    out = {"frequencies": freqs}
    for search in ("margin", "bracket", "bisection"):
        out[search] = _curve(lc, tmp, f"{search}{len(kw)}", frequencies=freqs, search=search,
                             **kw)
    out["max_diff_mm"] = max(abs(a - b) for a, b in zip(
        out["margin"]["limits_mm"], out["bisection"]["limits_mm"], strict=True))
    out["margin_equals_bracket"] = (out["margin"]["limits_mm"] == out["bracket"]["limits_mm"]
                                    and out["margin"]["modes"] == out["bracket"]["modes"])
    return out


def settle_share(lc, freqs, limits_mm, at=(0.5, 1.5, 2.5, 3.0)) -> dict:
    """What stopping a safe run once the wave is over could save at most: the wall of the
    safe run one grid step below each limit, with the 0.5 s settle and without it (best of 2;
    a run cannot be called safe before the wave ends, so this bounds any early stop)."""
    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.engine.runners import WaveRunner

    out = {}
    lim = dict(zip(freqs, limits_mm, strict=True))
    for f in at:
        a = (lim[f] - 1.0) * 1e-3
        walls = []
        for settle in (0.5, 0.0):
            ev = WaveRunner(CurveOptions(frequencies=[f], settle_s=settle).validated())
            walls.append(min(ev(f, a)["wall_s"] for _ in range(2)))
        out[f"{f:g}"] = {"amplitude_mm": round(a * 1e3, 1), "with_settle_s": walls[0],
                         "wave_only_s": walls[1], "share": 1.0 - walls[1] / walls[0]}
    return out


def clone_run() -> dict:
    """``python3 tasks.py run`` in a fresh clone: once with everything cold (venv, install
    from the package index with empty pip and uv caches, Numba cache, contact tables), then
    ``--overwrite`` (the whole curve again on the warm caches), then once more as it is (the
    finished curve read back). Each is split into the set-up and the ``derail limit-curve``
    command, timed apart (``tasks.py`` prints a line before each command it starts)."""
    d = Path(tempfile.mkdtemp()) / "clone"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(d)], check=True)
    env = {k: v for k, v in os.environ.items() if k not in (
        "NUMBA_CACHE_DIR", "DERAIL_CACHE_DIR", "XDG_CACHE_HOME", "PIP_CACHE_DIR",
        "UV_CACHE_DIR")}
    env["HOME"] = str(d.parent)  # no user cache (pip, uv) from earlier runs
    out = {}
    for name, extra in (("first", []), ("fresh_warm", ["--overwrite"]), ("again", [])):
        t0 = time.perf_counter()
        proc = subprocess.Popen([sys.executable, "tasks.py", "run", "--quiet", *extra], cwd=d,
                                env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True)
        t_cmd = None
        for line in proc.stdout:
            if line.startswith("+ ") and " limit-curve " in line:
                t_cmd = time.perf_counter()
        if proc.wait() != 0:
            raise RuntimeError(f"tasks.py run {' '.join(extra)} failed in {d}")
        t1 = time.perf_counter()
        out[f"{name}_s"] = t1 - t0
        out[f"{name}_setup_s"] = (t_cmd or t1) - t0
    shutil.rmtree(d.parent, ignore_errors=True)
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="the subset only")
    ap.add_argument("--clone", action="store_true", help="also time tasks.py run in a clone")
    args = ap.parse_args()
    from _machine import machine_info

    from derail.studies.curves import limit_curve as lc
    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.engine import fields

    res = {"machine": machine_info()}
    tmp = Path(tempfile.mkdtemp())
    # warm the JIT and the table cache once (what a user's second run sees)
    lc.limit_curve(CurveOptions(frequencies=[2.0], tol_m=0.1), tmp / "warm.h5", workers=1)
    sub = CurveOptions(frequencies=[1.0, 1.5, 2.0, 2.5], tol_m=5e-3)
    t1, p1 = timed(lambda: lc.limit_curve(sub, tmp / "w1.h5", workers=1))
    t2, p2 = timed(lambda: lc.limit_curve(sub, tmp / "w2.h5", workers=2))
    td, pd = timed(lambda: lc.limit_curve(sub, tmp / "dask.h5", scheduler="local"))
    runs = sum(len(p["runs"]) for p in p1)
    res["subset"] = {"frequencies": sub.frequencies, "tol_m": sub.tol_m, "runs": runs,
                     "one_thread_s": t1, "two_threads_s": t2, "dask_local_2proc_s": td,
                     "efficiency_2_threads": t1 / (2 * t2),
                     "identical_1_2_dask": _strip(p1) == _strip(p2) == _strip(pd)}
    if not args.quick:
        freqs = fields.parse_frequencies("0.5:3.0:0.25")
        res["default"] = compare_searches(lc, tmp, freqs)
        res["guard"] = compare_searches(lc, tmp, freqs, guard=True)
        # the size of a study: the default curve's first 4 points against all 11
        small = _curve(lc, tmp, "small", frequencies=freqs[:4])
        res["size"] = {"points_4_s": small["wall_s"],
                       "points_11_s": res["default"]["margin"]["wall_s"]}
        res["settle"] = settle_share(lc, freqs, res["default"]["margin"]["limits_mm"])
        per_point = res["default"]["margin"]["run_wall_s"] / len(freqs)
        eff = res["subset"]["efficiency_2_threads"]
        res["projection_1000"] = {
            "run_wall_per_point_s": per_point,
            "two_cores_h": 1000 * per_point / (2 * eff) / 3600,
            "cluster_64_h": 1000 * per_point / (64 * min(eff, 1.0)) / 3600}
    if args.clone:
        res["clone"] = clone_run()
    print(json.dumps(res, indent=1))
    if not args.quick:
        (HERE / "results").mkdir(exist_ok=True)
        (HERE / "results" / "sweep.json").write_text(json.dumps(res, indent=1))
        write_markdown(res)


def _cmp_rows(name, c):
    return [f"| {name}, {s}{' (default)' if s == 'margin' else ''} | {c[s]['wall_s']:.1f} s | "
            f"{c[s]['runs_per_point']:.1f} | {c[s]['run_wall_s']:.0f} s |"
            for s in ("margin", "bracket", "bisection")]


def write_markdown(r) -> None:
    m, s, d, g = r["machine"], r["subset"], r["default"], r["guard"]
    pr = r["projection_1000"]
    dm = d["margin"]
    lines = [
        "<!-- sweep: generated by benchmarks/bench_sweep.py -->",
        "## Limit-curve sweeps (`bench_sweep.py`)", "",
        f"Machine: {m['cpu']}, {m['logical_cores']} logical cores; JIT and tables warm; all "
        "numbers from one run of the script, one after the other.", "",
        f"Default curve (0.5 to 3.0 Hz every 0.25 Hz, 1 mm, 2 threads): "
        f"**{d['margin']['wall_s']:.1f} s** with the margin search (goal 20 s), "
        f"{d['bracket']['wall_s']:.1f} s with the bracket search, "
        f"{d['bisection']['wall_s']:.1f} s with plain bisection.", "",
        "| curve, search | wall | runs per point | run time summed over runs |",
        "|---|---|---|---|", *_cmp_rows("default", d), *_cmp_rows("guard", g), "",
        "Limits [mm], margin / bisection (the margin search's are on the 1 mm grid, the "
        "bisection's on its halvings of [0, 1 m]); the margin and bracket searches found "
        f"the same limits and modes: default {d['margin_equals_bracket']}, guard "
        f"{g['margin_equals_bracket']}:", "",
        "| f [Hz] | " + " | ".join(f"{f:g}" for f in d["frequencies"]) + " |",
        "|---" * (len(d["frequencies"]) + 1) + "|",
        "| default | " + " | ".join(f"{a:g} / {b:g}" for a, b in zip(
            d["margin"]["limits_mm"], d["bisection"]["limits_mm"], strict=True)) + " |",
        "| guard | " + " | ".join(f"{a:g} / {b:g}" for a, b in zip(
            g["margin"]["limits_mm"], g["bisection"]["limits_mm"], strict=True)) + " |", "",
        f"Largest difference: {d['max_diff_mm']:.2f} mm (default), {g['max_diff_mm']:.2f} mm "
        "(guard). All searches prove a limit by a derailing run at it and a safe run less "
        "than 1 mm below, so for a response monotone in the amplitude they differ by less "
        "than 1 mm. A larger difference is a response that is not monotone at that scale: "
        "measured at 1.25 Hz with the guard (0.2.0, runs one by one), 152 mm is safe, 153 to "
        "180 mm derail, 187.5 mm is safe again and 188.5 mm derails: bisection from [0, 1 m] "
        "lands on the upper edge, the margin and bracket searches, climbing from below, on "
        "the lower one; each is proven by its own runs, and the lower is the limit.", "",
        f"Wall against workers, subset {s['frequencies']} Hz at {s['tol_m'] * 1e3:g} mm "
        f"({s['runs']} runs):", "",
        "| engine | wall |", "|---|---|",
        f"| 1 thread | {s['one_thread_s']:.1f} s |",
        f"| 2 threads (default) | {s['two_threads_s']:.1f} s (parallel efficiency "
        f"{s['efficiency_2_threads']:.0%}) |",
        f"| local Dask cluster, 2 processes | {s['dask_local_2proc_s']:.1f} s (includes "
        "cluster start and the model build in each worker) |", "",
        f"Results identical for 1 thread, 2 threads and Dask: {s['identical_1_2_dask']}.", "",
        f"Wall against the size of a study (margin search, 2 threads): 4 points "
        f"{r['size']['points_4_s']:.1f} s, 11 points {r['size']['points_11_s']:.1f} s (the "
        "low frequencies cost most: their runs are longest).", "",
        f"Projected 1000-point study (vehicles x speeds x frequencies like the default curve's "
        f"points, {pr['run_wall_per_point_s']:.1f} s of runs per point): "
        f"**{pr['two_cores_h']:.1f} h on 2 cores**, **{pr['cluster_64_h'] * 60:.0f} min on a "
        "64-core cluster** (one chain per core, at this machine's per-core speed and the "
        "measured parallel efficiency, capped at 100 %).", "",
        "What an early stop of safe runs could save at most (a run cannot be called safe "
        "before the wave is over, so only the 0.5 s settle after it; the safe run 1 mm below "
        "each limit, wall with and without the settle): " + "; ".join(
            f"{f} Hz {v['with_settle_s']:.2f} -> {v['wave_only_s']:.2f} s ({v['share']:.0%})"
            for f, v in r["settle"].items()) + ". Over the default curve (margin search): "
        f"{dm['safe_runs']} of its {dm['runs']} runs are safe, {dm['safe_run_wall_s']:.1f} s "
        f"of its {dm['run_wall_s']:.1f} s of run time; their settles, pro rata to simulated "
        f"time, {dm['safe_settle_wall_s']:.1f} s ({dm['safe_settle_wall_s'] / dm['run_wall_s']:.0%}"
        " of the run time): the most any early stop could save, before its rule has found "
        "the vehicle settled. Not built: a settling rule would have to be shown never to "
        "call a derailing run safe on whole curves, for a few per cent of a curve.",
    ]
    if "clone" in r:
        c = r["clone"]
        lines += ["", f"`python3 tasks.py run` in a clean clone (goal 40 s): "
                      f"**{c['first_s']:.0f} s** the first time: {c['first_setup_s']:.0f} s "
                      "of set-up (venv, uv, the packages from the package index with empty "
                      "caches; their bytecode is written beside the command) and "
                      f"{c['first_s'] - c['first_setup_s']:.0f} s for `derail limit-curve` "
                      "(Numba compile, contact tables, the curve); "
                      f"{c['fresh_warm_s']:.0f} s for `tasks.py run --overwrite` after it (the "
                      "whole curve again on the warm caches in the clone's `.cache/`); "
                      f"{c['again_s']:.0f} s for a third `tasks.py run` (the finished curve "
                      "is read back, nothing is recomputed)."]
    lines.append("<!-- /sweep -->")
    from _machine import write_section

    write_section("sweep", lines)


if __name__ == "__main__":
    main()
