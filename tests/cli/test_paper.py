"""The paper command: an unknown study is refused naming the ones there are, before any
file; a band folder that holds no band is said in the report, not a traceback."""

from typer.testing import CliRunner

from derail.cli import app


def test_an_unknown_study_is_refused_naming_the_studies(tmp_path):
    out = tmp_path / "p"
    res = CliRunner().invoke(app, ["paper", "--only", "nosuch", "-o", str(out)])
    assert res.exit_code == 2
    assert "unknown study 'nosuch': choose from geometry, mounting" in res.output
    assert not out.exists() or not any(out.iterdir())


def test_a_missing_band_is_said_in_the_report(tmp_path):
    out = tmp_path / "p"
    res = CliRunner().invoke(app, ["paper", "--only", "band", "--band", str(tmp_path / "none"),
                                   "-o", str(out), "--quiet"])
    assert res.exit_code == 0, res.output
    report = (out / "report.md").read_text()
    assert "not computed: run `derail uncertainty -o" in report
