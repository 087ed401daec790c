"""The limit-curve command: JSON, errors, the compared curves' labels."""

import json

from typer.testing import CliRunner

from derail.cli import app

runner = CliRunner()


def test_limit_curve_cli_json_and_errors(tmp_path):
    out = tmp_path / "lc"
    res = runner.invoke(app, ["limit-curve", "--model", "3dof", "--frequencies", "1.0,2.0",
                              "--tol", "0.01", "--out", str(out), "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert set(doc) == {"frequency_hz", "limit_amplitude_m", "mode", "rocking", "wheel"}
    assert all(isinstance(r, bool) for r in doc["rocking"])
    assert doc["frequency_hz"] == [1.0, 2.0] and all(a > 0 for a in doc["limit_amplitude_m"])
    for name in ("limit_curve.h5", "limit_curve.csv", "limit_curve.png"):
        assert (out / name).exists()
    for args, words in ((["--frequencies", "3.0:1.0:0.5"], "frequency range is empty"),
                        (["--model", "5dof"], "model must be one of"),
                        (["--amp-max", "0.001", "--model", "3dof", "--frequencies", "2.0"],
                         "does not bracket")):
        res = runner.invoke(app, ["limit-curve", *args, "--out", str(tmp_path / "e")])
        assert res.exit_code == 2, res.output
        last = res.stderr.strip().splitlines()[-1]  # after the progress bar, if it started
        assert last.startswith("error:") and words in last


def test_compared_curves_of_other_criteria_keep_their_own_labels(tmp_path):
    """Two 3DOF curves, Nadal's default and the paper's Q/P > 2, are two curves in a
    --compare figure (one label each), and two files of the same options are told apart by
    their folder instead of one replacing the other."""
    from derail.cli.util import _curve_label

    nadal = _curve_label({"model": "3dof"})
    paper = _curve_label({"model": "3dof", "qp_limit": 2.0})
    assert nadal != paper and "Q/P > 2" in paper and "Nadal" in nadal
    assert _curve_label({"model": "39dof"}) == "39dof"
    from derail.cli.limit_curve import _compared
    from derail.studies.curves.curve_file import open_store
    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.engine.points import CurvePoint

    files = []
    for name in ("a", "b"):
        opts = CurveOptions(frequencies=[1.0]).validated()
        path = tmp_path / name / "limit_curve.h5"
        path.parent.mkdir()
        st = open_store(path, opts)
        st.points = {1.0: CurvePoint(frequency_hz=1.0, limit_amplitude_m=0.1, mode="jumping",
                                     wheel=0, rocking=False, non_monotonic=False,
                                     method="margin")}
        st.write()
        files.append(path)
    assert list(_compared(files)) == ["39dof", "39dof (b)"]


def test_quick_beside_the_flags_it_sets_is_refused(tmp_path):
    """Issue 49: --quick silently replaced --frequencies a --tol 0."""
    from typer.testing import CliRunner

    from derail.cli import app

    for cmd in ("limit-curve", "containment", "uncertainty"):
        res = CliRunner().invoke(app, [cmd, "--quick", "--frequencies", "a", "--tol", "0",
                                       "-o", str(tmp_path / cmd)])
        assert res.exit_code == 2 and "--quick sets --frequencies, --tol itself" in res.stderr
        assert not (tmp_path / cmd).exists()


def test_device_values_past_physics_are_refused_and_far_ones_said():
    """Issue 49: an infinite guard stiffness was taken (the run diverged); a bed's or guide's
    friction of 100 passed without the warning track.friction gets."""
    import pytest

    from derail.errors import InputError, PlausibilityWarning
    from derail.run.scenario import load_scenario
    from derail.track.off_rail import Bed, Guides
    from derail.track.rail import Guard

    with pytest.raises(InputError, match="guard stiffness must be a finite number"):
        Guard(enabled=True, stiffness=float("inf"))
    with pytest.warns(PlausibilityWarning, match="track.bed.friction = 100"):
        Bed(friction=100.0)
    with pytest.warns(PlausibilityWarning, match="guides.friction = 5"):
        Guides(friction=5.0)
    with pytest.raises(InputError, match="containment"):
        load_scenario({"track": {"containment_offset": 50.0}})


def test_a_passing_wave_is_a_flag_and_bad_velocities_are_refused(tmp_path):
    """--apparent-velocity reaches the runs (the curve file keeps it in its scenario); 0 m/s
    and a plane model are refused before anything is written."""
    import h5py

    out = tmp_path / "lc"
    res = runner.invoke(app, ["limit-curve", "--frequencies", "1.5", "--grid", "0.05",
                              "--apparent-velocity", "100", "--out", str(out), "--json"])
    assert res.exit_code == 0, res.output
    with h5py.File(out / "limit_curve.h5") as h:
        assert '"apparent_velocity": 100.0' in json.dumps(json.loads(h.attrs["options"]))
    for args, words in ((["--apparent-velocity", "0"], "apparent_velocity must be a number"),
                        (["--apparent-velocity", "300", "--model", "9dof"],
                         "takes no excitation.apparent_velocity")):
        res = runner.invoke(app, ["limit-curve", "--frequencies", "1.5", *args, "--out",
                                  str(tmp_path / "e")])
        assert res.exit_code == 2, res.output
        assert words in res.stderr.strip().splitlines()[-1]
        assert not (tmp_path / "e").exists()


def test_a_trains_limit_names_its_wheel_with_its_car(tmp_path):
    """--cars 3: the derailing wheel named with its car in the JSON and the CSV (one grid run
    of 200 mm at 1.5 Hz: far past the car's 130 mm limit, the paper's 80 mm); a bad phase or
    a plane model's train are refused by their flags."""
    out = tmp_path / "train"
    res = runner.invoke(app, ["limit-curve", "--cars", "3", "--frequencies", "1.5", "--grid",
                              "0.2", "--out", str(out), "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["limit_amplitude_m"] == [0.2] and doc["wheel"][0].startswith("car ")
    assert ", wheelset " in (out / "limit_curve.csv").read_text()
    for args, words in ((["--car-phase", "0,half,0"], "--car-phase must be degrees"),
                        (["--car-phase", "0,180"], "3 numbers >= 0, one per car"),
                        (["--cars", "3", "--model", "9dof"], "a train runs the 39dof model"),
                        (["--cars", "40"], "cars must be an integer from 1 to 16")):
        res = runner.invoke(app, ["limit-curve", "--frequencies", "1.5", *args, "--out",
                                  str(tmp_path / "e")])
        assert res.exit_code == 2, res.output
        assert words in res.stderr.strip().splitlines()[-1]


def test_a_curve_is_taken_from_a_scenario_and_its_values_by_name(tmp_path):
    """--scenario takes a scenario's [track.curve]; --set takes track.curve.* only; a
    scenario without a curve and a radius below the model's are refused before any run."""
    straight = tmp_path / "s.toml"
    straight.write_text('name = "s"\n[track]\nwheel = "shinkansen"\n')
    for args, words in ((["--scenario", str(straight)], "has no [track.curve]"),
                        (["--set", "track.friction=0.3"], "track.curve.KEY=VALUE only"),
                        (["--scenario", "curve_4000m_200mm", "--set",
                          "track.curve.radius=500"], "at least 1000 m"),
                        (["--scenario", "curve_4000m_200mm", "--model", "9dof"],
                         "runs on straight track")):
        res = runner.invoke(app, ["limit-curve", "--frequencies", "1.5", *args, "--out",
                                  str(tmp_path / "e")])
        assert res.exit_code == 2, res.output
        assert words in res.stderr.strip().splitlines()[-1], res.stderr
