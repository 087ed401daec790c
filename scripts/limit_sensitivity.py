"""Which physical change of issue 11 sets the limit (a finding for docs/limit-curves.md, not
tuning): the limit at 1.0, 1.5 and 2.0 Hz for the default car and for variants that undo one
change in the vehicle file. Usage: python scripts/limit_sensitivity.py OUT.json (about 40 s
on two cores); docs/limit-curves.md's table: python scripts/doc_tables.py variants."""

import json
import sys

from derail.studies.curves import limit_curve as lc
from derail.studies.curves.curve_options import CurveOptions

VARIANTS = {
    "default": {},
    "lateral stopper without its stiff end": {"lateral_stopper.stiff_stiffness": 0.0},
    "primary read per wheelset (0.59 MN/m per box)": {"primary.vertical_stiffness": 5.9e5,
                                                       "primary.vertical_damping": 1.96e4},
    "no primary bump/rebound stops": {"primary.vertical_stopper_stiffness": 0.0},
}


def variant(overrides: dict) -> list:
    """(frequency [Hz], limit [mm], mode) at 1.0, 1.5 and 2.0 Hz of the car with
    ``overrides`` (2 mm)."""
    opts = CurveOptions(frequencies=[1.0, 1.5, 2.0], tol_m=2e-3, amp_max_m=0.6,
                           check_monotonic=False,
                           scenario={"vehicle": {"name": "shinkansen", "overrides": overrides}})
    return [(p["frequency_hz"], round(p["limit_amplitude_m"] * 1e3, 1), p["mode"])
            for p in lc.limit_curve(opts, workers=2)]


def table(result: dict) -> str:
    lines = ["| variant | 1.0 Hz | 1.5 Hz | 2.0 Hz |", "|---|---|---|---|"]
    for name, pts in result.items():
        lines.append(f"| {name} | " + " | ".join(f"{a:.0f} {m}" for _, a, m in pts) + " |")
    return "\n".join(lines)


def main(out: str) -> None:
    result = {}
    for name, overrides in VARIANTS.items():
        result[name] = variant(overrides)
        print(name, result[name], flush=True)
    with open(out, "w") as f:
        json.dump(result, f, indent=1)


if __name__ == "__main__":
    main(sys.argv[1])
