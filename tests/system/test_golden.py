"""The default limit curve against its golden file (tests/system/golden/README.md): the same
limits, outcomes, rocking flags and wheels, and the same runs of the search, exactly."""

import json
import sys
from pathlib import Path

import pytest

GOLDEN = Path(__file__).resolve().parent / "golden" / "default_curve.json"


def _curve():
    from derail.studies.curves import limit_curve as lc
    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.engine import fields

    opts = CurveOptions(frequencies=fields.parse_frequencies("0.5:3.0:0.25"))
    return lc.limit_curve(opts, workers=2)


def _record(points):
    return [{"frequency_hz": p["frequency_hz"],
             "limit_amplitude_m": round(p["limit_amplitude_m"], 9), "mode": p["mode"],
             "rocking": bool(p["rocking"]), "wheel": p["wheel"],
             "runs": [[round(r["amplitude_m"], 9), bool(r["derailed"]), r["mode"],
                       bool(r["rocking"])] for r in p["runs"]]} for p in points]


@pytest.mark.slow
def test_the_default_curve_is_the_golden_one():
    golden = json.loads(GOLDEN.read_text())["points"]
    now = _record(_curve())
    for g, n in zip(golden, now, strict=True):
        assert n["frequency_hz"] == g["frequency_hz"]
        assert (n["limit_amplitude_m"], n["mode"], n["rocking"], n["wheel"]) == (
            g["limit_amplitude_m"], g["mode"], g["rocking"], g["wheel"]), g["frequency_hz"]
        assert n["runs"] == g["runs"], g["frequency_hz"]


if __name__ == "__main__" and "--write" in sys.argv:
    doc = json.loads(GOLDEN.read_text())
    doc["points"] = _record(_curve())
    GOLDEN.write_text(json.dumps(doc, indent=1) + "\n")
    print(f"wrote {GOLDEN}")
