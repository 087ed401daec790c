"""The modes command: the natural modes as JSON, bad speeds one line."""

import json

from typer.testing import CliRunner

from derail.cli import app


def test_modes_json_lists_the_lowest_sway_first(tmp_path):
    res = CliRunner().invoke(app, ["modes", "--json", "-o", str(tmp_path / "m")])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["name"][0] == "lower sway" and 0.2 < doc["frequency_hz"][0] < 2.0
    assert (tmp_path / "m" / "modes.csv").read_text().startswith("frequency_hz,")


def test_bad_speeds_are_one_line(tmp_path):
    res = CliRunner().invoke(app, ["modes", "--speeds", "abc", "-o", str(tmp_path / "m")])
    assert res.exit_code == 2 and "--speeds" in res.output
