"""The uncertainty study's options refuse what the study cannot run, naming the field and
what it expects, before any sample is drawn."""

import pytest

from derail.errors import InputError
from derail.studies.curves.curve_options import CurveOptions
from derail.studies.uncertainty.uncertainty_options import UncertaintyOptions, vehicle_of


def _curve(**kw):
    return CurveOptions(frequencies=[1.5], **kw)


@pytest.mark.parametrize("field, value, words", [
    ("samples", 0, "`samples` must be a whole number >= 1, got 0"),
    ("samples", 2.5, "`samples` must be a whole number >= 1, got 2.5"),
    ("samples", True, "`samples` must be a whole number >= 1, got True"),
    ("seed", -1, "`seed` must be a whole number >= 0, got -1"),
    ("samples", 100001, "at most 100000"),
])
def test_counts_are_whole_numbers_in_range(field, value, words):
    with pytest.raises(InputError, match=words.replace("(", r"\(").replace(")", r"\)")):
        UncertaintyOptions(_curve(), **{field: value}).validated()


def test_the_curve_must_be_a_searched_curve_of_a_car_with_spans(tmp_path):
    with pytest.raises(InputError, match="`curve` must be a CurveOptions, got dict"):
        UncertaintyOptions({"frequencies": [1.5]}).validated()
    with pytest.raises(InputError, match="takes no grid"):
        UncertaintyOptions(_curve(grid_amplitudes=[0.1, 0.2])).validated()
    car = tmp_path / "fixed.toml"
    from derail.vehicle.parameters import VEHICLE_DIR

    text = (VEHICLE_DIR / "shinkansen.toml").read_text()
    import re

    car.write_text(re.sub(r", range = \[[^\]]*\], range_source = \"[^\"]*\"", "", text))
    with pytest.raises(InputError, match="the vehicle has no ranged value"):
        UncertaintyOptions(_curve(scenario={"vehicle": {"file": str(car)}})).validated()


def test_the_vehicle_is_the_curves_own():
    """The curve's vehicle, with the curve's overrides applied."""
    veh = vehicle_of(_curve(scenario={"vehicle": {"name": "shinkansen", "overrides": {
        "car_body.cg_height": 1.7}}}).validated())
    assert veh["car_body.cg_height"] == 1.7
    assert vehicle_of(_curve().validated())["car_body.cg_height"] == 1.6
