"""The containment study (docs/post-derailment.md): per device a derailment and a containment
limit curve, each a limit curve's file (its search, proof and resume)."""

import pytest

from derail.errors import InputError
from derail.studies.containment import ContainmentOptions, containment
from derail.studies.options import CurveOptions


def test_the_options_name_what_is_wrong():
    with pytest.raises(InputError, match="`devices` must be some of none, guides, guard"):
        ContainmentOptions([1.0], devices=("rails",)).validated()
    with pytest.raises(InputError, match="`containment_offset_m` must be a number above 0"):
        ContainmentOptions([1.0], containment_offset_m=0.0).validated()
    with pytest.raises(InputError, match="`curve` may not set 'guard'"):
        ContainmentOptions([1.0], curve={"guard": True}).validated()
    with pytest.raises(InputError, match="needs `model` 39dof, a scenario with"):
        CurveOptions(frequencies=[1.0], limit="containment", search="bracket",
                     scan_step_m=0.0).validated()
    with pytest.raises(InputError, match="got 39dof, 1.0 s, 0.5 m, margin"):
        CurveOptions(frequencies=[1.0], limit="containment", scenario={
            "solver": {"after_derailment": 1.0},
            "track": {"containment_offset": 0.5}}).validated()


def test_a_study_proves_both_limits_and_resumes(tmp_path):
    """At 2 Hz, to 20 mm: each containment limit is at or above its derailment limit (a run
    must derail before a wheelset can leave), proven like a limit (a run past it at it, one
    within the tolerance below that is not); the guides' derailment curve is the car's own;
    the same call again reads every curve back and runs nothing."""
    opts = ContainmentOptions([2.0], devices=("none", "guides"),
                              curve={"tol_m": 0.02, "check_monotonic": False})
    res = containment(opts, tmp_path, workers=2)
    assert set(res) == {(d, k) for d in ("none", "guides") for k in ("derailment",
                                                                      "containment")}
    assert res[("guides", "derailment")] is res[("none", "derailment")]
    for device in ("none", "guides"):
        der = res[(device, "derailment")][0].limit_amplitude_m
        point = res[(device, "containment")][0]
        con = point.limit_amplitude_m
        assert con >= der - 1e-9
        runs = {round(r["amplitude_m"], 6): r["derailed"] for r in point.runs}
        assert runs[round(con, 6)] and not runs.get(round(con - 0.02, 6), False)
    assert (res[("guides", "containment")][0].limit_amplitude_m
            >= res[("none", "containment")][0].limit_amplitude_m)
    again = containment(opts, tmp_path, workers=2)
    assert all(c.runs == 0 and c.read_back == 1 for c in again.values())
    assert (tmp_path / "guides-containment.h5").exists()
