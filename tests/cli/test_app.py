"""The app itself: the console script, help with units, no output replaced without --overwrite,
the progress bar on a terminal."""

import io
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from derail.cli import app

runner = CliRunner()


def test_console_script_runs():
    res = subprocess.run([sys.executable, "-m", "derail.cli", "--help"], capture_output=True,
                         text=True)
    assert res.returncode == 0 and "geometry" in res.stdout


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


def test_the_bar_counts_the_studys_own_points(monkeypatch):
    """A command gives its bar no total: the study's first progress call says how many points
    it has (the commands recomputed the study's totals, and could differ from it)."""
    from derail.cli.util import _CurveProgress

    term = _Terminal()
    monkeypatch.setattr(sys, "stderr", term)
    with _CurveProgress(enabled=True, label="containment") as bar:
        assert bar.bar is None
        bar.update(0, 5, "2 of 5 points read back")
        bar.update(4, 5, "none, containment at 2 Hz: 80 mm")
    assert bar.total == 5 and "4/5" in term.getvalue()
