"""The uncertainty command: bad input is one line naming the flag, before any run."""

from typer.testing import CliRunner

from derail.cli import app


def test_bad_samples_name_the_flag(tmp_path):
    res = CliRunner().invoke(app, ["uncertainty", "--samples", "0", "-o", str(tmp_path / "u"),
                                   "--quiet"])
    assert res.exit_code == 2 and "--samples must be a whole number >= 1" in res.output
    assert "`" not in res.output and not (tmp_path / "u" / "uncertainty.h5").exists()
