"""The README's commands run from the repository as written (shortened where a command would
take minutes: curves get one frequency and a coarse tolerance, runs a short duration), and a
trajectory file opens as an xarray Dataset and replays its run alone."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.slow  # whole commands, reports and clusters

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text()


def _block(lang):
    """The README's code block after '## Using it' in that language."""
    part = README.split("## Using it", 1)[1]
    return re.search(rf"```{lang}\n(.*?)```", part, re.S).group(1)


def _commands():
    cmds = []
    for line in _block("sh").splitlines():
        line = line.split("#", 1)[0].strip()
        if line.startswith(".venv/bin/derail") and "HOST" not in line:  # HOST: a placeholder
            cmds.append(line.split()[1:])
    return cmds


SHORT = {"limit-curve": ["--frequencies", "3.0", "--tol", "0.1", "--amp-max", "0.2"],
         "run": ["--duration", "0.5"], "mounting": ["--quiet"],
         "paper": ["--only", "geometry", "--quick"],
         "record-limit": ["--polarity", "+", "--duration", "9", "--tol", "0.25"],
         "safety-diagram": ["--periods", "0.5", "--polarity", "+", "--duration", "9",
                            "--tol", "0.25"],
         "sensitivity": ["--frequency", "3.0", "--tol", "0.05", "--quiet"],
         "calibrate": ["--targets", "stand_in"]}  # the bundled method check: no runs


def test_the_readme_lists_the_commands():
    names = {c[0] for c in _commands()}
    assert {"limit-curve", "mounting", "run", "plot", "excitation", "geometry", "creep",
            "rail", "paper", "record-limit", "safety-diagram", "sensitivity", "modes",
            "calibrate"} <= names


@pytest.fixture(scope="module")
def clone_dir(tmp_path_factory):
    """A working folder that sees the repository's data as a clone's root does."""
    d = tmp_path_factory.mktemp("clone")
    (d / "data").symlink_to(ROOT / "data")
    return d


def test_every_readme_command_runs_as_written(clone_dir):
    env = dict(os.environ)
    for args in _commands():
        args = list(args)
        if args and args[0] in SHORT:
            args += SHORT[args[0]]
        done = subprocess.run([sys.executable, "-m", "derail.cli", *args], cwd=clone_dir,
                              env=env, capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, (args, done.stderr[-2000:])


def test_the_readme_python_runs(clone_dir):
    code = _block("python").replace("frequencies=[1.0, 1.5, 2.0]",
                                    "frequencies=[3.0], tol_m=0.1, amp_max_m=0.2")
    done = subprocess.run([sys.executable, "-c", code], cwd=clone_dir, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]


@pytest.fixture(scope="module")
def kobe_file(tmp_path_factory):
    from derail.run.scenario import SCENARIO_DIR, load_scenario
    from derail.run.simulate import simulate

    path = tmp_path_factory.mktemp("kobe") / "kobe.h5"
    res = simulate(load_scenario(SCENARIO_DIR / "kobe_200kmh.toml"), duration_s=3.0)
    res.to_hdf5(path)
    return path, res


def test_trajectory_opens_in_xarray_by_name(kobe_file):
    """P of the right wheel of the 2nd wheelset, by its name, through h5netcdf."""
    xr = pytest.importorskip("xarray")
    path, res = kobe_file
    wheels = xr.open_dataset(path, engine="h5netcdf", group="wheel")
    p = wheels["P"].sel(wheel="wheelset 2 right")
    assert p.dims == ("time",) and wheels["P"].attrs["units"] == "N"
    np.testing.assert_array_equal(p.values, res.wheel["P"][:, 2])
    state = xr.open_dataset(path, engine="h5netcdf", group="state")
    assert state["wheelset1_y"].dims == ("time",)
    assert state["wheelset1_y"].attrs["units"] == "m"
    np.testing.assert_array_equal(state["wheelset1_y"].values, res.column("wheelset1_y"))
    root = xr.open_dataset(path, engine="h5netcdf")
    assert "static_wheel_load" in root and "state" not in root  # a group, not a matrix


def test_trajectory_replays_its_run_alone(kobe_file, tmp_path):
    """The file holds the track input it used: its run replays without the record files."""
    from derail.run.simulate import rerun

    path, res = kobe_file
    alone = tmp_path / "elsewhere" / "kobe.h5"
    alone.parent.mkdir()
    shutil.copy(path, alone)  # no record beside it, and its scenario's paths lead nowhere
    again = rerun(alone)
    np.testing.assert_allclose(again.state, res.state, rtol=0, atol=1e-12)
    assert again.message == res.message
