"""The command line: JSON outputs, one-line errors with a non-zero exit code."""

import io
import json
import subprocess
import sys

import numpy as np
import pytest
from typer.testing import CliRunner

from derail.cli import app
from derail.contact.creep import creep_force

runner = CliRunner()
BASE = ["creep", "--a", "0.006", "--b", "0.004", "--normal-force", "1e5", "--mu", "0.3"]


def test_creep_json_matches_the_api():
    res = runner.invoke(app, BASE + ["--eta", "0.001", "--phi", "0.2", "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert set(doc) == {"Fx_N", "Fy_N", "Mz_Nm", "adhesion_fraction"}
    ref = creep_force(0.006, 0.004, 1e5, 0.3, eta=0.001, phi=0.2)
    assert doc["Fy_N"] == pytest.approx(ref.Fy)


def test_creep_table():
    res = runner.invoke(app, BASE + ["--xi", "1e-3", "--method", "paper", "--grid", "12x8"])
    assert res.exit_code == 0, res.output
    assert "Fx (longitudinal)" in res.stdout and "adhesion fraction" in res.stdout


@pytest.mark.parametrize("args, words", [
    (["creep", "--a", "0.006", "--b", "0.004", "--normal-force", "-1e5"], "normal force"),
    (BASE[:-1] + ["-0.1"], "mu"),
    (["creep", "--a", "0", "--b", "0.004", "--normal-force", "1e5"], "semi-axis a"),
    (["creep", "--a", "0.006", "--b", "-0.004", "--normal-force", "1e5"], "semi-axis b"),
    (BASE + ["--method", "exact"], "method"),
    (BASE + ["--grid", "ten"], "grid"),
])
def test_bad_creep_input_is_one_line_and_exit_2(args, words):
    res = runner.invoke(app, args)
    assert res.exit_code == 2
    err = res.stderr.strip()
    assert err.startswith("error:") and words in err and "\n" not in err


def test_malformed_profile_file_from_the_cli(tmp_path):
    bad = tmp_path / "rail.csv"
    bad.write_text("# kind: rail\ny_mm,z_mm\n0,0\n1,nan\n")
    res = runner.invoke(app, ["geometry", "--rail", str(bad), "--out", str(tmp_path / "o")])
    assert res.exit_code == 2
    err = res.stderr.strip()
    assert str(bad) in err and "\n" not in err


def test_geometry_json_and_files(tmp_path):
    out = tmp_path / "geo"
    res = runner.invoke(app, ["geometry", "--out", str(out), "--json", "--step", "5e-5"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert set(doc) == {"branches", "y_jump_m", "y_tip_m"}
    for b in ("tread", "flange"):
        br = doc["branches"][b]
        assert len(br["y_wr_m"]) == len(br["gamma_rad"]) == len(br["delta_r_m"]) > 100
    assert 0.004 < doc["y_jump_m"] < 0.007
    for name in ("geometry.h5", "geometry.csv", "geometry.png"):
        assert (out / name).stat().st_size > 0


def test_console_script_runs():
    res = subprocess.run([sys.executable, "-m", "derail.cli", "--help"], capture_output=True,
                         text=True)
    assert res.returncode == 0 and "geometry" in res.stdout


def test_excitation_record_json(records, tmp_path):
    rec = records / "kobe_kjma_rsn1106" / "RSN1106_KOBE_KJM000.AT2"
    res = runner.invoke(app, ["excitation", "--record", str(rec), "--json", "--out",
                              str(tmp_path)])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert {"npts", "dt_s", "pga_m_s2", "pgd_m"} <= set(doc)
    assert doc["npts"] == 7500 and doc["dt_s"] == 0.02
    assert (tmp_path / "excitation.png").exists()


def test_excitation_bad_record_is_one_line(tmp_path):
    bad = tmp_path / "x.AT2"
    bad.write_text("PEER NGA\nx\nACCELERATION TIME SERIES IN UNITS OF G\nNPTS= 9, DT= 0.01\n1 2\n")
    res = runner.invoke(app, ["excitation", "--record", str(bad), "--out", str(tmp_path)])
    assert res.exit_code == 2
    assert str(bad) in res.stderr and res.stderr.strip().count("\n") == 0


def test_excitation_waves_and_rail(tmp_path):
    for args in (["--wave", "artificial"], ["--wave", "sine", "--duration", "2"],
                 ["--wave", "irregularity", "--length", "500"]):
        res = runner.invoke(app, ["excitation", *args, "--out", str(tmp_path), "--json",
                                  "--overwrite"])
        assert res.exit_code == 0, res.output
        json.loads(res.stdout)
    res = runner.invoke(app, ["rail", "--json"])
    assert res.exit_code == 0 and 10e6 < json.loads(res.stdout)["k_ry_N_m"] < 20e6


@pytest.mark.parametrize("args, first", [
    (["geometry", "--no-plot", "--step", "5e-5"], "geometry.h5"),
    (["excitation", "--no-plot"], "excitation.csv"),
    (["mounting", "--attack-angle", "0.0", "--mu", "0.25"], "mounting.h5"),
])
def test_no_command_replaces_an_output_without_overwrite(tmp_path, args, first):
    """The README's promise for every command (issue 36: geometry, excitation and mounting
    wrote over their files): a second run refuses, names the file and keeps it."""
    out = tmp_path / "o"
    assert runner.invoke(app, [*args, "-o", str(out)]).exit_code == 0
    before = (out / first).read_bytes()
    res = runner.invoke(app, [*args, "-o", str(out)])
    assert res.exit_code == 2 and "--overwrite" in res.output and first in res.output
    assert (out / first).read_bytes() == before
    assert runner.invoke(app, [*args, "-o", str(out), "--overwrite"]).exit_code == 0


def test_mounting_json_alone_writes_nothing(tmp_path, monkeypatch):
    """`derail mounting --json` without -o prints only (it wrote results/mounting before)."""
    monkeypatch.chdir(tmp_path)
    res = runner.invoke(app, ["mounting", "--attack-angle", "0.0", "--mu", "0.25", "--json"])
    assert res.exit_code == 0, res.output
    assert "limit_q_over_p" in json.loads(res.stdout.strip().splitlines()[-1])
    assert not (tmp_path / "results").exists()


def test_records_are_named_and_listed(tmp_path):
    """The bundled records by short name, alias and file name, as from an installed wheel
    (no data/records path needed); `derail records` lists them with their source."""
    res = runner.invoke(app, ["records"])
    assert res.exit_code == 0 and "kobe-ns" in res.stdout and "PEER" in res.stdout
    for name in ("kobe-ns", "kobe", "RSN1106_KOBE_KJM000.AT2"):
        res = runner.invoke(app, ["excitation", "--record", name, "--no-plot", "--json",
                                  "-o", str(tmp_path / name)])
        assert res.exit_code == 0, res.output
        assert json.loads(res.stdout)["npts"] == 7500
    res = runner.invoke(app, ["excitation", "--record", "nosuch", "-o", str(tmp_path / "x")])
    assert res.exit_code == 2 and "kobe-ns" in res.output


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


def test_limit_curve_cli_json_and_errors(tmp_path):
    out = tmp_path / "lc"
    res = runner.invoke(app, ["limit-curve", "--model", "3dof", "--frequencies", "1.0,2.0",
                              "--tol", "0.01", "--out", str(out), "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert set(doc) == {"frequency_hz", "limit_amplitude_m", "mode", "rocking"}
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


def test_help_shows_the_units():
    """Units in square brackets must survive the help formatter (rich markup ate [m])."""
    res = runner.invoke(app, ["creep", "--help"])
    assert res.exit_code == 0
    assert "[m]" in res.stdout and "[Pa]" in res.stdout
    res = runner.invoke(app, ["limit-curve", "--help"])
    assert "[km/h]" in res.stdout and "[Hz]" in res.stdout


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_bar_on_a_terminal(monkeypatch):
    """The sweeps' progress bar on a terminal (the test runner's stderr is not one, so no other
    test draws it): typer's bundled bar takes the steps alone, and the status note (the point
    and run in hand) must still be shown, with and without a step."""
    from derail.cli.util import _CurveProgress

    term = _Terminal()
    monkeypatch.setattr(sys, "stderr", term)
    with _CurveProgress(3, enabled=True) as bar:
        bar.update(0, 3, "0.5 Hz: run 1 at 0.5 m")
        bar.update(1, 3, "0.75 Hz: safe (margin 0.93)")
        bar.update(3, 3, "")
    out = term.getvalue()
    assert "0.5 Hz: run 1 at 0.5 m" in out
    assert "0.75 Hz: safe (margin 0.93)" in out
    assert "3/3" in out


def test_creep_and_rail_write_their_result_with_out(tmp_path):
    """Every command takes -o/--out: creep and rail write their result as strict JSON, the
    same numbers as --json prints, and refuse to replace a file without --overwrite."""
    args = ["creep", "--a", "0.006", "--b", "0.004", "--normal-force", "1e5", "--eta", "1e-3"]
    printed = json.loads(CliRunner().invoke(app, [*args, "--json"]).output.strip())
    out = tmp_path / "creep.json"
    r = CliRunner().invoke(app, [*args, "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert json.loads(out.read_text()) == printed
    r = CliRunner().invoke(app, [*args, "-o", str(out)])
    assert r.exit_code == 2 and "--overwrite" in r.output
    rail = tmp_path / "rail.json"
    r = CliRunner().invoke(app, ["rail", "-o", str(rail)])
    assert r.exit_code == 0, r.output
    doc = json.loads(rail.read_text())
    assert doc["k_ry_N_m"] > 0 and not list(tmp_path.glob("*.tmp"))


def test_compared_curves_of_other_criteria_keep_their_own_labels(tmp_path):
    """Two 3DOF curves, Nadal's default and the paper's Q/P > 2, are two curves in a
    --compare figure (one label each), and two files of the same options are told apart by
    their folder instead of one replacing the other."""
    from derail.cli.util import _curve_label

    nadal = _curve_label({"model": "3dof"})
    paper = _curve_label({"model": "3dof", "qp_limit": 2.0})
    assert nadal != paper and "Q/P > 2" in paper and "Nadal" in nadal
    assert _curve_label({"model": "39dof"}) == "39dof"
    from derail.cli.curves import _compared
    from derail.studies.curve_file import open_store
    from derail.studies.limit_curve import CurveOptions
    from derail.studies.points import CurvePoint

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


def test_cache_lists_and_clears_its_folders(tmp_path, monkeypatch):
    """`derail cache` names where the tables and kernels are kept; --clear empties the
    tables' folder of its entries only."""
    tables = tmp_path / "tables"
    tables.mkdir()
    (tables / "geometry-abc.h5").write_bytes(b"x" * 100)
    (tables / "mine.txt").write_text("not derail's")
    monkeypatch.setenv("DERAIL_CACHE_DIR", str(tables))
    res = runner.invoke(app, ["cache"])
    assert res.exit_code == 0 and str(tables) in res.stdout and "1 entries" in res.stdout
    assert (tables / "geometry-abc.h5").exists()
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba"))  # not this session's
    res = runner.invoke(app, ["cache", "--clear"])
    assert res.exit_code == 0 and "cleared 1 entries" in res.stdout
    assert not (tables / "geometry-abc.h5").exists() and (tables / "mine.txt").exists()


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
