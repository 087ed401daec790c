"""The uncertainty study's tables and reader (derail.studies.uncertainty.uncertainty_file,
derail.studies.uncertainty.uncertainty_study.read_uncertainty): a row per sample and frequency
with the sample's values, a row per frequency of the band, the parameters by rank; a file that
is missing or of another kind refused naming it."""

import csv
import math

import pytest

from derail.errors import InputError
from derail.studies.engine.points import CurvePoint, SampleCurve
from derail.studies.uncertainty.uncertainty_file import write_tables
from derail.studies.uncertainty.uncertainty_study import read_uncertainty


def _point(f, lim, mode="jumping"):
    return CurvePoint(frequency_hz=f, limit_amplitude_m=lim, mode=mode, wheel=3,
                      rocking=False, non_monotonic=False, method="margin")


def test_the_tables(tmp_path):
    samples = [SampleCurve(sample=k, values={"car_body.mass": 4e4 + k},
                           points=[_point(1.5, 0.1 + 0.01 * k), _point(1.0, math.inf, "")])
               for k in range(2)]
    result = {"samples": samples, "parameters": ["car_body.mass"]}
    band = {"frequency_hz": [1.0, 1.5], "nominal_m": [0.2, 0.1], "p05_m": [0.2, 0.1],
            "p50_m": [0.2, 0.105], "p95_m": [0.2, 0.11], "mode_share": {"jumping": [0, 1.0]},
            "fragility": [{"theta_m": 0.2, "beta": 0.0}, {"theta_m": 0.105, "beta": 0.07}]}
    infl = {1.5: [("car_body.mass", 0.9, 0.01)]}
    paths = write_tables(result, band, infl, tmp_path)
    rows = list(csv.DictReader(paths[0].open()))
    assert [(r["sample"], r["frequency_hz"], r["mode"]) for r in rows] == [
        ("0", "1", "none"), ("0", "1.5", "jumping"), ("1", "1", "none"), ("1", "1.5", "jumping")]
    assert rows[1]["limit_amplitude_m"] == "0.1" and rows[3]["car_body.mass"] == "40001"
    assert rows[0]["limit_amplitude_m"] == "inf"
    b = list(csv.DictReader(paths[1].open()))
    assert [r["frequency_hz"] for r in b] == ["1", "1.5"] and b[1]["share_jumping"] == "1"
    (r,) = list(csv.DictReader(paths[2].open()))
    assert (r["rank"], r["parameter"], r["prcc"]) == ("1", "car_body.mass", "0.9000")


def test_a_missing_file_is_refused_naming_it(tmp_path):
    with pytest.raises(InputError, match="no such uncertainty-study file"):
        read_uncertainty(tmp_path / "none.h5")
