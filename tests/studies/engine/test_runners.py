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
