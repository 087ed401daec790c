"""The containment command: bad input is one line naming the flag, before any run; a small
study prints its limits and writes its table and figure."""

import json

from typer.testing import CliRunner

from derail.cli import app


def test_bad_devices_name_the_flag(tmp_path):
    res = CliRunner().invoke(app, ["containment", "--devices", "rails", "-o",
                                   str(tmp_path / "c"), "--quiet"])
    assert res.exit_code == 2 and "--devices must be some of none, guides, guard" in res.output
    assert not (tmp_path / "c" / "containment.csv").exists()


def test_one_frequency_as_json(tmp_path):
    res = CliRunner().invoke(app, ["containment", "--frequencies", "2.0", "--devices", "none",
                                   "--tol", "0.02", "-o", str(tmp_path / "c"), "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    (row,) = out["rows"]
    assert row["device"] == "none" and row["containment_m"] >= row["derailment_m"] > 0.0
    assert (tmp_path / "c" / "containment.csv").read_text().startswith("device,frequency_hz")
    assert (tmp_path / "c" / "containment.png").exists()
