"""The mounting command: its JSON alone writes nothing."""

import json

from typer.testing import CliRunner

from derail.cli import app

runner = CliRunner()


def test_mounting_json_alone_writes_nothing(tmp_path, monkeypatch):
    """`derail mounting --json` without -o prints only (it wrote results/mounting before)."""
    monkeypatch.chdir(tmp_path)
    res = runner.invoke(app, ["mounting", "--attack-angle", "0.0", "--mu", "0.25", "--json"])
    assert res.exit_code == 0, res.output
    assert "limit_q_over_p" in json.loads(res.stdout.strip().splitlines()[-1])
    assert not (tmp_path / "results").exists()
