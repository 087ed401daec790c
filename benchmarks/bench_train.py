"""What a train costs (issue 51): one run of 1, 3, 8 and 16 coupled cars against the car alone,
in one process (compile first, then the first call with a warm cache, then the steady state,
timed apart), and the loop's cost per car.

    python benchmarks/bench_train.py [--repeats 3]
    python benchmarks/bench_train.py --curve [--workers 2]


The run: 2.0 s of the artificial wave at 1.5 Hz, 60 mm (safe: every car stays on, so every
run integrates the same 2 s), 200 km/h, the bundled train's joints (data/trains/
shinkansen_3car.toml); one thread. Rewrites the ``train-cost`` section of RESULTS.md.

``--curve``: the default limit curve (0.5-3.0 Hz, 1 mm, the margin search) of the car alone
and of the bundled 3-car train, each into a fresh folder, on ``--workers`` threads, after one
warm-up run of each (compile and first call apart); rewrites ``train-curve-cost``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

SC = {"duration": 2.0, "excitation": {"lateral": {"type": "artificial", "amplitude": 0.06,
                                                   "frequency": 1.5, "t_start": 0.5}}}
CARS = (1, 3, 8, 16)


def curve_cost(workers: int) -> None:
    """The wall of the default curve of the car and of three cars, one after the other."""
    import tempfile

    from _machine import machine_info, save_results, write_section

    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.curves.limit_curve import limit_curve
    from derail.studies.engine import fields
    from derail.studies.engine.runners import WaveRunner

    freqs = fields.parse_frequencies("0.5:3.0:0.25")
    cases = {"car": None, "3 cars": {"cars": 3}}
    t0 = time.perf_counter()
    for train in cases.values():  # compile, and the first call of each model apart
        WaveRunner(CurveOptions(frequencies=[1.5], train=train).validated())(1.5, 0.05)
    warm = time.perf_counter() - t0
    rows = {}
    for label, train in cases.items():
        opts = CurveOptions(frequencies=freqs, train=train).validated()
        with tempfile.TemporaryDirectory() as d:
            t0 = time.perf_counter()
            pts = limit_curve(opts, Path(d) / "limit_curve.h5", workers=workers)
            wall = time.perf_counter() - t0
        runs = sum(len(p["runs"]) for p in pts)
        rows[label] = {"wall_s": wall, "runs": runs,
                       "run_wall_s": sum(r["wall_s"] for p in pts for r in p["runs"]),
                       "limits_mm": [round(p["limit_amplitude_m"] * 1e3) for p in pts]}
    m = machine_info()
    save_results("train_curve_cost", {"machine": m, "workers": workers, "warm_up_s": warm,
                                      "rows": rows})
    base = rows["car"]["wall_s"]
    lines = [
        "<!-- train-curve-cost: written by benchmarks/bench_train.py --curve -->", "",
        "## What a train's limit curve costs (issue 51)", "",
        f"Machine: {m['cpu']}, {m['logical_cores']} cores, Python {m['python']}, numba "
        f"{m['numba']}; {workers} threads; `python benchmarks/bench_train.py --curve "
        f"--workers {workers}`. The default curve (0.5-3.0 Hz by 0.25, 1 mm, the margin "
        "search) into a fresh folder, the car alone and the bundled 3-car train one after "
        f"the other in one process, after a warm-up run of each ({warm:.1f} s: compiling or "
        "loading the kernels and each model's first call).", "",
        "| curve | wall [s] | against the car | runs | the runs' own wall, summed [s] |",
        "|---|---|---|---|---|"]
    for label, r in rows.items():
        lines.append(f"| {label} | {r['wall_s']:.1f} | {r['wall_s'] / base:.2f} | "
                     f"{r['runs']} | {r['run_wall_s']:.1f} |")
    lines += ["", "<!-- /train-curve-cost -->"]
    write_section("train-curve-cost", lines)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--curve", action="store_true", help="the limit curves' wall instead")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    if args.curve:
        curve_cost(args.workers)
        return
    from _machine import machine_info, save_results, write_section

    from derail.run.simulate import simulate
    from derail.run.trainset import build_train, simulate_train

    t0 = time.perf_counter()
    simulate(SC)
    first_any = time.perf_counter() - t0  # compiles (or loads) the kernels
    model = build_train(SC, cars=1)
    car_first = simulate_train(SC, model=model).info["wall_s"]
    rows = {}
    for n in CARS:
        tm = build_train(SC, cars=n)
        first = simulate_train(SC, model=tm)
        walls = [simulate_train(SC, model=tm).info["wall_s"] for _ in range(args.repeats)]
        assert not first.derailed, first.message
        rows[n] = {"first_s": first.info["wall_s"], "walls_s": walls, "best_s": min(walls),
                   "rhs_calls": first.info["rhs_calls"]}
    m = machine_info()
    save_results("train_cost", {"machine": m, "first_process_run_s": first_any,
                                "car_first_call_s": car_first, "rows": rows})
    base = rows[1]["best_s"]
    lines = [
        "<!-- train-cost: written by benchmarks/bench_train.py -->",
        "",
        "## What a train costs (issue 51)",
        "",
        f"Machine: {m['cpu']}, {m['logical_cores']} cores, Python {m['python']}, numba "
        f"{m['numba']}; one thread; `python benchmarks/bench_train.py --repeats "
        f"{args.repeats}`. A 2.0 s run of the artificial wave (1.5 Hz, 60 mm: no car "
        f"derails), the bundled train's couplers and inter-car dampers. The process's first "
        f"run (compiling or loading the kernels) {first_any:.1f} s; a train of any length "
        "runs on the same compiled code (its arrays only grow).",
        "",
        "| cars | first call [s] | steady state, best of "
        f"{args.repeats} [s] | against one car | per car | right-hand sides |",
        "|---|---|---|---|---|---|",
    ]
    for n, r in rows.items():
        lines.append(f"| {n} | {r['first_s']:.3f} | {r['best_s']:.3f} | "
                     f"{r['best_s'] / base:.2f} | {r['best_s'] / base / n:.2f} | "
                     f"{r['rhs_calls']} |")
    lines += ["", "<!-- /train-cost -->"]
    write_section("train-cost", lines)


if __name__ == "__main__":
    main()
