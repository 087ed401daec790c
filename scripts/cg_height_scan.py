"""Why a lower and a higher centre of gravity both raise the 1.5 Hz limit (issue 48, item 6):
the limit of the artificial wave at 1.5 Hz (1 mm) with the car body's CG height scaled, and
per factor the first derailing run at the limit (mode, wheel, time, rocking, the climb
and roll margins of the last safe run below it) and the body's roll at the limit. Results
in docs/limit-curves.md ("The CG height").

    python scripts/cg_height_scan.py [--factors 0.8:1.25:0.025] [--json OUT.json]

About 15 s on two cores (ten factors).
"""

from __future__ import annotations

import argparse
import json

from derail.run.result import wheel_label
from derail.studies.curves.curve_options import CurveOptions
from derail.studies.curves.limit_curve import limit_curve
from derail.studies.curves.sensitivity import base_value
from derail.studies.engine.fields import parse_frequencies

NAME = "car_body.cg_height"
#: the factors of docs/limit-curves.md's table
FACTORS = (0.8, 0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.15, 1.2, 1.25)


def point(factor: float, frequency: float = 1.5, tol: float = 1e-3) -> dict:
    cg = base_value(NAME) * factor
    opts = CurveOptions(frequencies=[frequency], tol_m=tol,
                        scenario={"vehicle": {"overrides": {NAME: cg}}})
    (p,) = limit_curve(opts, None, workers=1)
    runs = sorted(p["runs"], key=lambda r: r["amplitude_m"])
    at = next(r for r in runs if r["derailed"] and abs(r["amplitude_m"]
                                                     - p["limit_amplitude_m"]) < 1e-9)
    below = [r for r in runs if not r["derailed"] and r["amplitude_m"] < at["amplitude_m"]]
    safe = below[-1] if below else None
    return {"factor": factor, "cg_height_m": cg, "limit_mm": p["limit_amplitude_m"] * 1e3,
            "mode": at["mode"], "wheel": wheel_label(at["wheel"]), "time_s": at["time_s"],
            "rocking": bool(at["rocking"]), "side_lift_mm": at["side_lift_m"] * 1e3,
            "safe_margin_climb": safe["margin_climb"] if safe else float("nan"),
            "safe_margin_roll": safe["margin_roll"] if safe else float("nan")}


def rows(factors=FACTORS) -> list:
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(2) as pool:
        return list(pool.map(point, factors))


def table(rows) -> str:
    lines = ["| CG factor | CG [m] | limit [mm] | mode at the limit | wheel | time [s] | "
             "rocked before (side lift) | last safe run: climb / roll margin |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['factor']:.3f} | {r['cg_height_m']:.3f} | {r['limit_mm']:.0f} | "
                     f"{r['mode']} | {r['wheel']} | {r['time_s']:.2f} | "
                     f"{'yes' if r['rocking'] else 'no'} ({r['side_lift_mm']:.0f} mm) | "
                     f"{r['safe_margin_climb']:.2f} / {r['safe_margin_roll']:.2f} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--factors", default=None, help="START:STOP:STEP (default: 0.8-1.25 by "
                                                    "0.05)")
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    factors = ([round(f, 6) for f in parse_frequencies(args.factors)] if args.factors
               else FACTORS)
    got = rows(factors)
    print(table(got))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(got, fh, indent=1, default=float)


if __name__ == "__main__":
    main()
