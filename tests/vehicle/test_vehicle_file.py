"""The vehicle file written (the calibration's inferred cars): read back by load_vehicle with
the values that moved and their sources, every other value as it was, written whole or not
at all, each value in its own TOML type."""

import math

import pytest

from derail.errors import InputError, OutputError
from derail.vehicle.parameters import load_vehicle
from derail.vehicle.vehicle_file import toml_value, write_vehicle

K, M = "primary.vertical_stiffness", "car_body.mass"


def test_the_inferred_vehicle_file_loads_and_says_what_moved(tmp_path):
    veh = load_vehicle()
    vals = {k: veh[k] for k in veh.ranges}
    vals[K] = 1.5e6
    p = write_vehicle("shinkansen", vals, tmp_path / "fit.toml", "shinkansen_fit", "test fit",
                      "paper.toml")
    fit = load_vehicle(p)
    assert fit.name == "shinkansen_fit" and fit[K] == 1.5e6
    assert fit.sources[K].startswith("inferred by `derail calibrate` from paper.toml: was "
                                     "1.18e+06")
    assert "INFERRED car: test fit" in p.read_text()
    assert "Series 300 data" in fit.sources[K] and fit.ranges[K] == veh.ranges[K]
    assert all(fit[k] == veh[k] for k in veh.values if k != K)
    assert fit.sources[M] == veh.sources[M]


def test_each_value_keeps_its_type():
    """Text, bools, ints and floats as TOML has them (every value went through float():
    true became 1.0), the float exact; a NaN or a table is no value of the format."""
    import tomllib

    for v in ("a \"quoted\" name", True, False, 3, 0.1 + 0.2, 1e-300, [1, 2.5, "x"]):
        assert tomllib.loads(f"v = {toml_value(v)}")["v"] == v
    for bad in (math.nan, math.inf, {"a": 1}, None):
        with pytest.raises(InputError, match="a vehicle file holds text, numbers"):
            toml_value(bad)


def test_a_failed_write_leaves_the_old_file(tmp_path, monkeypatch):
    """Written through the package's one atomic writer: a write that fails leaves the file
    there was, whole, and no temporary file."""
    import os

    veh = load_vehicle()
    path = tmp_path / "fit.toml"
    path.write_text("# the old file\n")
    real = os.replace

    def full_disk(*a, **k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", full_disk)
    with pytest.raises((OutputError, OSError)):
        write_vehicle("shinkansen", {K: 1.5e6} | {k: veh[k] for k in veh.ranges if k != K},
                      path, "x", "a test")
    monkeypatch.setattr(os, "replace", real)
    assert path.read_text() == "# the old file\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fit.toml"]
