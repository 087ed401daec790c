"""The calibration's files: the targets file's errors name the file and the target; the paper's
targets as the issue states them; the inferred vehicle file loads and says what moved."""

import pytest

from derail.errors import InputError
from derail.studies.calibration.calibration_file import read_targets

from .test_calibrate import STAND_IN


@pytest.mark.parametrize("edit, says", [
    (("kind = \"stand-in\"", "kind = \"guess\"", 1), "kind must be one of"),
    (("intercept = 0.8", "intercept = 0.8\nbias = 1", 1), "unknown keys ['bias']"),
    (("accept = [0.070, 0.090]", "accept = [0.085, 0.090]", 1), "must hold the value"),
    (("sigma = 0.01", "sigma = 0.0", 1), "sigma must be > 0"),
    (('source = "a stand-in: 0.8 + 0.4 u(k_sz)"', "", 1), "needs a source"),
    (("name = \"scale\"", "name = \"limit\"", 1), "names must differ"),
])
def test_bad_targets_are_refused_naming_the_file_and_target(tmp_path, edit, says):
    p = tmp_path / "t.toml"
    p.write_text(STAND_IN.replace(*edit))
    with pytest.raises(InputError, match=None) as err:
        read_targets(p)
    assert says in str(err.value) and str(p) in str(err.value)


def test_the_paper_targets_read_as_the_issue_states_them():
    lim, kobe = read_targets("paper")
    assert (lim.kind, lim.args["frequency_hz"], lim.target.low, lim.target.high) == (
        "limit", 1.5, 0.070, 0.090)
    assert kobe.kind == "record_scale" and kobe.target.one_sided and kobe.target.high == 1.0


def test_the_cases_open_on_named_dimensions_with_units(tmp_path):
    """calibration.h5 /cases is like every other file: a named dimension (no phony_dim_0
    for xarray) and a unit and long name on every variable."""
    import warnings

    import pytest

    from derail.studies.calibration import calibrate as cal

    from .test_calibrate import _co

    xr = pytest.importorskip("xarray")
    path = tmp_path / "calibration.h5"
    cal.calibrate(_co(tmp_path, samples=8, waves=1, wave_size=4), path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # h5netcdf warns when it makes up a dimension
        ds = xr.open_dataset(path, engine="h5netcdf", group="cases")
    assert list(ds.dims) == ["case"]
    for v in ds.variables:
        assert "units" in ds[v].attrs and "long_name" in ds[v].attrs, v
    assert ds["car_body.cg_height"].attrs["units"] == "m"



@pytest.mark.parametrize("old, new, says", [
    ("polarity = -1", "polarity = 2", "polarity must be 1 or -1"),
    ("frequency_hz = 1.5", "", "needs frequency_hz"),
])
def test_answers_that_look_right_are_refused(tmp_path, old, new, says):
    """Issue 49: a record target with polarity 2 doubled the record sideways; value and
    at_most together dropped at_most; a limit target without its frequency was a TypeError."""
    from derail.studies.calibration.calibration_file import find_targets

    text = find_targets("paper").read_text()
    assert old in text
    p = tmp_path / "t.toml"
    p.write_text(text.replace(old, new, 1))
    with pytest.raises(InputError) as err:
        read_targets(p)
    assert says in str(err.value) and str(p) in str(err.value)


def test_a_target_with_both_bounds_is_refused(tmp_path):
    p = tmp_path / "t.toml"
    p.write_text(STAND_IN.replace("accept = [0.070, 0.090]", "accept = [0.070, 0.090]\n"
                                  "at_most = 0.1", 1))
    with pytest.raises(InputError, match=r"not both \(value, accept beside at_most\)"):
        read_targets(p)


@pytest.mark.parametrize("old, new, says", [
    ('"car_body.mass" = 0.005', '"car_body.mas" = 0.005', "slopes on car_body.mas"),
    ('"car_body.mass" = 0.005', '"wheelset.wheel_radius" = 0.005',
     "slopes on wheelset.wheel_radius"),
    ('slopes = { "secondary.vertical_stiffness" = 0.4 }', "slopes = 3", "slopes must be a table"),
    ('slopes = { "secondary.vertical_stiffness" = 0.4 }',
     'slopes = { "secondary.vertical_stiffness" = "x" }', "must be a finite number"),
])
def test_a_stand_in_slope_on_a_value_not_varied_is_refused(tmp_path, old, new, says):
    """Issue 49: a misspelt value was a KeyError, a fixed one (span collapsed) a
    ZeroDivisionError, slopes as a number or text a TypeError."""
    from derail.studies.calibration import calibrate as cal
    from derail.studies.calibration.calibration_runs import CalibrationOptions

    p = tmp_path / "t.toml"
    p.write_text(STAND_IN.replace(old, new, 1))
    with pytest.raises(InputError, match=says) as err:
        cal.calibrate(CalibrationOptions(targets=str(p), samples=4, waves=0), None)
    assert str(p) in str(err.value)


def test_a_target_whose_runs_cannot_be_made_is_named_in_its_file(tmp_path):
    """Issue 49: the error named flags calibrate has not (--tol), showed the quick study's
    tolerance x 5 as if it were the file's, and no targets file."""
    from derail.studies.calibration import calibrate as cal
    from derail.studies.calibration.calibration_file import find_targets
    from derail.studies.calibration.calibration_runs import CalibrationOptions

    p = tmp_path / "t.toml"
    p.write_text(find_targets("paper").read_text().replace("tol_m = 0.001", "tol_m = 1e-9"))
    with pytest.raises(InputError) as err:
        cal.calibrate(CalibrationOptions(targets=str(p), samples=4, waves=0,
                                             tol_scale=5.0), None)
    text = str(err.value)
    assert text.startswith(f"{p}: target limit_1.5hz: tol_m must be at least")
    assert "`" not in text and "the file's x 5" in text
