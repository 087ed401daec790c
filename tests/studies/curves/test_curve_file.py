"""The limit-curve file: a stored point whose field was edited (its digest recomputed) is
refused, not shown; a curve read back is its points sorted with their options."""

import json

import h5py
import pytest

from derail.errors import InputError
from derail.provenance import digest


def _edit(path, edit):
    with h5py.File(path, "r+") as h:
        pts = json.loads(h.attrs["points"])
        edit(pts[0])
        text = json.dumps(pts)
        h.attrs["points"] = text
        h.attrs["points_digest"] = digest(text)  # the edit made to look genuine


@pytest.fixture(scope="module")
def curve(tmp_path_factory):
    from derail.studies.curves import limit_curve as lc
    from derail.studies.curves.curve_options import CurveOptions

    opts = CurveOptions(frequencies=[3.0], tol_m=0.1, amp_max_m=0.2, check_monotonic=False)
    path = tmp_path_factory.mktemp("c") / "c.h5"
    lc.limit_curve(opts, path, workers=1)
    return opts, path


@pytest.mark.parametrize("field, value", [("mode", "overturning"), ("wheel", "wheelset 1 left"),
                                          ("time_s", 0.123), ("rocking", False)])
def test_an_edited_point_field_is_refused(tmp_path, curve, field, value):
    import shutil

    from derail.studies.curves import curve_file
    from derail.studies.curves import limit_curve as lc

    opts, good = curve
    path = tmp_path / "c.h5"
    shutil.copyfile(good, path)
    point = curve_file.read_curve(path)["points"][0]
    if point[field] == value or (field == "wheel" and point.wheel_name == value):
        value = {"mode": "jumping", "rocking": True}.get(field, value)
    _edit(path, lambda p: p.__setitem__(field, value))
    with pytest.raises(InputError, match=f"stored {field}"):
        lc.limit_curve(opts, path, workers=1)
