"""The input faults of issue 49, each run as a user would (`derail ...` in a scratch folder),
with the first warning or error line each gives: the table of the issue's closing note.

    python scripts/fault_cases.py
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DERAIL = str(Path(sys.executable).parent / "derail")

CASES = [
    ("targets polarity = 2", ["calibrate", "--targets", "pol2.toml", "-o", "o1"]),
    ("limit target without frequency_hz", ["calibrate", "--targets", "nofreq.toml", "-o", "o2"]),
    ("stand-in slope on a misspelt value", ["calibrate", "--targets", "slope.toml", "-o", "o3"]),
    ("[guides] gap = 0.05", ["run", "artificial_wave", "--set", "guides.enabled=true", "--set",
                             "guides.gap=0.05", "-o", "g.h5"]),
    ("stop_on_derailment=false, after 0", ["run", "artificial_wave", "--set",
                                           "solver.stop_on_derailment=false", "--duration",
                                           "0.2", "--no-plot", "-o", "s.h5"]),
    ("Kobe factor 1e6", ["run", "kobe_200kmh", "--set", "excitation.lateral.factor=1e6",
                         "--duration", "0.2", "--no-plot", "-o", "k.h5"]),
    ("dt_tread = 1e-300", ["run", "artificial_wave", "--set", "solver.dt_tread=1e-300", "-o",
                           "d.h5"]),
    ("output a symlink loop", ["run", "artificial_wave", "-o", "loopa"]),
    ("--after-derailment 1e6", ["run", "artificial_wave", "--after-derailment", "1e6", "-o",
                                "a.h5"]),
    ("containment --offset 150", ["containment", "--offset", "150", "-o", "c1"]),
    ("containment --devices none,none", ["containment", "--devices", "none,none", "-o", "c2"]),
    ("containment --frequencies 2.0,2.0000001", ["containment", "--frequencies",
                                                 "2.0,2.0000001", "-o", "c3"]),
    ("primary.vertical_stiffness = 1e13", ["run", "artificial_wave", "--set",
                                           "vehicle.primary.vertical_stiffness=1e13", "-o",
                                           "e.h5"]),
    ("track.guard.stiffness = inf", ["run", "artificial_wave", "--set",
                                     "track.guard.enabled=true", "--set",
                                     "track.guard.stiffness=inf", "-o", "i.h5"]),
    ("[track.bed] friction = 100", ["run", "artificial_wave", "--set", "track.bed.friction=100",
                                    "--duration", "0.2", "--no-plot", "-o", "b.h5"]),
    ("--quick --frequencies a --tol 0", ["limit-curve", "--quick", "--frequencies", "a",
                                         "--tol", "0", "-o", "q"]),
    ("--frequencies 0.5:3.0:1e-9", ["limit-curve", "--frequencies", "0.5:3.0:1e-9", "-o", "q2"]),
]


def _files(d: Path) -> None:
    paper = (ROOT / "data" / "calibration" / "paper.toml").read_text()
    (d / "pol2.toml").write_text(paper.replace("polarity = -1", "polarity = 2"))
    (d / "nofreq.toml").write_text(paper.replace("frequency_hz = 1.5\n", ""))
    stand_in = (ROOT / "data" / "calibration" / "stand_in.toml").read_text()
    (d / "slope.toml").write_text(stand_in.replace('"car_body.mass" = 0.005',
                                                   '"car_body.mas" = 0.005'))
    os.symlink(d / "loopb", d / "loopa")
    os.symlink(d / "loopa", d / "loopb")


def main() -> None:
    print("| case | now |\n|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        _files(d)
        for name, args in CASES:
            r = subprocess.run([DERAIL, *args], capture_output=True, text=True, cwd=d,
                               timeout=600)
            said = [x for x in (r.stderr + r.stdout).splitlines()
                    if x.startswith(("error", "warning"))]
            first = said[0] if said else (r.stdout.strip().splitlines() or [""])[-1]
            print(f"| {name} | exit {r.returncode}: {first[:150]} |", flush=True)


if __name__ == "__main__":
    main()
