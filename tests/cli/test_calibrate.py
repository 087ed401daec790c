"""``derail calibrate``: a stand-in study from the command line (JSON, tables, figure, the
inferred vehicle file), and bad input as one line naming what is wrong, nothing written."""

import json

from typer.testing import CliRunner

from derail.cli import app
from derail.vehicle.parameters import load_vehicle

from ..studies.calibration.test_calibrate import STAND_IN


def test_a_stand_in_calibration_writes_its_files_and_json(tmp_path):
    t = tmp_path / "standin.toml"
    t.write_text(STAND_IN)
    out = tmp_path / "o"
    res = CliRunner().invoke(app, ["calibrate", "--targets", str(t), "--samples", "12",
                                   "--waves", "1", "--wave-size", "4", "-o", str(out),
                                   "--json"])
    assert res.exit_code == 0, res.output
    d = json.loads(res.output)
    assert d["cases"] == 16 and 0 < d["accepted"] <= 16
    assert list(d["nroy_share_after_wave"]) == ["wave 0", "wave 1"]
    assert set(d["nominal"]) == {"limit", "scale"} and d["runs"] == 0
    for f in ("calibration.h5", "calibration_cases.csv", "calibration_region.csv",
              "calibration.png", "shinkansen_fit.toml"):
        assert (out / f).stat().st_size > 0, f
    fit = load_vehicle(out / "shinkansen_fit.toml")
    assert "INFERRED" in (out / "shinkansen_fit.toml").read_text()
    assert any(s.startswith("inferred by `derail calibrate`") for s in fit.sources.values())
    assert len(list((out / "accepted").glob("*.toml"))) == d["accepted"]
    rows = (out / "calibration_cases.csv").read_text().splitlines()
    assert len(rows) == 1 + 17 and rows[0].startswith("wave,index,limit [1],scale [1],accepted,")
    assert all("[" in h for h in rows[0].split(",") if h not in ("wave", "index", "accepted"))
    # the same folder started over with targets no car meets: no car of the earlier study
    # stays beside the new one (issue 49)
    t.write_text(STAND_IN.replace("accept = [0.070, 0.090]", "accept = [0.001, 0.002]")
                 .replace("value = 0.080", "value = 0.0015"))
    again = CliRunner().invoke(app, ["calibrate", "--targets", str(t), "--samples", "12",
                                     "--waves", "1", "--wave-size", "4", "-o", str(out),
                                     "--json", "--overwrite"])
    assert again.exit_code == 0, again.output
    assert json.loads(again.output)["accepted"] == 0
    assert not (out / "shinkansen_fit.toml").exists()
    assert not list((out / "accepted").glob("*.toml"))


def test_bad_input_is_one_line_and_nothing_is_written(tmp_path):
    out = tmp_path / "o"
    for args, says in ((["--targets", "no_such_targets"], "no such targets file"),
                       (["--samples", "1"], "--samples must be a whole number from 2 to 100000"),
                       (["--vehicle", "no_such_car"], "no_such_car")):
        res = CliRunner().invoke(app, ["calibrate", *args, "-o", str(out)])
        assert res.exit_code == 2 and says in res.output, res.output
        assert not list(out.glob("*.h5"))
