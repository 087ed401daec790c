"""The studies' runners (derail.studies.engine.runners): a wave run's record with its margins, a run
never started once the study stops, and a record's scale and polarity applied to its
track-motion table only."""

import math
import threading

import numpy as np
import pytest

from derail.run.simulate import RunInterrupted
from derail.studies.curves.curve_options import CurveOptions
from derail.studies.engine.runners import WaveRunner


@pytest.fixture(scope="module")
def runner():
    return WaveRunner(CurveOptions(frequencies=[3.0], amp_max_m=0.2, tol_m=0.01).validated())


def test_the_track_at_rest_is_safe_with_its_margins_below_one(runner):
    r = runner(3.0, 0.0)
    assert not r.derailed and r.status == 0 and r.mode == "" and r.wheel == -1
    assert 0.0 <= r.margin_climb < 1.0 and 0.0 <= r.margin_roll < 1.0
    assert math.isnan(r.time_s) and r.amplitude_m == 0.0 and r.frequency_hz == 3.0


def test_no_run_starts_once_the_study_stops():
    stop = threading.Event()
    ev = WaveRunner(CurveOptions(frequencies=[3.0]).validated(), stop=stop)
    stop.set()
    with pytest.raises(RunInterrupted):
        ev(3.0, 0.01)


def test_a_record_run_scales_only_its_track_motion(monkeypatch):
    from derail.kernels import layout as L
    from derail.studies.engine import runners
    from derail.studies.records.record_options import RecordOptions

    rr = runners.RecordRunner(RecordOptions("kobe-ns", duration_s=1.0).validated())
    seen = {}

    def fake(scenario, *, model, duration_s, stop):
        seen["ttab"] = model.ttab
        raise RunInterrupted("enough")

    monkeypatch.setattr("derail.run.simulate.simulate", fake)
    with pytest.raises(RunInterrupted):
        rr.result(2.0, -1)
    np.testing.assert_allclose(seen["ttab"][L.TT_LAT], -2.0 * rr.model.ttab[L.TT_LAT])
    np.testing.assert_allclose(seen["ttab"][L.TT_VER], 2.0 * rr.model.ttab[L.TT_VER])
    assert rr.duration == 1.0


def test_a_train_of_one_car_runs_the_cars_record():
    """A curve's run with a train of one car (``train.cars`` 1) is the car's run: the same
    outcome, indices and margins; its wheel is named with its car (car 1)."""
    car = WaveRunner(CurveOptions(frequencies=[1.5]).validated())(1.5, 0.13)
    one = WaveRunner(CurveOptions(frequencies=[1.5], train={"cars": 1}).validated())(1.5, 0.13)
    assert car.derailed and car.car == 0 and one.car == 1
    assert one.wheel_name == f"car 1, {car.wheel_name}" == "car 1, wheelset 4 right"
    for name in car.field_names():
        if name not in ("car", "wall_s"):
            assert one[name] == car[name], name


def test_each_cars_phase_is_a_delay_of_the_runs_frequency(monkeypatch):
    """RTRI's anti-phase middle car: 180 deg is 1/3 s at 1.5 Hz and 0.5 s at 1.0 Hz, on every
    wheelset of car 2 alone; the train is built once for every frequency."""
    from derail.kernels import layout as L

    ev = WaveRunner(CurveOptions(frequencies=[1.0, 1.5],
                                 train={"cars": 3, "car_phase_deg": [0, 180, 0]}).validated())
    seen = []

    def fake(scenario, *, model, duration_s, stop):
        seen.append(model.args[0][:, L.P_DELAY0:L.P_DELAY0 + L.N_WHEELSET].copy())
        raise RunInterrupted("enough")

    monkeypatch.setattr("derail.run.trainset.simulate_train", fake)
    for f in (1.5, 1.0):
        with pytest.raises(RunInterrupted):
            ev(f, 0.1)
    np.testing.assert_allclose(seen[0], [[0.0] * 4, [1.0 / 3.0] * 4, [0.0] * 4])
    np.testing.assert_allclose(seen[1], [[0.0] * 4, [0.5] * 4, [0.0] * 4])


def test_a_record_run_of_a_train_scales_every_cars_track_motion(monkeypatch):
    from derail.kernels import layout as L
    from derail.studies.engine import runners
    from derail.studies.records.record_options import RecordOptions

    rr = runners.RecordRunner(RecordOptions("kobe-ns", duration_s=1.0,
                                            train={"cars": 2}).validated())
    seen = {}

    def fake(scenario, *, model, duration_s, stop):
        seen["model"] = model
        raise RunInterrupted("enough")

    monkeypatch.setattr("derail.run.trainset.simulate_train", fake)
    with pytest.raises(RunInterrupted):
        rr(2.0, -1)
    tm = seen["model"]
    np.testing.assert_allclose(tm.args[4][L.TT_LAT], -2.0 * rr.train.args[4][L.TT_LAT])
    assert all(m.ttab is tm.args[4] for m in tm.cars) and len(tm.cars) == 2


def test_a_record_has_no_phase_and_a_plane_model_no_train():
    from derail.errors import InputError
    from derail.studies.records.record_options import RecordOptions

    with pytest.raises(InputError, match="a record has no phase"):
        RecordOptions("kobe-ns", train={"car_phase_deg": [0, 180, 0]}).validated()
    with pytest.raises(InputError, match="a train runs the 39dof model"):
        CurveOptions(frequencies=[1.0], model="9dof", train={"cars": 3}).validated()
