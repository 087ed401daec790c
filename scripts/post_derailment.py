"""The default car past its derailment, with and without the axle boxes' L-shaped guides
(issue 41; the tables of docs/post-derailment.md): the Kobe record (NS + UD, 200 km/h,
polarity -1) at scales 1.0-1.6 and the paper's artificial wave at 1.5 Hz above its limit,
each run going on 2 s past its derailment. Per run: the derailment, the largest wheelset
offset from the track and when, the body's offset and roll, the bed's largest force.

    python scripts/post_derailment.py [--after 2] [--json OUT.json]

Each case is one `derail.simulate` of a bundled scenario; about a minute on two cores.
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ThreadPoolExecutor

from derail import simulate
from derail.run.scenario import load_scenario

KOBE_SCALES = (1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6)
#: the artificial wave at 1.5 Hz: the default car's limit is 130 mm (docs/limit-curves.md)
WAVE_AMPLITUDES = (0.14, 0.16, 0.20)


def cases(after: float):
    for scale in KOBE_SCALES:
        for guides in (False, True):
            yield (f"Kobe x {scale:g}", guides, "kobe_200kmh",
                   {"excitation.lateral.factor": scale, "excitation.vertical.factor": scale,
                    "solver.after_derailment": after, "guides.enabled": guides})
    for amp in WAVE_AMPLITUDES:
        for guides in (False, True):
            yield (f"wave 1.5 Hz, {amp * 1e3:.0f} mm", guides, "artificial_wave",
                   {"excitation.lateral.amplitude": amp, "excitation.lateral.frequency": 1.5,
                    "duration": 0.3 + 5 / 1.5 + 3.0, "solver.after_derailment": after,
                    "guides.enabled": guides})


def run_case(case):
    name, guides, scenario, sets = case
    res = simulate(load_scenario(scenario, sets))
    row = {"case": name, "guides": guides, "derailed": res.derailed, "status": res.status,
           "message": res.message,
           "mode": res.derail_mode + (" (rocking)" if res.derail_rocking else ""),
           "time_s": res.derail_time if res.derailed else None,
           "wall_s": res.info["wall_s"]}
    post = res.info.get("post_derailment")
    if post:
        j = post["largest_offset_wheelset"]
        row.update({"offset_m": post["wheelset_offset_m"][j - 1], "wheelset": j,
                    "offset_time_s": post["wheelset_offset_time_s"][j - 1],
                    "body_offset_m": post["body_offset_m"], "body_roll_deg":
                    post["body_roll_rad"] * 57.29578, "bed_force_kN":
                    post["max_bed_force_N"] / 1e3})
    return row


def table(rows) -> str:
    lines = ["| case | guides | derailment | largest wheelset offset | body offset | body roll | "
             "bed force |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["status"] not in (0, 1):  # never a result: said as what it is
            lines.append(f"| {r['case']} | {'on' if r['guides'] else 'off'} | {r['message']} "
                         "| - | - | - | - |")
            continue
        if not r["derailed"]:
            lines.append(f"| {r['case']} | {'on' if r['guides'] else 'off'} | none | - | - | - "
                         "| - |")
            continue
        lines.append(
            f"| {r['case']} | {'on' if r['guides'] else 'off'} | {r['mode']} at "
            f"{r['time_s']:.2f} s | {r['offset_m'] * 1e3:.0f} mm (wheelset {r['wheelset']}, "
            f"{r['offset_time_s'] - r['time_s']:.2f} s after) | {r['body_offset_m'] * 1e3:.0f} mm"
            f" | {r['body_roll_deg']:.1f} deg | {r['bed_force_kN']:.0f} kN |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--after", type=float, default=2.0, help="seconds past the derailment")
    ap.add_argument("--json", default=None, help="also write the rows to this file")
    args = ap.parse_args()
    with ThreadPoolExecutor(2) as pool:
        rows = list(pool.map(run_case, cases(args.after)))
    print(table(rows))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
