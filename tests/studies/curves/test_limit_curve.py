"""Derailment-limit curves: end to end, resume, worker independence, errors."""

import json
import math

import numpy as np
import pytest

from derail.errors import InputError
from derail.studies.curves import curve_file
from derail.studies.curves import limit_curve as lc
from derail.studies.curves.curve_options import CurveOptions
from derail.studies.engine import driver, fields

FREQS = [1.5, 2.0]


def _opts(**kw):
    base = dict(frequencies=FREQS, amp_max_m=0.4, tol_m=0.02, check_monotonic=False)
    base.update(kw)
    return CurveOptions(**base)


def _strip(points):
    """Comparable content of points (wall times differ between runs)."""
    out = []
    for p in points:
        q = {k: v for k, v in p.items() if k != "runs"}
        q["runs"] = [{k: v for k, v in r.items() if k != "wall_s"} for r in p["runs"]]
        out.append(q)
    return json.loads(json.dumps(out, default=float))


@pytest.fixture(scope="module")
def baseline(tmp_path_factory):
    path = tmp_path_factory.mktemp("curve") / "c.h5"
    return lc.limit_curve(_opts(), path, workers=1), path


@pytest.mark.slow
def test_end_to_end_coarse_curve(baseline, tmp_path):
    points, path = baseline
    assert [p["frequency_hz"] for p in points] == FREQS
    for p in points:
        assert 0.0 < p["limit_amplitude_m"] <= 0.4
        assert p["mode"] in ("jumping", "mounting", "overturning")
        # bisection: the limit derails, a run within tol below it does not
        runs = p["runs"]
        safe = [r["amplitude_m"] for r in runs if not r["derailed"]]
        der = [r["amplitude_m"] for r in runs if r["derailed"]]
        assert min(der) == p["limit_amplitude_m"]
        assert p["limit_amplitude_m"] - max(safe + [0.0]) <= 0.02 + 1e-12
    back = curve_file.read_curve(path)["points"]
    assert _strip(back) == _strip(points)
    curve_file.to_csv(points, tmp_path / "c.csv")
    assert (tmp_path / "c.csv").read_text().count("\n") == 1 + len(points)
    import h5py

    with h5py.File(path) as h:
        assert list(h["frequency_hz"][()]) == FREQS
        assert h["limit_amplitude_m"].attrs["units"] == "m"
        assert h["mode"].shape == (2,)


@pytest.mark.slow
def test_resume_equals_uninterrupted(baseline, tmp_path):
    points, _ = baseline
    path = tmp_path / "r.h5"
    # an interrupted first pass: the first point of the chain [1.5, 2.0] is done (a chain's
    # points are computed in order, so an interrupt keeps a prefix of each chain)
    lc.limit_curve(_opts(frequencies=[1.5]), path, workers=1)
    calls = []
    resumed = lc.limit_curve(_opts(), path, workers=1,
                             progress=lambda d, n, note="": calls.append((d, n)))
    assert calls[0] == (1, 2)  # one point was already there
    assert _strip(resumed) == _strip(points)


@pytest.mark.slow
def test_two_workers_and_dask_give_identical_results(baseline, tmp_path):
    points, _ = baseline
    two = lc.limit_curve(_opts(), tmp_path / "two.h5", workers=2)
    assert _strip(two) == _strip(points)
    pytest.importorskip("distributed")
    dask = lc.limit_curve(_opts(), tmp_path / "dask.h5", scheduler="local")
    assert _strip(dask) == _strip(points)


def test_errors():
    with pytest.raises(InputError, match="frequency range is empty"):
        lc.limit_curve(_opts(frequencies=[]))
    with pytest.raises(InputError, match="START:STOP:STEP"):
        fields.parse_frequencies("0.5:3")
    assert fields.parse_frequencies("0.5:1.5:0.5") == [0.5, 1.0, 1.5]
    assert fields.parse_frequencies("2.0:1.0:0.5") == []
    with pytest.raises(InputError, match="does not bracket"):
        lc.limit_curve(_opts(frequencies=[2.0], amp_max_m=0.01, tol_m=0.005), workers=1)
    with pytest.raises(InputError, match="`amp_min_m` < `amp_max_m`"):
        lc.limit_curve(_opts(amp_min_m=0.3, amp_max_m=0.2))


def test_non_monotonic_is_reported():
    """A case that derails only in a band of amplitudes is flagged, not hidden."""
    def fake(f, a):
        d = 0.10 <= a <= 0.2
        return {"frequency_hz": f, "amplitude_m": a, "derailed": d, "status": int(d),
                "mode": "mounting" if d else "", "wheel": 0 if d else -1, "time_s": 1.0,
                "max_q_over_p": 1.0, "max_q_over_p_15ms": 1.0, "max_unloading": 0.5,
                "mode_load": 0.8, "max_lift_m": 0.0, "max_y_wr_m": 0.0, "wall_s": 0.0}

    opts = CurveOptions(frequencies=[1.0], amp_max_m=0.15, tol_m=1e-3).validated()
    opts.amp_max_m = 0.4
    p = lc.solve_point(fake, 1.0, CurveOptions(frequencies=[1.0], amp_min_m=0.0,
                                                  amp_max_m=0.15, tol_m=1e-3))
    assert p["limit_amplitude_m"] == pytest.approx(0.10, abs=1e-3)
    assert not p["non_monotonic"]  # 1.5 x limit > amp_max: not checked
    grid = lc.solve_point(fake, 1.0, CurveOptions(
        frequencies=[1.0], grid_amplitudes=[0.05, 0.15, 0.3]).validated())
    assert grid["limit_amplitude_m"] == 0.15 and grid["non_monotonic"]
    p = lc.solve_point(fake, 1.0, CurveOptions(frequencies=[1.0], amp_max_m=0.2, tol_m=1e-3))
    assert not p["non_monotonic"]
    wide = CurveOptions(frequencies=[1.0], amp_min_m=0.0, amp_max_m=0.19, tol_m=1e-3)
    wide.amp_max_m = 0.19
    p = lc.solve_point(fake, 1.0, wide)
    assert p["limit_amplitude_m"] == pytest.approx(0.10, abs=1e-3)
    assert np.isfinite(p["limit_amplitude_m"])


def _fake(limits):
    """A monotone stand-in for the vehicle: at f, amplitude a derails iff a >= limits[f]."""
    from derail.studies.curves.curve_file import POINT_FROM_RUN

    def evaluate(f, a):
        d = a >= limits[f] - 1e-12
        return {"frequency_hz": f, "amplitude_m": a, "derailed": d, "status": int(d),
                "mode": "mounting" if d else "", "wheel": 2 if d else -1,
                **{k: 0.0 for k in POINT_FROM_RUN if k not in ("mode", "wheel")}}
    return evaluate


def test_bracket_search_lands_on_the_grid_point_whatever_the_seed():
    """On a monotone response the bracket search returns the first derailing grid amplitude,
    from no seed (halving) and from seeds above, below and far off; seeding saves runs."""
    limits = {1.0: 0.1234, 1.25: 0.1302, 1.5: 0.0551}
    opts = CurveOptions(frequencies=list(limits), tol_m=1e-3, search="bracket").validated()
    ev = _fake(limits)
    for f, lim in limits.items():
        expect = math.ceil(lim / 1e-3 - 1e-9) * 1e-3
        counts = []
        for guess in (None, lim, 0.9 * lim, 1.2 * lim, 0.01, 0.9):
            p = lc.solve_point(ev, f, opts, guess=guess)
            assert p["limit_amplitude_m"] == pytest.approx(expect, abs=1e-12), (f, guess)
            amps = sorted(r["amplitude_m"] for r in p["runs"] if not r["derailed"])
            assert expect - max(amps + [0.0]) <= 1e-3 + 1e-12  # a safe run one tol below
            counts.append(len(p["runs"]))
        assert counts[1] < counts[0] and counts[2] < counts[0]
    chain = lc.solve_chain(ev, sorted(limits), opts)
    assert [p["limit_amplitude_m"] for p in chain] == pytest.approx(
        [math.ceil(limits[f] / 1e-3 - 1e-9) * 1e-3 for f in sorted(limits)])


def test_chains_are_fixed_by_the_frequencies():
    f = fields.parse_frequencies("0.5:3.0:0.25")
    assert driver.chains(f, 3) == [f[0:3], f[3:6], f[6:9], f[9:11]]
    assert driver.chains(f[:4], 3) == [[x] for x in f[:4]]  # a small study keeps 4 tasks
    assert driver.chains(list(reversed(f)), 3) == driver.chains(f, 3)


@pytest.mark.slow
def test_a_trains_curve_is_the_same_on_one_thread_and_on_dask(tmp_path):
    """Issue 51: a train's points (two cars, the second in anti-phase) are built on each Dask
    worker from the options alone and come out as on one thread, wheels named by car."""
    opts = _opts(frequencies=FREQS[-1:], train={"cars": 2, "car_phase_deg": [0, 180]})
    one = lc.limit_curve(opts, tmp_path / "one.h5", workers=1)
    assert all(p["car"] in (1, 2) for p in one)
    pytest.importorskip("distributed")
    dask = lc.limit_curve(opts, tmp_path / "dask.h5", scheduler="local")
    assert _strip(dask) == _strip(one)
