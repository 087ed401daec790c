"""The uncertainty study (issue 27): ranges in the vehicle file, the Latin hypercube, the band
equal to the nominal curve when every range is collapsed, the same limits on threads and
Dask, resume, the file, the CLI's JSON, and the statistics against independent references."""

import json
import subprocess
import sys

import numpy as np
import pytest

from derail.errors import InputError
from derail.studies.curves.curve_options import CurveOptions
from derail.studies.uncertainty import band
from derail.studies.uncertainty import uncertainty_study as uq
from derail.studies.uncertainty.uncertainty_file import KIND, NOMINAL
from derail.studies.uncertainty.uncertainty_options import UncertaintyOptions

from ...vehicle_files import GOOD, collapsed, vehicle_file  # noqa: F401

#: a small study: two frequencies with short runs, a coarse grid, two samples
FREQS = [2.0, 2.5]


def _uo(vehicle="shinkansen", samples=2, freqs=FREQS, seed=3):
    curve = CurveOptions(frequencies=list(freqs), amp_max_m=0.4, tol_m=0.01,
                         check_monotonic=False, scenario={"vehicle": {"name": str(vehicle)}})
    return UncertaintyOptions(curve, samples=samples, seed=seed)


def _limits(res):
    return [[(p.frequency_hz, p.limit_amplitude_m, p.mode) for p in s.points]
            for s in res["samples"]]


# ------------------------------------------------------------------------ the study
@pytest.mark.slow
def test_band_equals_the_nominal_curve_with_every_rangecollapsed(tmp_path):
    p = vehicle_file(tmp_path, collapsed(GOOD))
    res = uq.uncertainty(_uo(p), tmp_path / "u.h5", workers=2)
    b = band.band(res)
    assert b["samples"] == 2
    for key in ("p05_m", "p50_m", "p95_m"):
        assert b[key] == b["nominal_m"]
    nominal = [(q.frequency_hz, q.limit_amplitude_m, q.mode) for q in res["nominal"]]
    assert all(s == nominal for s in _limits(res))
    assert all(f["beta"] == 0.0 for f in b["fragility"])


@pytest.fixture(scope="module")
def threads(tmp_path_factory):
    d = tmp_path_factory.mktemp("uq")
    return uq.uncertainty(_uo(), d / "uncertainty.h5", workers=2), d / "uncertainty.h5"


@pytest.mark.slow
def test_threads_and_dask_give_the_same_samples_and_limits(threads, tmp_path):
    pytest.importorskip("distributed")
    res, _ = threads
    dask = uq.uncertainty(_uo(), tmp_path / "d.h5", scheduler="local")
    assert [s.values for s in dask["samples"]] == [s.values for s in res["samples"]]
    assert _limits(dask) == _limits(res)
    assert res["samples"][0].values != res["samples"][1].values


@pytest.mark.slow
def test_an_interrupted_study_resumes_to_the_uninterrupted_result(threads, tmp_path):
    res, _ = threads
    path = tmp_path / "r.h5"

    def stop_after_first_sample(done, total, note):
        if "sample 1 done" in note:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        uq.uncertainty(_uo(), path, workers=1, progress=stop_after_first_sample)
    from derail.studies.engine.store import read

    stored = read(path, KIND)["points"]
    assert sorted(s["sample"] for s in stored) == [NOMINAL, 0]  # finished ones only
    notes = []
    again = uq.uncertainty(_uo(), path, workers=1,
                           progress=lambda d, n, note: notes.append(note))
    assert any("1 of 2 samples read back" in n for n in notes)
    assert _limits(again) == _limits(res)
    with pytest.raises(InputError, match="other inputs"):
        uq.uncertainty(_uo(seed=4), path, workers=1)


@pytest.mark.slow
def test_the_file_opens_in_xarray_with_units_on_every_variable(threads):
    xr = pytest.importorskip("xarray")
    pytest.importorskip("h5netcdf")
    res, path = threads
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        assert ds["limit_amplitude_m"].dims == ("sample", "frequency_hz")
        assert list(ds["frequency_hz"].values) == FREQS
        assert ds["mode"].attrs["flag_meanings"].split()[1:4] == ["jumping", "mounting",
                                                                 "overturning"]
        for name, v in ds.variables.items():
            assert "units" in v.attrs, name
        np.testing.assert_array_equal(ds["limit_amplitude_m"].values,
                                      band.limits(res["samples"], FREQS))
    with xr.open_dataset(path, engine="h5netcdf", group="parameters") as ps:
        assert ps["car_body.cg_height"].attrs["units"] == "m"
        assert ps["car_body.cg_height"].dims == ("sample",)
        assert len(ps.data_vars) == len(res["parameters"])


@pytest.mark.slow
def test_quick_json_prints_an_ordered_band_and_shares_that_sum_to_one(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "derail.cli", "uncertainty", "--quick", "--json",
                           "-o", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    d = json.loads(proc.stdout)
    assert set(d) == {"frequency_hz", "nominal_m", "p05_m", "p50_m", "p95_m", "mode_share",
                      "samples"}
    assert d["frequency_hz"] == [1.0, 1.5, 2.5] and d["samples"] >= 4
    for j in range(3):
        assert d["p05_m"][j] <= d["p50_m"][j] <= d["p95_m"][j]
        assert sum(s[j] for s in d["mode_share"].values()) == pytest.approx(1.0)
    assert {"jumping", "mounting", "overturning"} <= set(d["mode_share"])
    for f in ("uncertainty_band.png", "uncertainty_fragility.png", "uncertainty_samples.csv"):
        assert (tmp_path / f).stat().st_size > 0


@pytest.mark.slow
def test_the_paper_report_reads_the_band_and_pairs_the_3dof_samples(threads, tmp_path):
    from derail.report.paper_studies import band_study

    res, path = threads
    missing = band_study(tmp_path, False, tmp_path / "none", tmp_path / "none3")
    assert [r.verdict for r in missing.rows] == ["no value"]
    three = _uo()
    three.curve.model, three.curve.qp_limit = "3dof", 2.0
    d3 = tmp_path / "three"
    d3.mkdir()
    other = uq.uncertainty(three, d3 / "uncertainty.h5", workers=2)
    st = band_study(tmp_path, False, path.parent, d3)
    row = st.rows[-1]
    assert row.quantity.startswith("39DOF limit above the 3DOF")
    pairs = [all(p.limit_amplitude_m > q.limit_amplitude_m for p, q in
                 zip(a.points, b.points, strict=True))
             for a, b in zip(res["samples"], other["samples"], strict=True)]
    assert row.ours == pytest.approx(100.0 * sum(pairs) / len(pairs))
    assert (tmp_path / "fig14_band.png").stat().st_size > 0
