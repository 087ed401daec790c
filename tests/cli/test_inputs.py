"""The input commands (creep, geometry, excitation, rail, records, cache): JSON outputs, files,
one-line errors with exit 2."""

import json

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


def test_cache_lists_and_clears_its_folders(tmp_path, monkeypatch):
    """`derail cache` names where the tables and kernels are kept; --clear empties the
    tables' folder of its entries only."""
    tables = tmp_path / "tables"
    tables.mkdir()
    (tables / "geometry-abc.h5").write_bytes(b"x" * 100)
    (tables / "creep-abc.npy").write_bytes(b"x" * 100)
    (tables / "mine.txt").write_text("not derail's")
    monkeypatch.setenv("DERAIL_CACHE_DIR", str(tables))
    res = runner.invoke(app, ["cache"])
    assert res.exit_code == 0 and str(tables) in res.stdout
    lines = {ln.split(":")[0]: ln for ln in res.stdout.splitlines()}
    assert "(1 entries" in lines["contact tables"] and "(1 entries" in lines["creep tables"]
    assert (tables / "geometry-abc.h5").exists()
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba"))  # not this session's
    res = runner.invoke(app, ["cache", "--clear"])
    assert res.exit_code == 0 and res.stdout.count("cleared 1 entries") >= 2
    assert not (tables / "geometry-abc.h5").exists() and (tables / "mine.txt").exists()
    assert not (tables / "creep-abc.npy").exists()


def test_vehicles_lists_each_bundled_car_for_what_it_is():
    import json

    from typer.testing import CliRunner

    from derail.cli import app

    res = CliRunner().invoke(app, ["vehicles", "--json"])
    assert res.exit_code == 0, res.output
    cars = json.loads(res.output)
    assert cars["shinkansen"]["label"] == "representative"
    assert cars["shinkansen_paper"]["label"] == "inferred"
    assert cars["shinkansen_arb"]["label"].startswith("model-form variant")
    bad = CliRunner().invoke(app, ["limit-curve", "--vehicle", "shinkansn", "-o", "x"])
    assert bad.exit_code == 2 and "shinkansen_arb_paper" in bad.stderr
