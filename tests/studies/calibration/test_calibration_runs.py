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
    # each output is its study's own answer for the car: the limit curve's at 2.5 Hz to
    # 10 mm, the record limit's over 9 s to 0.1 (the same options the targets file gives)
    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.curves.limit_curve import limit_curve
    from derail.studies.records.record_limit import record_limit
    from derail.studies.records.record_options import RecordOptions

    (lim,) = limit_curve(CurveOptions(frequencies=[2.5], tol_m=0.01, amp_max_m=0.4), workers=1)
    assert outs["limit"] == lim.limit_amplitude_m
    rec = record_limit(RecordOptions("kobe-ns", "kobe-ud", duration_s=9.0, tol=0.1,
                                     scale_max=2.0), polarities=[-1], workers=1)
    assert outs["kobe"] == rec[0].critical_scale
    case = CalibrationCase(wave=0, index=0, values=vals, outputs=outs, proofs=proofs)
    assert calibration_runs.unproven(case, co) is None
    bad = CalibrationCase(wave=0, index=0, values=vals,
                              outputs={**outs, "kobe": outs["kobe"] - 0.1}, proofs=proofs)
    assert "kobe" in calibration_runs.unproven(bad, co)
