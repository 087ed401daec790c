"""Stored results are checked against their own runs, cache entries against their digest
(issue 40): a point whose mode, wheel or time was edited, with the digest recomputed, is
refused, not shown; a geometry cache entry that was edited is rebuilt, not used."""

import json

import h5py
import numpy as np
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
    from derail.studies import limit_curve as lc

    opts = lc.CurveOptions(frequencies=[3.0], tol_m=0.1, amp_max_m=0.2, check_monotonic=False)
    path = tmp_path_factory.mktemp("c") / "c.h5"
    lc.limit_curve(opts, path, workers=1)
    return opts, path


@pytest.mark.parametrize("field, value", [("mode", "overturning"), ("wheel", "wheelset 1 left"),
                                          ("time_s", 0.123), ("rocking", False)])
def test_an_edited_point_field_is_refused(tmp_path, curve, field, value):
    import shutil

    from derail.studies import limit_curve as lc

    opts, good = curve
    path = tmp_path / "c.h5"
    shutil.copyfile(good, path)
    point = lc.read_curve(path)["points"][0]
    if point[field] == value or (field == "wheel" and point.wheel_name == value):
        value = {"mode": "jumping", "rocking": True}.get(field, value)
    _edit(path, lambda p: p.__setitem__(field, value))
    with pytest.raises(InputError, match=f"stored {field}"):
        lc.limit_curve(opts, path, workers=1)


def test_an_edited_geometry_cache_entry_is_rebuilt(tmp_path, monkeypatch):
    from derail.contact.geometry import TrackSetup, contact_tables

    monkeypatch.setenv("DERAIL_CACHE_DIR", str(tmp_path))
    setup = TrackSetup(wheel="s1002", rail="uic60", step=5e-5)
    good = contact_tables(setup)
    (entry,) = tmp_path.glob("geometry-*.h5")
    with h5py.File(entry, "r+") as h:
        h["flange"]["gamma"][...] = h["flange"]["gamma"][()] * 0.5  # an edited table
    again = contact_tables(setup)
    np.testing.assert_array_equal(again.branches["flange"]["gamma"],
                                  good.branches["flange"]["gamma"])


def test_a_critical_scale_is_judged_by_its_runs():
    from derail.studies.points import ScalePoint, ScaleRun
    from derail.studies.record_limit import RecordOptions, scale_unproven

    o = RecordOptions("kobe-ns", tol=0.02).validated()

    def run(scale, derailed):
        return ScaleRun(scale=scale, polarity=1, derailed=derailed,
                        mode="jumping" if derailed else "", wheel=6 if derailed else -1,
                        rocking=derailed, time_s=8.7 if derailed else float("nan"),
                        max_q_over_p=1.0)

    runs = [run(1.0, False), run(1.02, True), run(2.0, True)]
    good = ScalePoint(polarity=1, critical_scale=1.02, mode="jumping", rocking=True, wheel=6,
                      time_s=8.7, runs=runs)
    assert scale_unproven(good, o) is None
    import dataclasses

    for change, words in (({"wheel": 7}, "stored wheel"), ({"mode": "mounting"}, "stored mode"),
                          ({"time_s": 5.3}, "stored time_s"),
                          ({"critical_scale": 0.9}, "no derailing run"),
                          ({"runs": runs[1:]}, "no safe run within tol")):
        assert words in scale_unproven(dataclasses.replace(good, **change), o), change
