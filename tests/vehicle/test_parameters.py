"""The vehicle file: every value of the default car has a range with its source; bad
ranges are refused naming the file and field."""

import re

import pytest

from derail.errors import InputError
from derail.vehicle.parameters import load_vehicle

from ..vehicle_files import GOOD, collapsed, vehicle_file  # noqa: F401

RANGE = "range = [60000.0, 107000.0]"  # the car body's roll inertia
SOURCE = 'range_source = "radius of gyration'


# ------------------------------------------------------------------------ the vehicle file
def test_every_value_of_the_default_car_has_a_span_or_a_reason_to_be_exact():
    """Issue 38: every value carries a range with its source; an exact value (a collapsed
    range) only for geometry of the standard, its source saying why."""
    veh = load_vehicle()
    assert set(veh.ranges) == set(veh.values)
    for k, (lo, hi) in veh.ranges.items():
        assert lo <= veh[k] <= hi
        assert len(veh.range_sources[k]) > 10
        if lo == hi:
            assert veh.range_sources[k].startswith("exact:"), k
    exact = {k for k, (lo, hi) in veh.ranges.items() if lo == hi}
    assert exact == {"truck.half_wheelbase", "truck.half_centre_distance",
                     "wheelset.wheel_radius"}
    data = [k for k, s in veh.sources.items() if s.startswith("Series 300 data")]
    assert data and all(veh.ranges[k][0] < veh[k] < veh.ranges[k][1] for k in data)


def test_a_value_outside_its_span_is_taken_with_one_warning(tmp_path):
    """The span is the value's uncertainty, not a limit (README): a copied file whose CG is
    2.0 m, past its span, loads with a warning naming the value, the span and the file; an
    override past it likewise."""
    from derail.errors import PlausibilityWarning

    p = vehicle_file(tmp_path, GOOD.replace(RANGE, "range = [85000.0, 107000.0]", 1))
    with pytest.warns(PlausibilityWarning, match=r"roll_inertia = 80000 is outside its span "
                                                 r"\[85000, 107000\]") as rec:
        veh = load_vehicle(p)
    assert veh["car_body.roll_inertia"] == 8.0e4 and str(p) in str(rec[0].message)
    with pytest.warns(PlausibilityWarning, match="cg_height = 2 is outside its span"):
        assert load_vehicle("shinkansen", {"car_body.cg_height": 2.0})["car_body.cg_height"] == 2


@pytest.mark.parametrize("old, new, message", [
    (RANGE, "range = [107000.0, 85000.0]", "with low <= high"),
    (RANGE, "range = [-1.0, 107000.0]", "roll_inertia.range: value must be > 0"),
    (RANGE, "range = [60000.0]", r"range must be \[low, high\]"),
    (RANGE, 'range = ["low", 107000.0]', "must be a finite number"),
    (SOURCE, 'range_note = "radius of gyration', "unknown keys"),
    (SOURCE, 'range_source = " ", range_note = "radius', "unknown keys"),
    ("range = [0.045, 0.06]", "range = [0.035, 0.06]", "allow lateral_stopper.stiff_gap"),
])
def test_bad_ranges_are_refused_naming_the_file_and_field(tmp_path, old, new, message):
    assert old in GOOD
    p = vehicle_file(tmp_path, GOOD.replace(old, new, 1))
    with pytest.raises(InputError, match=message) as exc:
        load_vehicle(p)
    assert str(p) in str(exc.value)


def test_a_range_without_its_source_is_refused(tmp_path):
    text = re.sub(r', range_source = "radius[^"]*"', "", GOOD, count=1)
    with pytest.raises(InputError, match="car_body.roll_inertia: a range needs a range_source"):
        load_vehicle(vehicle_file(tmp_path, text))


def test_the_paper_fit_car_is_labelled_inferred_within_the_spans():
    """data/vehicles/shinkansen_paper.toml (issue 38): a separate file, labelled inferred,
    every moved value saying so beside its original source, inside the default car's span."""
    from derail.vehicle.parameters import VEHICLE_DIR

    fit, veh = load_vehicle("shinkansen_paper"), load_vehicle()
    assert fit.name == "shinkansen_paper"
    assert (VEHICLE_DIR / "shinkansen_paper.toml").read_text().startswith("# INFERRED car")
    moved = [k for k in veh.values if fit[k] != veh[k]]
    assert len(moved) == 40
    for k in moved:
        lo, hi = veh.ranges[k]
        assert lo <= fit[k] <= hi and fit.ranges[k] == (lo, hi)
        assert fit.sources[k].startswith("inferred by `derail calibrate` from "
                                         "data/calibration/paper.toml: was ")
        assert fit.sources[k].endswith(f"({veh.sources[k]})")
