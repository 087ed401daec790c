"""The calibration (issue 38) on a cheap stand-in with a known answer: the region it keeps
holds the true one, no car is accepted outside it, the further wave refocuses; resume,
refusal of other inputs, the same cases on threads and Dask."""

import math

import numpy as np
import pytest

from derail.errors import InputError
from derail.studies.calibration import calibrate as cal
from derail.studies.calibration.calibration_file import CAL_DIR
from derail.studies.calibration.calibration_runs import CalibrationOptions
from derail.studies.uncertainty.sampling import free, hypercube, to_unit
from derail.vehicle.parameters import load_vehicle

#: a monotone synthetic limit and critical scale over the unit coordinates u of three values
#: (the bundled method check, data/calibration/stand_in.toml)
STAND_IN = (CAL_DIR / "stand_in.toml").read_text()
K, M, S = "primary.vertical_stiffness", "car_body.mass", "secondary.vertical_stiffness"


def _truth(u):
    """The stand-in's answer on unit coordinates {name: u}: both targets met."""
    lim = 0.040 + 0.040 * u[K] + 0.005 * u[M]
    return (0.070 <= lim <= 0.090) and 0.8 + 0.4 * u[S] <= 1.0


def _co(tmp_path, **kw):
    p = tmp_path / "standin.toml"
    p.write_text(STAND_IN)
    return CalibrationOptions(targets=str(p), **{"samples": 16, "waves": 1,
                                                     "wave_size": 8, "pool": 3000, **kw})


def _unit(veh, names, values):
    return dict(zip(names, to_unit(veh, names, values), strict=True))


def test_stand_in_finds_the_true_region_and_accepts_only_inside(tmp_path):
    co = _co(tmp_path)
    res = cal.calibrate(co, tmp_path / "c.h5", workers=2)
    veh = load_vehicle()
    names = free(veh)
    assert len(res.cases) == 1 + 16 + 8 and len(res.parameters) == len(names) == 40
    truth = {c.key: _truth(_unit(veh, names, c.values)) for c in res.cases}
    assert {c.key for c in res.accepted} == {k for k, ok in truth.items() if ok}
    assert res.accepted, "some car of the design meets both targets"
    # the region kept: every pool point well inside the truth, none well outside
    pool = hypercube(len(names), co.pool, co.seed + 1)
    kept = {tuple(r) for r in res.region}
    j = {k: names.index(k) for k in (K, M, S)}
    lim = 0.040 + 0.040 * pool[:, j[K]] + 0.005 * pool[:, j[M]]
    inner = (lim >= 0.072) & (pool[:, j[S]] <= 0.48)
    outer = (lim < 0.064) | (pool[:, j[S]] > 0.65)
    assert all(tuple(r) in kept for r in pool[inner])
    assert not any(tuple(r) in kept for r in pool[outer])
    # the further wave lies in the region: most of its cars meet the targets
    wave1 = [truth[c.key] for c in res.cases if c.wave == 1]
    assert len(wave1) == 8 and sum(wave1) > 4
    u0 = to_unit(veh, names, res.nominal.values)
    dist = {c.key: float(np.linalg.norm(to_unit(veh, names, c.values) - u0))
            for c in res.accepted}
    assert res.nearest.key == min(dist, key=dist.get)
    assert math.isclose(res.distance, dist[res.nearest.key])
    lo, hi = res.nroy_extent[K]
    assert lo > veh.ranges[K][0] and veh.ranges[K][0] + 0.6 * 1.4e6 < lo < 0.7e6 + 0.68 * 1.4e6


def test_a_rerun_resumes_and_other_inputs_are_refused(tmp_path):
    co = _co(tmp_path, samples=8, waves=1, wave_size=4)
    first = cal.calibrate(co, tmp_path / "c.h5")
    again = cal.calibrate(_co(tmp_path, samples=8, waves=1, wave_size=4), tmp_path / "c.h5")
    assert again.read_back == len(first.cases) == 13
    assert [c.to_dict() for c in again.cases] == [c.to_dict() for c in first.cases]
    with pytest.raises(InputError, match="seed"):
        cal.calibrate(_co(tmp_path, samples=8, waves=1, wave_size=4, seed=2),
                      tmp_path / "c.h5")


@pytest.mark.slow
def test_threads_and_a_local_dask_cluster_give_the_same_cases(tmp_path):
    co = _co(tmp_path, samples=8, waves=1, wave_size=4)
    threads = cal.calibrate(co, tmp_path / "t.h5", workers=2)
    dask = cal.calibrate(_co(tmp_path, samples=8, waves=1, wave_size=4), tmp_path / "d.h5",
                         scheduler="local")
    assert [c.to_dict() for c in dask.cases] == [c.to_dict() for c in threads.cases]
    assert [c.key for c in dask.accepted] == [c.key for c in threads.accepted]


def test_a_car_whose_runs_diverge_is_an_outcome_not_the_end(tmp_path, monkeypatch):
    """Issue 49: one diverging car (a span up to 1e13 N/m) stopped the whole study on it.
    Now such a car is kept with its values and no output, meets no target, is left out of
    the emulators, and the study goes on; the nominal car diverging is said as such."""
    from derail.studies.calibration import calibration_runs as runs
    from derail.studies.engine.runners import DivergedRun

    evaluate = runs._evaluate

    def stiff_cars_diverge(spec, co, values, guess, stop, on_run):
        if values[K] > 1.8e6:  # the stiff end of the primary's span
            raise DivergedRun("the run at 1.5 Hz, 100 mm diverged (status 2)")
        return evaluate(spec, co, values, guess, stop, on_run)

    monkeypatch.setattr(runs, "_evaluate", stiff_cars_diverge)
    res = cal.calibrate(_co(tmp_path), tmp_path / "c.h5")
    assert res.diverged and all(c.values[K] > 1.8e6 for c in res.diverged)
    assert not set(c.key for c in res.diverged) & set(c.key for c in res.accepted)
    again = cal.calibrate(_co(tmp_path), tmp_path / "c.h5")  # read back, proofs and all
    assert again.read_back == len(res.cases) and len(again.diverged) == len(res.diverged)
    monkeypatch.setattr(runs, "_evaluate", lambda *a: (_ for _ in ()).throw(
        DivergedRun("the run diverged")))
    with pytest.raises(InputError, match="the nominal car's runs diverged"):
        cal.calibrate(_co(tmp_path), None)
