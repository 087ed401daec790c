"""Progress off a terminal (issue 29): a sweep whose stderr is a file prints one line per
finished point, so that a CI log shows it moving; --quiet silences it."""

import subprocess
import sys

import numpy as np
import pytest

ARGS = ["limit-curve", "--frequencies", "2.5,3.0", "--tol", "0.1", "--amp-max", "0.2"]


@pytest.mark.slow
def test_a_sweep_logged_to_a_file_prints_one_line_per_point(tmp_path):
    log = tmp_path / "err.log"
    with open(log, "w") as err:
        subprocess.run([sys.executable, "-m", "derail.cli", *ARGS, "-o", str(tmp_path / "c")],
                       stderr=err, stdout=subprocess.DEVNULL, check=True)
    lines = [ln for ln in log.read_text().splitlines() if ln.startswith("limit curve: ")]
    assert len(lines) == 2, log.read_text()
    assert lines[0].startswith("limit curve: 1/2 ") and "s to go)" in lines[0]
    assert lines[1].startswith("limit curve: 2/2 ") and " runs (" in lines[1]
    assert sorted(ln.split()[3] for ln in lines) == ["2.5", "3"]  # each point once
    assert all(" Hz done: " in ln and " mm, " in ln for ln in lines)
    quiet = tmp_path / "quiet.log"
    with open(quiet, "w") as err:
        subprocess.run([sys.executable, "-m", "derail.cli", *ARGS, "-o", str(tmp_path / "d"),
                        "--quiet"], stderr=err, stdout=subprocess.DEVNULL, check=True)
    assert quiet.read_text() == ""


# --------------------------------------------------------------------- files (issue 29)
def _groups(h, prefix=""):
    import h5py

    yield prefix or "/"
    for k, v in h.items():
        if isinstance(v, h5py.Group):
            yield from _groups(v, prefix + "/" + k)


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    from derail.run.simulate import simulate

    path = tmp_path_factory.mktemp("run") / "r.h5"
    res = simulate("artificial_wave", duration=0.3)
    res.to_hdf5(path)
    return path, res


def test_every_group_of_a_trajectory_opens_in_xarray_without_phony_dims(short_run):
    import warnings

    import h5py

    xr = pytest.importorskip("xarray")
    path, res = short_run
    with h5py.File(path) as h:
        groups = list(_groups(h))
    assert set(groups) == {"/", "/wheel", "/track", "/kernel_parameters"}
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # h5netcdf warns when it makes up a dimension
        for g in groups:
            ds = xr.open_dataset(path, engine="h5netcdf", group=g)
            assert not [d for d in ds.dims if str(d).startswith("phony")], (g, ds.dims)
            for v in ds.variables:
                assert "long_name" in ds[v].attrs, (g, v)
                if v not in ds.dims:
                    assert "units" in ds[v].attrs, (g, v)
    wheels = xr.open_dataset(path, engine="h5netcdf", group="wheel")
    qp = wheels["q_over_p"].sel(wheel="wheelset 2 right").values
    p, q = res.wheel["P"][:, 2], res.wheel["Q"][:, 2]
    np.testing.assert_array_equal(qp[p > 1.0], q[p > 1.0] / p[p > 1.0])
    c = wheels["contact"]
    assert c.dtype == np.int8 and c.attrs["flag_meanings"].split() == [
        "air", "tread", "two_point", "flange"]
    assert list(c.attrs["flag_values"]) == [0, 1, 2, 3]
    root = xr.open_dataset(path, engine="h5netcdf")
    assert root["static_wheel_load"].dims == ("wheel_name",)


def test_export_round_trips_the_columns_to_csv(short_run, tmp_path):
    from typer.testing import CliRunner

    from derail.cli import app

    path, res = short_run
    out = tmp_path / "r.csv"
    cols = ["time", "wheelset1_y", "body_roll_dot", "P_2R", "q_over_p_1L", "contact_4L"]
    r = CliRunner().invoke(app, ["export", str(path), "--csv", str(out), "--columns",
                                 ",".join(cols)])
    assert r.exit_code == 0, r.output
    header = out.read_text().splitlines()[0].split(",")
    assert header == ["time [s]", "wheelset1_y [m]", "body_roll_dot [rad/s]", "P_2R [N]",
                      "q_over_p_1L [1]", "contact_4L [1]"]
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    back = {c: data[:, k] for k, c in enumerate(cols)}
    np.testing.assert_array_equal(back["time"], res.time)
    np.testing.assert_array_equal(back["wheelset1_y"], res.column("wheelset1_y"))
    np.testing.assert_array_equal(back["body_roll_dot"], res.column("body_roll_dot"))
    np.testing.assert_array_equal(back["P_2R"], res.wheel["P"][:, 2])
    np.testing.assert_array_equal(back["contact_4L"], res.wheel["contact"][:, 7])
    bad = CliRunner().invoke(app, ["export", str(path), "--csv", str(tmp_path / "b.csv"),
                                   "--columns", "wheelset0_y"])
    assert bad.exit_code == 2 and "no column 'wheelset0_y'" in bad.output
    assert not (tmp_path / "b.csv").exists()
