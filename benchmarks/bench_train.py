"""What a train costs (issue 51): one run of 1, 3, 8 and 16 coupled cars against the car alone,
in one process (compile first, then the first call with a warm cache, then the steady state,
timed apart), and the loop's cost per car.

    python benchmarks/bench_train.py [--repeats 3]

The run: 2.0 s of the artificial wave at 1.5 Hz, 60 mm (safe: every car stays on, so every
run integrates the same 2 s), 200 km/h, the bundled train's joints (data/trains/
shinkansen_3car.toml); one thread. Rewrites the ``train-cost`` section of RESULTS.md.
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


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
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
