"""The creep table (issue 50): its error against the grid summation it stands in for and
against Kalker's exact theory, and its cost against the grid summation.

    python benchmarks/bench_creep_table.py

Accuracy (in % of mu N, the largest |error| of Tx and Ty):
1. the contact bench's states (``bench_contact.accuracy``: a/b = 0.3, 1, 3; pure xi, pure spin
   and mixed, at 0.3, 1 and 3 times saturation), against the grid summation on the vehicle's
   grid and against a 400 x 400 grid;
2. the default model's own table over 6,000 random states of each branch (loads 3-200 kN,
   creepages 1e-5 to 3 %, spin 0.01-5 1/m, both signs, a/b over the branch's range);
3. the audit's 70 deg flange case and CONTACT's example against the exact theory (CONTACT's
   values in tests/reference and tests/kernels/test_fastsim.py).

Cost: one patch's (Tx, Ty) in a compiled loop, grid summation against table, on a tread and a
flange patch (compile excluded, best of 5); the table's build and size.

Rewrites the ``creep-table`` section of RESULTS.md.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

G, NU, MU = 8.2e10, 0.28, 0.25
GRID = (10, 10, 1, 6)  # the vehicle's: 10 x 10, elongated rule, 6 strips across


def bench_table(lo, hi, marching=True):
    from derail.contact.tabulated_creep import RESOLUTION, ratio_nodes
    from derail.kernels import creep_table as ct

    n1, n2, n3 = RESOLUTION
    nr = ratio_nodes(lo, hi)
    tab = np.zeros(ct.table_size(n1, n2, n3, nr, nr))
    for br in (0, 1):
        ct.build_branch(tab, br, n1, n2, n3, nr, lo, hi, *GRID, marching)
    return tab


def bench_accuracy():
    from bench_contact import CASE_MU, CASE_N, cases

    from derail.kernels.creep_table import table_creep_forces
    from derail.kernels.fastsim import creep_forces, patch_grid

    n, mu = CASE_N, CASE_MU
    states = cases()
    tab = bench_table(0.3 * 0.999, 3.0 * 1.001)
    worst = {"grid": 0.0, "grid_400": 0.0, "table_400": 0.0}
    for a, b, xi, eta, phi in states:
        gx, gy = patch_grid(a, b, *GRID)
        g = creep_forces(0, a, b, n, mu, G, NU, xi, eta, phi, gx, gy)[:2]
        ref = creep_forces(0, a, b, n, mu, G, NU, xi, eta, phi, 400, 400)[:2]
        t = table_creep_forces(tab, 0, 0, a, b, n, mu, G, NU, xi, eta, phi)
        for key, x, y in (("grid", t, g), ("grid_400", g, ref), ("table_400", t, ref)):
            worst[key] = max(worst[key], max(abs(x[0] - y[0]), abs(x[1] - y[1])) / (mu * n))
    return worst, len(states)


def random_accuracy(model, k=6000):
    from derail.contact.tabulated_creep import ratio_range
    from derail.kernels.creep_table import table_creep_forces
    from derail.kernels.fastsim import creep_forces, patch_grid

    sys.path.insert(0, str(HERE.parent))
    from tests.kernels.test_creep_table import random_states

    rng = np.random.default_rng(7)
    out = {}
    for br, name in ((0, "tread"), (1, "flange")):
        lo, hi = ratio_range(model.geo, br)
        errs = []
        for a, b, n, xi, eta, phi in random_states(rng, lo, hi, k):
            gx, gy = patch_grid(a, b, *GRID)
            want = creep_forces(0, a, b, n, MU, G, NU, xi, eta, phi, gx, gy)[:2]
            got = table_creep_forces(model.ctab, br, 0, a, b, n, MU, G, NU, xi, eta, phi)
            errs.append(max(abs(got[0] - want[0]), abs(got[1] - want[1])) / (MU * n))
        e = np.array(errs)
        out[name] = {"max": float(e.max()), "p99": float(np.percentile(e, 99)),
                     "median": float(np.median(e)), "range": [lo, hi]}
    return out


def exact_cases(model):
    """(name, table, grid, exact) Fy / (mu N) of the flange case and CONTACT's example."""
    sys.path.insert(0, str(HERE.parent))
    from derail.kernels.creep_table import table_creep_forces
    from derail.kernels.fastsim import creep_forces, patch_grid
    from tests.kernels.test_fastsim import FLANGE, FLANGE_EXACT

    f = FLANGE
    gx, gy = patch_grid(f["a"], f["b"], *GRID)
    n, mu = f["normal_force"], f["mu"]
    grid = creep_forces(0, f["a"], f["b"], n, mu, G, NU, f["xi"], f["eta"], f["phi"], gx, gy)
    tab = table_creep_forces(model.ctab, 1, 0, f["a"], f["b"], n, mu, G, NU, f["xi"], f["eta"],
                             f["phi"])
    rows = [("70 deg flange (a/b = 18.3)", tab[1] / (mu * n), grid[1] / (mu * n), FLANGE_EXACT)]
    ref = json.loads((HERE.parent / "tests" / "reference" / "contact_fastsim_example.json")
                     .read_text())
    i = ref["inputs"]
    a, b = i["a_mm"] * 1e-3, i["b_mm"] * 1e-3
    t2 = bench_table(a / b * 0.999, a / b * 1.001)
    gx, gy = patch_grid(a, b, *GRID)
    args = (a, b, i["normal_force_N"], i["mu"], i["G_Pa"], i["nu"], i["xi"], i["eta"],
            i["phi_per_m"])
    grid = creep_forces(0, *args, gx, gy)
    tab = table_creep_forces(t2, 0, 0, *args)
    mun = i["mu"] * i["normal_force_N"]
    rows.append(("CONTACT's example (a/b = 2)", tab[1] / mun, grid[1] / mun,
                 ref["results_Fy_over_mu_Fn"]["exact_theory_44x44"]))
    return rows


def cost(model):
    from numba import njit

    from derail.kernels.creep_table import table_creep_forces
    from derail.kernels.fastsim import GRID_SCRATCH, creep_forces, patch_grid

    @njit
    def grid_loop(k, a, b, n, xi, eta, phi):
        st = np.empty(GRID_SCRATCH)
        gx, gy = patch_grid(a, b, 10, 10, 1, 6)
        s = 0.0
        for j in range(k):
            s += creep_forces(0, a, b, n, 0.25, 8.2e10, 0.28, xi * (1.0 + 1e-9 * j), eta, phi,
                              gx, gy, st)[1]
        return s

    @njit
    def table_loop(k, tab, br, a, b, n, xi, eta, phi):
        s = 0.0
        for j in range(k):
            s += table_creep_forces(tab, br, 0, a, b, n, 0.25, 8.2e10, 0.28,
                                    xi * (1.0 + 1e-9 * j), eta, phi)[1]
        return s

    def best(fn, *args, k=20000):
        fn(10, *args)
        t = []
        for _ in range(5):
            t0 = time.perf_counter()
            fn(k, *args)
            t.append((time.perf_counter() - t0) / k)
        return min(t)

    patches = {"tread": (0, 0.0055, 0.0068, 6e4, -1e-4, 3e-4, -0.05),
               "flange": (1, 0.0122, 0.00067, 51e3, -0.025, 4e-4, -2.13)}
    out = {}
    for name, (br, a, b, n, xi, eta, phi) in patches.items():
        out[name] = {"grid_s": best(grid_loop, a, b, n, xi, eta, phi),
                     "table_s": best(table_loop, model.ctab, br, a, b, n, xi, eta, phi)}
    return out


def main() -> None:
    import os
    import tempfile

    from _machine import machine_info, save_results, write_section

    from derail.contact import tabulated_creep as tc
    from derail.run.assembly import build_model
    from derail.run.scenario import load_scenario

    model = build_model(load_scenario("artificial_wave"))  # compiles the table's builder
    tc._table.cache_clear()
    os.environ["DERAIL_CACHE_DIR"] = tempfile.mkdtemp()  # built, not read
    t0 = time.perf_counter()
    tc.creep_table(model.par, model.geo)
    build_s = time.perf_counter() - t0
    res = {"machine": machine_info(), "build_s": build_s, "size_mb": model.ctab.nbytes / 1e6,
           "resolution": tc.RESOLUTION, "bench": bench_accuracy(),
           "random": random_accuracy(model), "exact": exact_cases(model), "cost": cost(model)}
    save_results("creep_table", res)
    m = res["machine"]
    w, n_cases = res["bench"]
    rnd = res["random"]
    lines = [
        "<!-- creep-table: written by benchmarks/bench_creep_table.py -->",
        "",
        "## Creep forces from a table (issue 50, `kernels/creep_table.py`)",
        "",
        f"Machine: {m['cpu']}, {m['logical_cores']} cores, Python {m['python']}, numba "
        f"{m['numba']}; `python benchmarks/bench_creep_table.py`. The table: "
        f"{' x '.join(str(x) for x in tc.RESOLUTION)} nodes (magnitude, in-plane direction, "
        f"spin angle of the scaled creepages) per a/b node, {res['size_mb']:.1f} MB for the "
        f"default model, built in {build_s:.2f} s (its builder compiled; once per model "
        "setting, read from the cache folder afterwards).",
        "",
        "Error, largest |Tx or Ty| difference in % of mu N:",
        "",
        "| states | table against the grid summation | grid summation against 400 x 400 "
        "| table against 400 x 400 |",
        "|---|---|---|---|",
        f"| the contact bench's {n_cases} (a/b = 0.3, 1, 3; xi, spin, mixed at 0.3-3 x "
        f"saturation) | {100 * w['grid']:.2f} | {100 * w['grid_400']:.2f} | "
        f"{100 * w['table_400']:.2f} |",
    ]
    for name in ("tread", "flange"):
        r = rnd[name]
        lines.append(f"| 6,000 random states, {name} branch (a/b {r['range'][0]:.2f}-"
                     f"{r['range'][1]:.2f}): largest / 99th percentile / median | "
                     f"{100 * r['max']:.2f} / {100 * r['p99']:.2f} / {100 * r['median']:.3f} "
                     f"| - | - |")
    lines += ["", "Against Kalker's exact theory (Fy / mu N):", "",
              "| case | table | grid summation | exact theory (CONTACT) |", "|---|---|---|---|"]
    for name, t, g, e in res["exact"]:
        lines.append(f"| {name} | {t:+.4f} | {g:+.4f} | {e:+.4f} |")
    c = res["cost"]
    lines += ["", "One patch's (Tx, Ty) from compiled code, us per call (best of 5):", "",
              "| patch | grid summation | table | table / grid |", "|---|---|---|---|"]
    for name in ("tread", "flange"):
        g, t = c[name]["grid_s"] * 1e6, c[name]["table_s"] * 1e6
        lines.append(f"| {name} | {g:.3f} | {t:.3f} | {t / g:.2f} |")
    lines += ["", "<!-- /creep-table -->"]
    write_section("creep-table", lines)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
