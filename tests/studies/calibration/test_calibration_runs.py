"""One car of a calibration: the paper's two kinds of target run for real (a limit, a record's
critical scale), each output proven by its own runs, a tampered one caught."""

import pytest

from derail.studies.calibration import calibration_runs
from derail.studies.calibration.calibration_file import CalibrationCase
from derail.studies.calibration.calibration_runs import CalibrationOptions
from derail.vehicle.parameters import load_vehicle


@pytest.mark.slow
def test_one_cars_real_outputs_are_proven_by_their_runs(tmp_path):
    """The two kinds of the paper's targets, cheaply: the limit at 2.5 Hz to 10 mm and the
    Kobe record's critical scale over 9 s to 0.1."""
    p = tmp_path / "real.toml"
    p.write_text("""
[[target]]
name = "limit"
kind = "limit"
frequency_hz = 2.5
value = 0.08
accept = [0.07, 0.09]
tol_m = 0.01
amp_max_m = 0.4
source = "test"

[[target]]
name = "kobe"
kind = "record_scale"
record = "kobe-ns"
vertical = "kobe-ud"
duration_s = 9.0
at_most = 1.0
sigma = 0.01
tol = 0.1
scale_max = 2.0
source = "test"
""")
    co = CalibrationOptions(targets=str(p), samples=2, waves=0).validated()
    veh = load_vehicle()
    vals = {k: veh[k] for k in veh.ranges}
    outs, proofs = calibration_runs.case_outputs(co, vals, {})
    assert 0.03 < outs["limit"] < 0.2 and 0.5 < outs["kobe"] <= 2.0
    case = CalibrationCase(wave=0, index=0, values=vals, outputs=outs, proofs=proofs)
    assert calibration_runs.unproven(case, co) is None
    bad = CalibrationCase(wave=0, index=0, values=vals,
                              outputs={**outs, "kobe": outs["kobe"] - 0.1}, proofs=proofs)
    assert "kobe" in calibration_runs.unproven(bad, co)
