"""Planted changes in the contact after a derailment (issue 54, item 2): each a plausible bug in
derail/kernels/derailed.py or wheel_rail.py (the guard's top, the guide), applied one at a time
to the source, the kernels' tests of that contact run against it, the source restored. A change
the tests pass is a survivor: a rule no test pins. Outside the CI run (it edits the checkout);
results in benchmarks/RESULTS.md.

    python benchmarks/mutants_derailed.py          # every planted change
    python benchmarks/mutants_derailed.py 7 8      # some, by their number from 1
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
KERNELS = ROOT / "derail" / "kernels"
TESTS = ["tests/kernels/test_derailed.py", "tests/kernels/test_wheel_rail.py"]

#: (what, the text, its replacement, which occurrence: 0 first, -1 last[, kernel file])
MUTANTS = [
    ("friction sign of a flange tip on the head's top",
     "q = mu * p * sliding(ywr_d, vr)", "q = -mu * p * sliding(ywr_d, vr)", 0),
    ("friction sign of a guide on the head's top",
     "q = par[P_GUIDE_MU] * p * sliding(ywr_d, vr)",
     "q = -par[P_GUIDE_MU] * p * sliding(ywr_d, vr)", 0),
    ("the gauge face's lever arm, a wheel sunk within the tables",
     "par[P_BW] + par[P_RIM_Y]", "par[P_BW] + par[P_TIP_Y]", 0),
    ("the gauge face's lever arm, a wheel past the tables inward",
     "par[P_BW] + par[P_RIM_Y]", "par[P_BW] + par[P_TIP_Y]", -1),
    ("SUNK 0.02 -> 0.05", "SUNK = 0.02", "SUNK = 0.05", 0),
    ("the bed's friction sign", "par[P_BED_MU] * p * sliding(v_bed", "-par[P_BED_MU] * p * "
     "sliding(v_bed", 0),
    ("a face's friction against the vertical motion dropped",
     "return f, -mu * f * sliding(dzd0, v_reg)", "return f, 0.0", 0),
    ("the guard top's roll moment dropped",
     "return 0.0, 0.0, p, s * par[P_GUARD_ARM] * math.cos(ph) * p", "return 0.0, 0.0, p, 0.0",
     0, "wheel_rail.py"),
    ("the guide's height at the contact point's arm, not its own",
     "lever = s * (par[P_GUIDE_ARM] - par[P_ROLL_ARM])", "lever = 0.0", 0, "wheel_rail.py"),
]


def planted(text: str, old: str, new: str, which: int) -> str:
    i = text.index(old) if which == 0 else text.rindex(old)
    return text[:i] + new + text[i + len(old):]


def main() -> None:
    rows = []
    pick = [int(a) for a in sys.argv[1:]]
    for k, (what, old, new, which, *where) in enumerate(MUTANTS, 1):
        if pick and k not in pick:
            continue
        source = KERNELS / (where[0] if where else "derailed.py")
        original = source.read_text()
        try:
            source.write_text(planted(original, old, new, which))
            r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-x", "-p",
                                "no:cacheprovider", *TESTS], cwd=ROOT, capture_output=True,
                               text=True)
            rows.append((what, "killed" if r.returncode else "SURVIVED",
                         r.stdout.strip().splitlines()[-1] if r.stdout.strip() else ""))
            print(f"{rows[-1][1]:9} {what}: {rows[-1][2]}", flush=True)
        finally:
            source.write_text(original)
    print("\n| planted change | result | tests |\n|---|---|---|")
    for what, res, line in rows:
        print(f"| {what} | {res} | {line} |")


if __name__ == "__main__":
    main()
