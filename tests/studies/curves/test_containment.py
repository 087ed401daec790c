"""The containment study (docs/post-derailment.md): per device a derailment and a containment
limit curve, each a limit curve's file (its search, proof and resume)."""

import pytest

from derail.errors import InputError
from derail.studies.curves.containment import ContainmentOptions, containment
from derail.studies.curves.curve_options import CurveOptions


def test_the_options_name_what_is_wrong():
    with pytest.raises(InputError, match="`devices` must be some of none, guides, guard"):
        ContainmentOptions([1.0], devices=("rails",)).validated()
    with pytest.raises(InputError, match="`containment_offset_m` must be a number of m above 0 "
                                         "and at most 20"):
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


def test_every_curve_of_a_study_on_a_curve_runs_on_it():
    """The study's track (a scenario's curve) is in the scenario of each derailment and
    containment curve, with each device's own; straight track leaves the scenarios as they
    were (the stores made before keep their keys)."""
    curve = {"curve": {"radius": 4000.0, "cant": 0.2, "hand": "right"}}
    opts = ContainmentOptions([1.0], track=curve).validated()
    for device, c in opts.derailment_curves():
        assert c.scenario["track"]["curve"] == curve["curve"]
        assert ("guard" in c.scenario["track"]) == (device == "guard")
    for device in ("none", "guard"):
        track = opts.containment_curve(device, 1.0, 0.1).scenario["track"]
        assert track["curve"] == curve["curve"] and track["containment_offset"] == 0.5
    straight = dict(ContainmentOptions([1.0]).validated().derailment_curves())
    assert straight["none"].scenario == {}
    assert set(straight["guard"].scenario["track"]) == {"guard"}
    with pytest.raises(InputError, match="`track` must be a table of the scenario's"):
        ContainmentOptions([1.0], track={"guard": {}}).validated()


def test_a_study_proves_both_limits_and_resumes(tmp_path):
    """At 2 Hz, to 20 mm: each containment limit is at or above its derailment limit (a run
    must derail before a wheelset can leave), proven like a limit (a run past it at it, one
    within the tolerance below that is not) inside its bracket from the derailment limit, or
    the car is contained up to the bracket's top; the guides contain at least as far as no
    device; the guides' derailment curve is the car's own; each curve resumes from its
    file."""
    import math

    from derail.studies.curves.curve_file import read_curve
    from derail.studies.curves.limit_curve import limit_curve

    opts = ContainmentOptions([2.0], devices=("none", "guides"),
                              curve={"tol_m": 0.02, "check_monotonic": False})
    res = containment(opts, tmp_path, workers=2)
    assert [(r.device, r.frequency_hz) for r in res] == [("none", 2.0), ("guides", 2.0)]
    assert res.derailment["guides"] == res.derailment["none"]
    der = res.derailment["none"][0].limit_amplitude_m
    assert res.runs > 0 and res.read_back == 0
    assert math.isfinite(res[0].containment_m)  # without a device: a limit
    for row in res:
        device, con = row.device, row.containment_m
        assert row.derailment_m == der
        if not math.isfinite(con):
            assert row.contained_to_m == pytest.approx(4 * der)
            assert row.note.startswith("contained up to")
            continue
        assert con >= der - 1e-9 and row.note == ""
        (point,) = read_curve(tmp_path / f"{device}-containment-2Hz.h5")["points"]
        runs = {round(r["amplitude_m"], 6): r["derailed"] for r in point["runs"]}
        assert runs[round(con, 6)] and not runs.get(round(con - 0.02, 6), False)
        again = limit_curve(opts.containment_curve(device, 2.0, der),
                            tmp_path / f"{device}-containment-2Hz.h5", workers=1)
        assert again.runs == 0 and again.read_back == 1
    guides = res[1].containment_m if math.isfinite(res[1].containment_m) else (
        res[1].contained_to_m)
    assert guides >= res[0].containment_m
    again = containment(opts, tmp_path, workers=2)

    def limits(r):
        return [(x.device, x.frequency_hz, x.derailment_m, x.containment_m, x.note) for x in r]

    assert limits(again)[0] == limits(res)[0] and again.runs == 0 and again.read_back == 2
    assert limits(again)[1][4] == limits(res)[1][4]


def test_a_point_contained_up_to_the_top_has_no_limit(tmp_path):
    """With an offset no wheelset reaches (20 m) and a bracket whose top (100 mm) does not
    overturn the car, the point has no containment limit and says how far it was searched."""
    opts = ContainmentOptions([2.0], devices=("none",), containment_offset_m=20.0,
                              curve={"tol_m": 0.02, "check_monotonic": False,
                                     "amp_max_m": 0.1})
    (row,) = containment(opts, tmp_path, workers=1)
    assert row.containment_m != row.containment_m  # NaN
    assert row.contained_to_m == 0.1
    assert row.note == "contained up to 100 mm (the search's top: amp_max_m)"


def test_a_car_that_overturns_is_past_the_containment_limit(tmp_path):
    """The definition (docs/post-derailment.md): a car that overturns is not contained. At
    0.5 Hz the default car's derailment is the body's roll past its CG over the lower rail;
    the run stops there (its last record may come before that step), and the study's run
    must count it as past the containment limit, as ``derail run`` says it is."""
    from derail.studies.engine.runners import WaveRunner

    opts = ContainmentOptions([0.5], devices=("none",))
    co = opts.containment_curve("none", 0.5, 0.37)
    run = WaveRunner(co)(0.5, 0.375)
    assert run.mode == "overturning"
    assert run.derailed


def test_a_folder_is_one_study_that_grows_by_frequencies(tmp_path):
    """The folder's own file (containment.h5) keeps the rows: a rerun reads them back, a
    rerun at another frequency adds its row and answers for both, and another offset is
    another study, refused before any file is written (``fresh`` starts over)."""
    from derail.studies.engine.store import OtherInputs

    curve = {"tol_m": 0.02, "check_monotonic": False}
    containment(ContainmentOptions([2.5], devices=("none",), curve=curve), tmp_path, workers=1)
    res = containment(ContainmentOptions([3.0], devices=("none",), curve=curve), tmp_path,
                      workers=1)
    assert [r.frequency_hz for r in res] == [2.5, 3.0]
    assert [p["frequency_hz"] for p in res.derailment["none"]] == [2.5, 3.0]
    files = sorted(p.name for p in tmp_path.iterdir())
    with pytest.raises(OtherInputs, match="containment_offset_m"):
        containment(ContainmentOptions([2.0], devices=("none",), containment_offset_m=0.3,
                                       curve=curve), tmp_path, workers=1)
    assert sorted(p.name for p in tmp_path.iterdir()) == files
    again = containment(ContainmentOptions([3.0], devices=("none",), containment_offset_m=0.3,
                                           curve=curve), tmp_path, workers=1, fresh=True)
    assert [r.frequency_hz for r in again] == [3.0]
    assert not (tmp_path / "none-containment-2.5Hz.h5").exists()


def test_the_points_run_on_the_studys_engine_not_one_of_their_own(tmp_path, monkeypatch):
    """The derailment curves get the study's workers and scheduler; each containment point's
    curve runs within its task on one thread, with no scheduler (a local Dask cluster per
    point, before), so that --scheduler local starts one cluster for the study."""
    from derail.studies.curves import limit_curve as lc

    calls = []
    real = lc.limit_curve

    def spy(co, out=None, *, workers=None, scheduler=None, **kw):
        calls.append((co.limit, workers, scheduler))
        return real(co, out, workers=workers, scheduler=scheduler, **kw)

    monkeypatch.setattr(lc, "limit_curve", spy)
    opts = ContainmentOptions([2.0, 2.5], devices=("none",),
                              curve={"tol_m": 0.02, "check_monotonic": False})
    res = containment(opts, tmp_path, workers=2)
    assert len(res) == 2
    assert calls[0] == ("derailment", 2, None)
    assert sorted(calls[1:]) == [("containment", 1, None)] * 2
