"""Issue 50's first lever measured: the stiff contact sub-stepped alone (a multirate step).

    python benchmarks/bench_multirate.py --prototype REV [--rounds 2]

Two parts, rewriting the ``multirate`` section of RESULTS.md:

1. Where the stiffness sits (this tree's code): the default curve, then each of its limits
   run again 1 mm below (the safe run next to the limit, the kind of run the searches make
   most of); per coarse step in stiff contact (two-point, flange, the guard, the contacts
   after a derailment: the steps the stability rule refines) how many of the 8 wheels and
   of the 4 wheelsets are stiff. A multirate step can leave out of its sub-steps only what
   is not stiff.
2. The prototype (commit REV, reverted on main by the next commit), checked out in a
   temporary git worktree: its ``solver.fine_step_rule`` takes ``multirate`` (each stiff
   wheel's contact evaluated at every RK-Gill sub-step; the suspension, the other wheels'
   contact, gravity and the external forces taken on a line from their value at the step's
   start to their value at a state predicted for its end, y + dt y' + dt^2/2 y'') and
   ``multirate-ground`` (the same while no wheel is in the air, the full sub-steps
   otherwise). The default curve with ``stability`` (today's rule) and both, alternated,
   fresh processes, warm caches, two threads; then the frequencies where a limit moved
   again with both steps halved (``bench_convergence``'s reference), to see which side the
   finer step takes.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

RULES = ("stability", "multirate", "multirate-ground")

CURVE = r"""
import json, sys, time
from derail.studies.curves.curve_options import CurveOptions
from derail.studies.curves.limit_curve import limit_curve
from derail.studies.engine.fields import parse_frequencies
rule, dt, freqs = sys.argv[1], float(sys.argv[2]), sys.argv[3]
solver = {"fine_step_rule": rule}
if dt != 1e-3:
    solver.update(dt_tread=dt, output_dt=5e-3)
t0 = time.perf_counter()
res = limit_curve(CurveOptions(frequencies=parse_frequencies(freqs),
                               scenario={"solver": solver}), workers=2)
print(json.dumps({"wall_s": time.perf_counter() - t0, "runs": sum(len(p.runs) for p in res),
                  "freqs": [p.frequency_hz for p in res],
                  "limits_mm": [round(p.limit_amplitude_m * 1e3, 3) for p in res],
                  "modes": [p.mode for p in res], "wheels": [p.wheel for p in res]}))
"""


def census() -> dict:
    """Part 1: stiff wheels and wheelsets per stiff coarse step, this tree's code."""
    import numpy as np

    from derail.kernels.layout import CONTACT_TWO_POINT
    from derail.run.scenario import SCENARIO_DIR, load_scenario
    from derail.run.simulate import simulate
    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.curves.limit_curve import limit_curve
    from derail.studies.engine.fields import parse_frequencies

    pts = limit_curve(CurveOptions(frequencies=parse_frequencies("0.5:3.0:0.25")), workers=2)
    wheels = np.zeros(9, dtype=int)
    wheelsets = np.zeros(5, dtype=int)
    steps = 0
    air = 0
    for p in pts:
        sc = load_scenario(SCENARIO_DIR / "artificial_wave.toml", {
            "excitation.lateral.frequency": p.frequency_hz,
            "excitation.lateral.amplitude": p.limit_amplitude_m - 1e-3})
        r = simulate(sc)
        c = r.wheel["contact"].astype(int)
        stiff = (c >= CONTACT_TWO_POINT) | (r.wheel["Q_guard"] > 0.0)
        wheels += np.bincount(stiff.sum(axis=1), minlength=9)
        wheelsets += np.bincount(stiff.reshape(len(c), 4, 2).any(axis=2).sum(axis=1),
                                 minlength=5)
        steps += len(c)
        air += int((stiff.any(axis=1) & (c == 0).any(axis=1)).sum())
    return {"runs": len(pts), "steps": steps, "wheels": wheels.tolist(),
            "wheelsets": wheelsets.tolist(), "stiff_with_air": air}


def timed(code: Path, rule: str, dt: float = 1e-3, freqs: str = "0.5:3.0:0.25") -> dict:
    env = dict(os.environ, PYTHONPATH=str(code))
    out = subprocess.run([sys.executable, "-c", CURVE, rule, repr(dt), freqs], env=env,
                         cwd=code, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def prototype(rev: str, rounds: int) -> dict:
    """Part 2: the prototype's rules, alternated; the moved limits at halved steps."""
    with tempfile.TemporaryDirectory() as tmp:
        wt = Path(tmp) / "prototype"
        subprocess.run(["git", "worktree", "add", "-q", "--detach", str(wt), rev], cwd=ROOT,
                       check=True)
        try:
            for rule in RULES:  # warm the caches, untimed
                timed(wt, rule)
            walls = {rule: [] for rule in RULES}
            last = {}
            for k in range(rounds):
                for rule in (RULES if k % 2 == 0 else RULES[::-1]):
                    last[rule] = timed(wt, rule)
                    walls[rule].append(last[rule]["wall_s"])
            ref = last["stability"]
            moved = sorted({f for rule in RULES[1:] for f, a, b in
                            zip(ref["freqs"], ref["limits_mm"], last[rule]["limits_mm"],
                                strict=True) if a != b})
            halved = {}
            if moved:
                fs = ",".join(f"{f:g}" for f in moved)
                halved = {rule: timed(wt, rule, 5e-4, fs) for rule in RULES}
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(wt)], cwd=ROOT,
                           check=False)
    return {"walls": walls, "curves": last, "halved": halved}


def share(counts, first: int) -> str:
    tot = sum(counts[first:])
    return ", ".join(f"{k}: {100 * n / tot:.1f} %" for k, n in enumerate(counts) if k >= first
                     and n)


def mean(counts, first: int) -> float:
    tot = sum(counts[first:])
    return sum(k * n for k, n in enumerate(counts) if k >= first) / tot


def report(cen: dict, pro: dict, rev: str, rounds: int, m: dict) -> list[str]:
    w, cur, hal = pro["walls"], pro["curves"], pro["halved"]
    base = min(w["stability"])
    stiff_steps = sum(cen["wheelsets"][1:])
    lines = [
        "<!-- multirate: written by benchmarks/bench_multirate.py -->",
        "",
        "## The stiff contact sub-stepped alone: a multirate step (issue 50, lever 1)",
        "",
        f"Machine: {m['cpu']}, {m['logical_cores']} cores, Python {m['python']}, numba "
        f"{m['numba']}; `python benchmarks/bench_multirate.py --prototype {rev} --rounds "
        f"{rounds}`.",
        "",
        f"**Where the stiffness sits.** The {cen['runs']} runs 1 mm below the default curve's "
        f"limits, {cen['steps']} coarse steps, {stiff_steps} of them in stiff contact. Stiff "
        f"wheels per stiff step (of 8): {share(cen['wheels'], 1)} (mean "
        f"{mean(cen['wheels'], 1):.2f}); stiff wheelsets (of 4): {share(cen['wheelsets'], 1)} "
        f"(mean {mean(cen['wheelsets'], 1):.2f}); {cen['stiff_with_air']} of the stiff steps "
        "also have a wheel in the air. The shaking pushes the whole car against one rail: "
        "the stiffness is one side's four wheels on their rail masses, not one wheel's, so a "
        "multirate step leaves out of its sub-steps at most the suspension and the other "
        "side's four wheels (about half of a right-hand side, benchmarks/RESULTS.md \"Where a "
        "run's time goes\"). A prototype that sub-stepped whole wheelsets measured slower "
        "than today's rule (0.75-3.0 Hz: 1.04-1.17 times its wall, in a hand-run "
        "sitting of two rounds) and diverged at 0.5 Hz, 360 mm, in rocking: its slow forces "
        "on a line are an explicit two-stage scheme, stable to |lambda| h = 2 where "
        "RK-Gill's coarse step holds to 2.785, and the heavily loaded treads of a rocking "
        "car are past it.",
        "",
        f"**The prototype** (commit {rev}): the default curve (0.5-3.0 Hz, 1 mm), best of "
        f"{rounds} alternated:",
        "",
        "| rule | wall | against `stability` | runs | limits that moved (mm) and modes |",
        "|---|---|---|---|---|",
    ]
    ref = cur["stability"]
    for rule in RULES:
        c = cur[rule]
        diffs = [f"{f:g} Hz {a:g} -> {b:g} ({ma} -> {mb})" for f, a, b, ma, mb in
                 zip(ref["freqs"], ref["limits_mm"], c["limits_mm"], ref["modes"], c["modes"],
                     strict=True) if a != b or ma != mb]
        each = ", ".join(f"{x:.1f}" for x in w[rule])
        lines.append(f"| `{rule}` | {min(w[rule]):.1f} s ({each}) | "
                     f"{min(w[rule]) / base:.2f} | {c['runs']} | "
                     f"{'; '.join(diffs) if diffs else 'none'} |")
    if hal:
        lines += ["", "The same frequencies with both steps halved (1/2000 s, 1/10000 s):", ""]
        for rule in RULES:
            h = hal[rule]
            lines.append(f"- `{rule}`: " + "; ".join(
                f"{f:g} Hz {a:g} mm ({mo})" for f, a, mo in zip(h["freqs"], h["limits_mm"],
                                                                h["modes"], strict=True)))
    lines += ["", verdict(cur, hal, w), ""]
    lines += [
        "<!-- /multirate -->",
    ]
    return lines


def verdict(cur: dict, hal: dict, w: dict) -> str:
    """What the halved steps say of the moved limits, and what is kept."""
    ref = cur["stability"]
    out = []
    for rule in RULES[1:]:
        save = min(w[rule]) / min(w["stability"])
        moved = [(f, a, b) for f, a, b in zip(ref["freqs"], ref["limits_mm"],
                                               cur[rule]["limits_mm"], strict=True) if a != b]
        worst = max((abs(b - a) for _, a, b in moved), default=0.0)
        side = []
        for f, a, b in moved:
            h = dict(zip(hal["stability"]["freqs"], hal["stability"]["limits_mm"], strict=True))
            hr = dict(zip(hal[rule]["freqs"], hal[rule]["limits_mm"], strict=True))
            side.append(f"{f:g} Hz: halved {h[f]:g} (`stability`), {hr[f]:g} (`{rule}`)"
                        f" against {a:g} / {b:g} at the default step")
        out.append(f"`{rule}`: {save:.2f} of the wall, {len(moved)} limit(s) moved, by up to "
                   f"{worst:g} mm" + (f" ({'; '.join(side)})" if side else "") + ".")
    return ("Read: " + " ".join(out) + " Where the halved steps agree with `stability` at "
            "the default step, the move is the split's error (its slow forces held to a line "
            "over 1/1000 s). Neither rule is kept (main reverts the prototype): what a "
            "multirate step can save is bounded by the half of a right-hand side the stiff "
            "side leaves out, and each form changes results today's rule has converged.")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--prototype", required=True, help="the prototype's commit")
    ap.add_argument("--rounds", type=int, default=2)
    args = ap.parse_args()
    from _machine import machine_info, save_results, write_section

    rev = subprocess.run(["git", "rev-parse", "--short", args.prototype], cwd=ROOT, check=True,
                         capture_output=True, text=True).stdout.strip()
    cen = census()
    pro = prototype(rev, args.rounds)
    m = machine_info()
    save_results("multirate", {"machine": m, "prototype": rev, "census": cen, **pro})
    write_section("multirate", report(cen, pro, rev, args.rounds, m))


if __name__ == "__main__":
    main()
