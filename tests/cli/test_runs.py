"""The run commands (run, plot, export): bundled scenarios, files, one-line errors, the wheel
named."""

import json

import numpy as np
from typer.testing import CliRunner

from derail.cli import app

runner = CliRunner()


def test_run_names_the_bundled_scenarios():
    res = runner.invoke(app, ["run", "nosuch"])
    assert res.exit_code == 2 and "kobe_200kmh" in res.output and "artificial_wave" in res.output
    res = runner.invoke(app, ["run", "--help"])
    assert "kobe_200kmh" in res.output


def test_run_and_plot(tmp_path):
    sc = tmp_path / "s.toml"
    sc.write_text('name = "cli"\nduration = 0.3\n[excitation.lateral]\ntype = "artificial"\n'
                  'amplitude = 0.01\nfrequency = 2.0\nt_start = 0.0\n')
    out = tmp_path / "run.h5"
    res = runner.invoke(app, ["run", str(sc), "-o", str(out), "--json", "--set",
                              "solver.output_dt=0.002"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["derailed"] is False and doc["status"] == 0 and doc["derail_wheel"] is None
    assert out.exists() and out.with_suffix(".png").exists()
    import h5py

    with h5py.File(out) as h:  # flags a netCDF reader keeps: int8, not HDF5 booleans
        assert h.attrs["derailed"].dtype == np.int8 and h.attrs["derail_rocking"] == 0
        assert h.attrs["derail_wheel"] == ""
    res = runner.invoke(app, ["plot", str(out), "--wheelset", "1", "-o", str(tmp_path / "f.png")])
    assert res.exit_code == 0 and (tmp_path / "f.png").stat().st_size > 0


def test_run_bad_inputs(tmp_path):
    res = runner.invoke(app, ["run", str(tmp_path / "missing.toml")])
    assert res.exit_code == 2 and "no such scenario" in res.stderr
    sc = tmp_path / "s.toml"
    sc.write_text("duration = 0.2\n[excitation.lateral]\ntype = \"record\"\nfile = \"nope.AT2\"\n")
    res = runner.invoke(app, ["run", str(sc), "-o", str(tmp_path / "o.h5")])
    assert res.exit_code == 2 and "nope.AT2" in res.stderr
    res = runner.invoke(app, ["plot", str(sc)])
    assert res.exit_code == 2 and "not an HDF5" in res.stderr


def test_a_derailing_run_names_its_wheel(tmp_path):
    """run --json and the trajectory file name the derailing wheel as its message does
    ("the right wheel of wheelset 4" is "wheelset 4 right"), never by its array index."""
    from derail.run.result import read_result

    out = tmp_path / "d.h5"
    res = runner.invoke(app, ["run", "artificial_wave", "-o", str(out), "--no-plot", "--json",
                              "--set", "excitation.lateral.amplitude=0.3"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["derailed"] is True
    j, side = doc["derail_wheel"].split()[1:]
    assert f"the {side} wheel of wheelset {j}" in doc["message"]
    back = read_result(out)
    assert back.derail_wheel == 2 * (int(j) - 1) + (0 if side == "right" else 1)


def test_ctrl_c_during_the_write_says_the_trajectory_is_on_disk(tmp_path, monkeypatch):
    """A Ctrl-C that comes while the trajectory is written waits for the write, then the
    command exits 130 saying what is on disk: the file is there, so the message says so."""
    import os
    import signal

    from derail.run.result import Result

    write = Result.to_hdf5

    def write_then_signal(self, path):
        out = write(self, path)
        os.kill(os.getpid(), signal.SIGINT)
        return out

    monkeypatch.setattr(Result, "to_hdf5", write_then_signal)
    out = tmp_path / "x.h5"
    res = runner.invoke(app, ["run", "artificial_wave", "-o", str(out), "--duration", "0.2",
                              "--no-plot"])
    assert res.exit_code == 130 and out.exists()
    assert f"its trajectory was written to {out}" in res.stderr, res.stderr
    assert "no trajectory written" not in res.stderr


def test_the_default_output_is_named_after_the_scenario(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = runner.invoke(app, ["run", "artificial_wave", "--duration", "0.2", "--no-plot"])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "results" / "artificial_wave.h5").exists()
    assert not (tmp_path / "results" / "run.h5").exists()


def test_a_vehicle_value_is_set_from_the_command_line_and_a_far_one_said(tmp_path):
    """--set vehicle.SECTION.KEY=V sets a value of the car as the scenario's own values are
    set; outside its span it is taken with one warning line, and a shaking frequency far
    above the field's, with its peak acceleration, is said too (issue 48, items 20-21)."""
    import pytest

    from derail.errors import PlausibilityWarning

    out = tmp_path / "v.h5"
    with pytest.warns(PlausibilityWarning) as rec:  # the console script: 'warning:' lines
        res = runner.invoke(app, ["run", "artificial_wave", "--duration", "0.2", "--no-plot",
                                  "-o", str(out), "--json", "--set",
                                  "vehicle.car_body.cg_height=2.0", "--set",
                                  "excitation.lateral.frequency=8"])
    assert res.exit_code == 0, res.output
    said = " ".join(str(w.message) for w in rec)
    assert "cg_height = 2 is outside its span [1.4, 1.8]" in said
    assert "excitation.lateral.frequency = 8 is far outside" in said
    assert "peak acceleration" in said
    from derail.run.result import read_result

    assert read_result(out).parameters["vehicle"]["car_body.cg_height"] == 2.0
    typo = runner.invoke(app, ["run", "artificial_wave", "--set",
                               "vehicle.car_body.cg_heigt=2.0", "-o", str(tmp_path / "t.h5")])
    assert typo.exit_code == 2 and "did you mean car_body.cg_height" in typo.stderr


def test_run_json_says_absent_values_as_null_and_names_what_it_counts(tmp_path):
    """No derailment: mode, wheel and time are all null (not "" beside null); the status has
    its name; after a derailment the largest offset's wheelset is named, and "contained" is
    given only where a containment offset was."""
    res = runner.invoke(app, ["run", "artificial_wave", "--duration", "0.2", "--no-plot",
                              "-o", str(tmp_path / "a.h5"), "--json"])
    doc = json.loads(res.stdout)
    assert doc["derail_mode"] is None and doc["derail_wheel"] is None
    assert doc["derail_time_s"] is None and doc["status_name"] == "completed"
    res = runner.invoke(app, ["run", "artificial_wave", "--no-plot", "-o",
                              str(tmp_path / "b.h5"), "--json", "--after-derailment", "0.3",
                              "--set", "excitation.lateral.amplitude=0.2"])
    doc = json.loads(res.stdout)
    post = doc["post_derailment"]
    assert doc["status_name"] == "derailed" and doc["derail_mode"] == "jumping"
    assert post["largest_offset_wheelset"].startswith("wheelset ")
    assert "contained" not in post


def test_answers_that_look_right_are_said(tmp_path):
    """Issue 49: a run going on past its derailment on the tables alone is said; a record
    scaled beyond any strong motion is said; the export of a diverged run says its rows
    are NaN past the divergence and exits 3, as the run did."""
    import pytest

    from derail.errors import PlausibilityWarning
    from derail.run.scenario import load_scenario

    with pytest.warns(PlausibilityWarning, match="on the contact tables alone"):
        load_scenario("artificial_wave", {"solver.stop_on_derailment": False})
    from derail.run.assembly import build_model

    with pytest.warns(PlausibilityWarning, match="peak acceleration in g"):
        build_model(load_scenario("kobe_200kmh", {"excitation.lateral.factor": 1e6}))
    out = tmp_path / "d.h5"
    with pytest.warns(PlausibilityWarning):
        run = runner.invoke(app, ["run", "kobe_200kmh", "--duration", "0.5", "--no-plot",
                                  "-o", str(out), "--set", "excitation.lateral.factor=1e300"])
    assert run.exit_code == 3 and out.exists(), run.output
    exp = runner.invoke(app, ["export", str(out), "--csv", str(tmp_path / "d.csv")])
    assert exp.exit_code == 3 and "diverged" in exp.stderr and (tmp_path / "d.csv").exists()


def test_a_train_runs_from_the_command_line(tmp_path):
    """derail run --cars 2: one trajectory file a car, the train's outcome in the JSON with
    its wheel named by car; a phase list of the wrong length and a car count past 16 are
    refused by their flags before anything is written."""
    from derail.run.result import read_result

    out = tmp_path / "t" / "aw.h5"
    res = runner.invoke(app, ["run", "artificial_wave", "--cars", "2", "--duration", "0.3",
                              "--out", str(out), "--json"])
    assert res.exit_code == 0, res.output
    assert out.with_suffix(".png").stat().st_size > 0  # the train's figure: both cars
    doc = json.loads(res.stdout)
    assert doc["cars"] == 2 and doc["derailed"] is False and doc["derail_wheel"] is None
    assert doc["outputs"] == [str(tmp_path / "t" / f"aw_car{c}.h5") for c in (1, 2)]
    assert read_result(doc["outputs"][1]).time[-1] >= 0.3 - 1e-9
    for args, words in ((["--car-phase", "0,180"], "--car-phase must be 3 numbers"),
                        (["--cars", "17"], "cars must be an integer from 1 to 16")):
        bad = tmp_path / "bad" / "aw.h5"
        res = runner.invoke(app, ["run", "artificial_wave", "--cars", "3", *args, "--out",
                                  str(bad)])
        assert res.exit_code == 2, res.output
        assert words in res.stderr.strip().splitlines()[-1]
        assert not bad.parent.exists() or not any(bad.parent.iterdir())
