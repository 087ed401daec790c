"""The studies' typed records: fixed fields, a plain-JSON round trip, read access by name."""

import json
import math

import pytest

from derail.studies.engine.points import CurvePoint, CurveRun, ScalePoint, ScaleRun

RUN = dict(frequency_hz=2.0, amplitude_m=0.07, derailed=True, status=1, mode="jumping",
           wheel=3, time_s=1.4, max_q_over_p=2.1, max_q_over_p_15ms=1.9, max_unloading=1.0,
           mode_load=0.0, max_lift_m=0.05, max_y_wr_m=0.02, rocking=True, side_lift_m=0.06,
           wall_s=0.8, margin_climb=1.2, margin_roll=0.3, margin_lift=0.9)


def _point():
    return CurvePoint(frequency_hz=2.0, limit_amplitude_m=0.07, mode="jumping", wheel=3,
                      rocking=True, non_monotonic=False, method="margin",
                      runs=[CurveRun(**RUN), CurveRun(**{**RUN, "derailed": False,
                                                          "amplitude_m": 0.069})])


def test_a_record_with_a_missing_or_unknown_field_is_an_error():
    with pytest.raises(TypeError):
        CurveRun(**{k: v for k, v in RUN.items() if k != "status"})
    with pytest.raises(TypeError):
        CurveRun(**RUN, max_qp=1.0)
    with pytest.raises(ValueError, match="max_qp"):
        CurveRun.from_dict({**RUN, "max_qp": 1.0})


def test_json_round_trip_keeps_every_field_and_the_runs_types():
    p = _point()
    back = CurvePoint.from_dict(json.loads(json.dumps(p.to_dict())))
    assert json.dumps(back.to_dict()) == json.dumps(p.to_dict())  # NaN fields too
    assert back.runs == p.runs
    assert all(isinstance(r, CurveRun) for r in back.runs)
    s = ScalePoint(polarity=-1, critical_scale=math.inf, mode="", rocking=False, wheel=-1,
                   time_s=math.nan, runs=[ScaleRun(scale=2.0, polarity=-1, derailed=False,
                                                   mode="", wheel=-1, rocking=False,
                                                   time_s=math.nan, max_q_over_p=0.4)])
    back = ScalePoint.from_dict(json.loads(json.dumps(s.to_dict())))
    assert back.critical_scale == math.inf and isinstance(back.runs[0], ScaleRun)


def test_fields_read_by_name_as_in_the_json():
    p = _point()
    assert p["limit_amplitude_m"] == p.limit_amplitude_m == p.get("limit_amplitude_m")
    assert p.get("no_such_field", "absent") == "absent"
    with pytest.raises(KeyError):
        p["no_such_field"]
    assert list(p.keys()) == list(p.to_dict())
    assert dict(p.items())["runs"][0]["margin_climb"] == 1.2


def test_a_trains_wheel_is_named_with_its_car_and_read_back():
    """A train's point: "car 3, wheelset 2 left" in its JSON, its car and wheel read back; a
    car alone's (car 0) keeps the name it had before trains; a store's point of before trains
    (no car field) reads as the car alone's."""
    p = CurvePoint(frequency_hz=2.0, limit_amplitude_m=0.07, mode="jumping", wheel=3, car=3,
                   rocking=False, non_monotonic=False, method="margin",
                   runs=[CurveRun(**RUN, car=3)])
    d = json.loads(json.dumps(p.to_dict()))
    assert d["wheel"] == "car 3, wheelset 2 left" and d["runs"][0]["wheel"] == d["wheel"]
    back = CurvePoint.from_dict(d)
    assert (back.wheel, back.car, back.runs[0].car) == (3, 3, 3)
    assert _point().to_dict()["wheel"] == "wheelset 2 left"
    old = {k: v for k, v in _point().to_dict().items() if k != "car"}
    assert CurvePoint.from_dict(old).car == 0
