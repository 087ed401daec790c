"""What each candidate model form does to the car (issue 38, item 4; a finding for
docs/calibration.md, not tuning): for the representative car, the car with an anti-roll bar
of 1, 2, 4 and 8 times the air springs' own roll stiffness per truck (0.80 MN m/rad), and
the car with relief valves on its lateral, yaw and air-spring dampers opening at 0.1 or
0.3 m/s: the car body's sway modes below 2 Hz (`derail modes`), the limit at 1.5 Hz
(`derail limit-curve --frequencies 1.5`) and the Kobe record's critical scale (`derail
record-limit kobe-ns --vertical kobe-ud --polarity -`), the commands the calibration's
targets run. Usage: python scripts/model_forms.py OUT (about 8 min on two cores); writes
the variants' vehicle files, each command's output and OUT/model_forms.json.
"""

import json
import re
import subprocess
import sys
from pathlib import Path

from derail.vehicle.parameters import VEHICLE_DIR, load_vehicle

#: N m/rad per truck: 2 k_s b_s^2 of the representative car (0.802e6), rounded, so that the
#: scan's steps are the round values docs/calibration.md quotes
AIR_SPRING_ROLL = 0.80e6
BARS = (1, 2, 4, 8)       # times AIR_SPRING_ROLL
RELIEF_SPEEDS = (0.1, 0.3)  # m/s at which the valves open
RATIO = 0.1               # damping past the valve, as a share of the damping below


def _bar_file(out: Path, times: int) -> Path:
    text = (VEHICLE_DIR / "shinkansen_arb.toml").read_text()
    k = times * AIR_SPRING_ROLL
    text = re.sub(r"roll_stiffness = \{ value = 0\.0,", f"roll_stiffness = {{ value = {k!r},",
                  text, count=1)
    text = text.replace('name = "shinkansen_arb"', f'name = "bar_{times}x"', 1)
    p = out / f"bar_{times}x.toml"
    p.write_text(text)
    return p


def _relief_file(out: Path, speed: float) -> Path:
    text = (VEHICLE_DIR / "shinkansen.toml").read_text()
    text = text.replace('name = "shinkansen"', f'name = "relief_{speed:g}"', 1)
    src = (f"what-if: the valve opens at {speed:g} m/s of the damper's own linear force "
           "(no published value in reach)")
    veh = load_vehicle("shinkansen")
    forces = {"lateral_force": veh["lateral_damper.damping"] * speed,
              "yaw_force": veh["yaw_damper.damping"] * speed,
              "secondary_vertical_force": veh["secondary.vertical_damping"] * speed,
              "primary_vertical_force": 0.0}
    text += "\n[damper_relief]\n" + "".join(
        f'{k} = {{ value = {v!r}, unit = "N", source = "{src}" }}\n' for k, v in forces.items())
    text += (f'ratio = {{ value = {RATIO}, unit = "1", source = "what-if: past the valve a '
             'tenth of the damping" }\n')
    p = out / f"relief_{speed:g}.toml"
    p.write_text(text)
    return p


def _cli(*args) -> dict:
    run = subprocess.run([sys.executable, "-m", "derail.cli", *args, "--json"],
                         capture_output=True, text=True, check=True)
    return json.loads(run.stdout.strip().splitlines()[-1])


def main(out: str) -> None:
    root = Path(out)
    root.mkdir(parents=True, exist_ok=True)
    cars = {"none": "shinkansen"}
    cars |= {f"anti-roll bar {t} x": str(_bar_file(root, t)) for t in BARS}
    cars |= {f"relief at {s:g} m/s": str(_relief_file(root, s)) for s in RELIEF_SPEEDS}
    result = {}
    print("| form | car-body modes below 2 Hz [Hz] | limit at 1.5 Hz [mm] | Kobe critical "
          "scale | Kobe wheel |", flush=True)
    print("|---|---|---|---|---|")
    for i, (name, veh) in enumerate(cars.items()):
        modes = _cli("modes", "--vehicle", veh, "-o", str(root / f"modes_{i}"), "--overwrite",
                     "--quiet")
        lc = _cli("limit-curve", "--vehicle", veh, "--frequencies", "1.5", "-o",
                  str(root / f"curve_{i}"), "--overwrite", "--quiet")
        kobe = _cli("record-limit", "kobe-ns", "--vertical", "kobe-ud", "--polarity", "-",
                    "--scale-max", "4", "--tol", "0.01", "--vehicle", veh, "-o",
                    str(root / f"kobe_{i}"), "--overwrite")
        body = [round(f, 2) for f, n in zip(modes["frequency_hz"], modes["name"], strict=True)
                if f < 2.0 and ("sway" in n or "car-body" in n)]
        upper = next((round(f, 2) for f, n in zip(modes["frequency_hz"], modes["name"],
                                                  strict=True) if n == "upper sway"), None)
        result[name] = {"vehicle": veh, "body_modes_hz": body, "upper_sway_hz": upper,
                        "limit_1.5hz_mm": round(lc["limit_amplitude_m"][0] * 1e3, 1),
                        "mode_1.5hz": lc["mode"][0], "kobe_scale": kobe["critical_scale"][0],
                        "kobe_wheel": kobe["wheel"][0]}
        r = result[name]
        print(f"| {name} | {', '.join(map(str, body))} | {r['limit_1.5hz_mm']} "
              f"({r['mode_1.5hz']}) | {r['kobe_scale']} | {r['kobe_wheel']} |", flush=True)
    (root / "model_forms.json").write_text(json.dumps(result, indent=1))


if __name__ == "__main__":
    main(sys.argv[1])
