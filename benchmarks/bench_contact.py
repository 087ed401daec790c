"""Contact-kernel benchmark: compile, cache load, steady state, grid trade-off, JIT speed-up.

    python benchmarks/bench_contact.py            # full run, rewrites its part of RESULTS.md
    python benchmarks/bench_contact.py --quick    # smaller counts, prints only

Timings (one core, single-threaded kernels):
* compile: first call in a fresh process with an empty NUMBA_CACHE_DIR;
* first call with a warm cache: a second fresh process on the same cache folder;
* steady state: calls per second of ``creep_forces_batch`` over 20,000 patches (the way the
  vehicle calls the kernel: from compiled code, no Python per call), and of a Python loop
  calling the dispatcher per patch, for comparison;
* baseline: the same batch loop under NUMBA_DISABLE_JIT=1 (pure Python), same run.
Accuracy: the largest force error against a 400 x 400 grid over a set of creepage cases
(pure xi, pure spin, mixed; 0.3, 1 and 3 times the saturation creepage; a/b = 0.3, 1, 3),
as a fraction of mu N.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

CHILD = r"""
import json, os, sys, time
t0 = time.perf_counter()
import numpy as np
from derail.kernels.fastsim import creep_forces, creep_forces_batch
t_import = time.perf_counter() - t0
t0 = time.perf_counter()
creep_forces(0, 0.006, 0.005, 1e5, 0.3, 8.2e10, 0.28, 1e-4, 2e-4, 0.1, 10, 10)
t_first = time.perf_counter() - t0
t0 = time.perf_counter()
p = np.tile([0.006, 0.005, 1e5, 0.3, 8.2e10, 0.28, 1e-4, 2e-4, 0.1], (2, 1))
creep_forces_batch(0, p, 10, 10, np.empty((2, 4)))
t_first_batch = time.perf_counter() - t0
n = int(sys.argv[1])
if n:
    rng = np.random.default_rng(1)
    p = np.tile([0.006, 0.005, 1e5, 0.3, 8.2e10, 0.28, 0.0, 0.0, 0.0], (n, 1))
    p[:, 6:9] = rng.normal(size=(n, 3)) * [5e-4, 5e-4, 0.5]
    out = np.empty((n, 4))
    t0 = time.perf_counter()
    creep_forces_batch(0, p, 10, 10, out)
    t_loop = (time.perf_counter() - t0) / n
else:
    t_loop = None
print(json.dumps({"import_s": t_import, "first_call_s": t_first,
                  "first_batch_call_s": t_first_batch, "per_call_s": t_loop}))
"""


def child(cache, n=0, disable_jit=False):
    env = dict(os.environ, NUMBA_CACHE_DIR=cache)
    if disable_jit:
        env["NUMBA_DISABLE_JIT"] = "1"
    out = subprocess.run([sys.executable, "-c", CHILD, str(n)], env=env, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def steady(method, grid, n, repeat=5):
    import numpy as np

    from derail.kernels.fastsim import creep_forces_batch

    rng = np.random.default_rng(0)
    p = np.tile([0.006, 0.005, 1e5, 0.3, 8.2e10, 0.28, 0.0, 0.0, 0.0], (n, 1))
    p[:, 6:9] = rng.normal(size=(n, 3)) * [5e-4, 5e-4, 0.5]
    out = np.empty((n, 4))
    creep_forces_batch(method, p[:10], grid, grid, out[:10])
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        creep_forces_batch(method, p, grid, grid, out)
        best = min(best, time.perf_counter() - t0)
    return best / n


def python_dispatch(n=20000):
    from derail.kernels.fastsim import creep_forces

    creep_forces(0, 0.006, 0.005, 1e5, 0.3, 8.2e10, 0.28, 1e-4, 2e-4, 0.1, 10, 10)
    t0 = time.perf_counter()
    for k in range(n):
        creep_forces(0, 0.006, 0.005, 1e5, 0.3, 8.2e10, 0.28, 1e-4 * (k % 7), 2e-4, 0.1, 10, 10)
    return (time.perf_counter() - t0) / n


#: the case set's steel, friction and load
CASE_G, CASE_NU, CASE_MU, CASE_N = 8.2e10, 0.28, 0.3, 1e5


def cases():
    """The case set, (a, b, xi, eta, phi): a/b = 0.3, 1, 3 at sqrt(ab) = 5 mm; pure xi, pure
    spin and mixed, at 0.3, 1 and 3 times the creepage at which linear theory reaches mu N."""
    import numpy as np

    from derail.kernels.kalker import kalker_coefficients

    G, nu, mu, N = CASE_G, CASE_NU, CASE_MU, CASE_N
    out = []
    for aob in (0.3, 1.0, 3.0):
        b = 0.005 / np.sqrt(aob)
        a = aob * b
        c11, c22, c23 = kalker_coefficients(aob, nu)
        xs = mu * N / (G * a * b * c11)
        es = mu * N / (G * a * b * c22)
        ps = mu * N / (G * (a * b) ** 1.5 * c23)
        for f in (0.3, 1.0, 3.0):
            out += [(a, b, f * xs, 0, 0), (a, b, 0, 0, f * ps),
                    (a, b, 0.5 * f * xs, 0.5 * f * es, 0.5 * f * ps)]
    return out


def accuracy(grids, ref_grid=400):
    from derail.kernels.fastsim import creep_forces

    G, nu, mu, N = CASE_G, CASE_NU, CASE_MU, CASE_N
    cases_ = cases()
    res = {}
    for m, name in ((0, "fastsim"), (1, "paper")):
        ref = [creep_forces(m, a, b, N, mu, G, nu, x, e, p, ref_grid, ref_grid)
               for a, b, x, e, p in cases_]
        res[name] = {}
        for g in grids:
            err_xy = 0.0
            err_x_eta = 0.0
            for (a, b, x, e, p), r in zip(cases_, ref, strict=True):
                q = creep_forces(m, a, b, N, mu, G, nu, x, e, p, g, g)
                err = max(abs(q[0] - r[0]), abs(q[1] - r[1])) / (mu * N)
                err_xy = max(err_xy, err)
                if p == 0:
                    err_x_eta = max(err_x_eta, err)
            res[name][g] = {"max_error_all": err_xy, "max_error_no_spin": err_x_eta}
    return res


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    from _machine import machine_info

    n = 2000 if args.quick else 20000
    grids = (5, 10, 20, 40)
    with tempfile.TemporaryDirectory() as cache:
        cold = child(cache)
        warm = child(cache, n=n)
        nojit = child(tempfile.mkdtemp(), n=200 if args.quick else 1000, disable_jit=True)
    speed = {m: {g: steady(i, g, n) for g in grids} for i, m in
             enumerate(("fastsim", "paper", "linear"))}
    result = {
        "machine": machine_info(),
        "compile_first_call_s": cold["first_call_s"],
        "compile_first_batch_call_s": cold["first_batch_call_s"],
        "warm_cache_first_call_s": warm["first_call_s"],
        "warm_cache_first_batch_call_s": warm["first_batch_call_s"],
        "import_s": warm["import_s"],
        "per_call_s": speed,
        "python_dispatch_per_call_s": python_dispatch(n),
        "batch_10x10_jit_per_call_s": warm["per_call_s"],
        "batch_10x10_nojit_per_call_s": nojit["per_call_s"],
        "accuracy": accuracy(grids if not args.quick else (5, 10, 20)),
    }
    result["speedup_jit_over_nojit_10x10"] = (result["batch_10x10_nojit_per_call_s"]
                                             / result["batch_10x10_jit_per_call_s"])
    print(json.dumps(result, indent=1))
    if not args.quick:
        (HERE / "results").mkdir(exist_ok=True)
        (HERE / "results" / "contact.json").write_text(json.dumps(result, indent=1))
        write_markdown(result)


def write_markdown(r) -> None:
    m = r["machine"]
    lines = ["<!-- contact: generated by benchmarks/bench_contact.py -->",
             "## Contact kernels (`bench_contact.py`)", "",
             f"Machine: {m['cpu']}, {m['logical_cores']} logical cores, Python {m['python']}, "
             f"numpy {m['numpy']}, numba {m['numba']}; kernels single-threaded "
             f"(NUMBA_NUM_THREADS={m['numba_threads']}, not used).", "",
             "| what | time |", "|---|---|",
             f"| import derail.kernels.fastsim | {r['import_s'] * 1e3:.0f} ms |",
             f"| compile (first call, empty cache) | {r['compile_first_call_s']:.2f} s |",
             f"| first call, warm cache (load) | {r['warm_cache_first_call_s'] * 1e3:.0f} ms |",
             f"| batch kernel compile / warm-cache load | {r['compile_first_batch_call_s']:.2f}"
             f" s / {r['warm_cache_first_batch_call_s'] * 1e3:.0f} ms |",
             f"| one call from Python (dispatcher, 10 x 10) | "
             f"{r['python_dispatch_per_call_s'] * 1e6:.2f} us |", "",
             "Steady state, one patch, called from compiled code (us per call; calls per "
             "second in brackets):", "",
             "| grid | fastsim | paper | linear |", "|---|---|---|---|"]
    for g in r["per_call_s"]["fastsim"]:
        row = [f"{g} x {g}"]
        for meth in ("fastsim", "paper", "linear"):
            t = r["per_call_s"][meth][g]
            row.append(f"{t * 1e6:.3f} ({1 / t / 1e6:.2f} M/s)")
        lines.append("| " + " | ".join(row) + " |")
    lines += ["", f"JIT against the same code under NUMBA_DISABLE_JIT=1 (fastsim 10 x 10): "
              f"{r['batch_10x10_nojit_per_call_s'] * 1e6:.0f} us vs "
              f"{r['batch_10x10_jit_per_call_s'] * 1e6:.3f} us per call, speed-up "
              f"{r['speedup_jit_over_nojit_10x10']:.0f}x.", "",
              "Accuracy against a 400 x 400 grid (largest |error| of Fx, Fy over the case set, "
              "in % of mu N):", "",
              "| grid | fastsim, all | fastsim, no spin | paper, all | paper, no spin |",
              "|---|---|---|---|---|"]
    for g, v in r["accuracy"]["fastsim"].items():
        p = r["accuracy"]["paper"][g]
        lines.append(f"| {g} x {g} | {v['max_error_all'] * 100:.2f} | "
                     f"{v['max_error_no_spin'] * 100:.2f} | {p['max_error_all'] * 100:.2f} | "
                     f"{p['max_error_no_spin'] * 100:.2f} |")
    lines.append("<!-- /contact -->")
    from _machine import write_section

    write_section("contact", lines)

if __name__ == "__main__":
    main()
