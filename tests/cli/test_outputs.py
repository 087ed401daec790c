"""One rule for every command's outputs (README, "Using it"): a command's output is replaced
only with --overwrite; a study resumes from its own file of the same inputs (a limit curve or
a containment study also grows by frequencies), draws its tables and figures from the whole
file, and refuses a file of other inputs, naming --overwrite, which starts over. No command
has another flag for it."""

import h5py
import pytest
from typer.testing import CliRunner

from derail.cli import app

runner = CliRunner()

#: every command that writes files
WRITERS = ("creep", "geometry", "excitation", "rail", "run", "plot", "export", "limit-curve",
           "mounting", "containment", "uncertainty", "calibrate", "paper", "record-limit",
           "safety-diagram", "sensitivity", "modes")
#: each command's arguments for a cheap output in OUT (a folder or a file)
SINGLE = {"creep": ["--a", "0.006", "--b", "0.004", "--normal-force", "1e5", "--eta", "1e-3"],
          "geometry": [], "excitation": ["--record", "kobe-ns"], "rail": [],
          "mounting": ["--attack-angle", "0.0", "--mu", "0.25"], "modes": [],
          "run": ["artificial_wave", "--duration", "0.2"]}
#: the study file each study command keeps in OUT
STUDY_FILE = {"limit-curve": "limit_curve.h5", "containment": "containment.h5",
              "uncertainty": "uncertainty.h5", "calibrate": "calibration.h5",
              "record-limit": "record_limit.h5", "safety-diagram": "safety_diagram.h5",
              "sensitivity": "sensitivity.h5"}
STUDY_ARGS = {"record-limit": ["kobe-ns"], "safety-diagram": ["kobe-ns"],
              "sensitivity": ["--parameter", "car_body.cg_height"]}


@pytest.mark.parametrize("command", WRITERS)
def test_every_command_starts_over_with_one_flag(command):
    text = runner.invoke(app, [command, "--help"]).output
    assert "--overwrite" in text and "--fresh" not in text


@pytest.mark.parametrize("command", sorted(SINGLE))
def test_an_output_is_replaced_only_with_overwrite(command, tmp_path):
    out = tmp_path / ("o.h5" if command == "run" else "o")
    args = [command, *SINGLE[command], "-o", str(out)]
    first = runner.invoke(app, args)
    assert first.exit_code == 0, first.output
    files = {p: p.read_bytes() for p in sorted(tmp_path.rglob("*")) if p.is_file()}
    again = runner.invoke(app, args)
    assert again.exit_code == 2 and "--overwrite" in again.stderr
    assert {p: p.read_bytes() for p in files} == files  # nothing touched
    assert runner.invoke(app, [*args, "--overwrite"]).exit_code == 0


@pytest.mark.parametrize("command", sorted(STUDY_FILE))
def test_a_study_refuses_a_file_it_did_not_write_naming_overwrite(command, tmp_path):
    """A study file of another kind (or damaged) in OUT is refused before any run, the flag
    to start over named, the file left as it was."""
    out = tmp_path / "o"
    out.mkdir()
    path = out / STUDY_FILE[command]
    with h5py.File(path, "w") as h:
        h.attrs["format"] = "something else"
    before = path.read_bytes()
    res = runner.invoke(app, [command, *STUDY_ARGS.get(command, []), "-o", str(out), "--quiet"]
                        if command != "record-limit" else
                        [command, *STUDY_ARGS[command], "-o", str(out)])
    assert res.exit_code == 2, res.output
    assert "--overwrite" in res.stderr and "fresh" not in res.stderr, res.stderr
    assert path.read_bytes() == before


@pytest.mark.slow
def test_a_limit_curve_grows_and_its_table_and_figure_are_of_the_whole_file(tmp_path):
    from derail.studies.curves.curve_file import read_curve

    out = tmp_path / "c"
    base = ["limit-curve", "--tol", "0.02", "-o", str(out), "--quiet"]
    assert runner.invoke(app, [*base, "--frequencies", "2.5,3.0"]).exit_code == 0
    res = runner.invoke(app, [*base, "--frequencies", "2.0"])
    assert res.exit_code == 0, res.output
    assert len(read_curve(out / "limit_curve.h5")) == 3
    rows = (out / "limit_curve.csv").read_text().strip().splitlines()
    assert [r.split(",")[0] for r in rows[1:]] == ["2", "2.5", "3"]
    other = runner.invoke(app, [*base, "--frequencies", "2.0", "--tol", "0.01"])
    assert other.exit_code == 2 and "--overwrite" in other.stderr
    over = runner.invoke(app, [*base[:-1], "--frequencies", "3.0", "--overwrite", "--quiet"])
    assert over.exit_code == 0, over.output
    assert len(read_curve(out / "limit_curve.h5")) == 1


@pytest.mark.slow
def test_a_containment_study_of_other_inputs_is_refused_before_any_file(tmp_path):
    out = tmp_path / "c"
    base = ["containment", "--frequencies", "3.0", "--devices", "none", "--tol", "0.02", "-o",
            str(out), "--quiet"]
    assert runner.invoke(app, base).exit_code == 0
    files = {p: p.read_bytes() for p in sorted(out.iterdir())}
    res = runner.invoke(app, [*base, "--offset", "0.3"])
    assert res.exit_code == 2 and "--overwrite" in res.stderr, res.output
    assert {p: p.read_bytes() for p in sorted(out.iterdir())} == files
    assert runner.invoke(app, [*base, "--offset", "0.3", "--overwrite"]).exit_code == 0


@pytest.mark.slow
def test_paper_overwrite_runs_its_studies_again(tmp_path):
    from derail.report.paper import run_report

    out = tmp_path / "p"
    args = ["paper", "--quick", "--only", "geometry", "-o", str(out), "--quiet"]
    assert runner.invoke(app, args).exit_code == 0
    assert run_report(out, quick=True, only=["geometry"])["studies"][0].cached
    assert runner.invoke(app, [*args, "--overwrite"]).exit_code == 0
    assert not run_report(out, quick=True, only=["geometry"], fresh=True)["studies"][0].cached


def test_a_folder_where_an_output_goes_is_refused_before_the_run(tmp_path):
    """Issue 49: `run -o z.h5 --overwrite` with z.png a folder wrote z.h5, then failed on
    the figure blaming z.h5. Now it is refused first, and nothing is written."""
    (tmp_path / "z.png").mkdir()
    res = runner.invoke(app, ["run", "artificial_wave", "--duration", "0.2", "-o",
                              str(tmp_path / "z.h5"), "--overwrite"])
    assert res.exit_code == 2 and "z.png is a folder" in res.stderr
    assert not (tmp_path / "z.h5").exists()


def test_an_output_that_is_an_input_or_a_link_loop_is_refused(tmp_path):
    """Issue 49: as cp refuses to copy a file onto itself, by any path to it; a symbolic
    link leading back to itself was a RuntimeError in every writer."""
    out = tmp_path / "r.h5"
    assert runner.invoke(app, ["run", "artificial_wave", "--duration", "0.1", "--no-plot",
                               "-o", str(out)]).exit_code == 0
    before = out.read_bytes()
    link = tmp_path / "same.h5"
    link.symlink_to(out)
    for args in (["plot", str(out), "-o", str(out), "--overwrite"],
                 ["export", str(out), "--csv", str(link), "--overwrite"]):
        res = runner.invoke(app, args)
        assert res.exit_code == 2 and "is the command's own input" in res.stderr, args
    assert out.read_bytes() == before
    a, b = tmp_path / "a", tmp_path / "b"
    a.symlink_to(b)
    b.symlink_to(a)
    res = runner.invoke(app, ["run", "artificial_wave", "--duration", "0.1", "-o", str(a)])
    assert res.exit_code == 2 and "leads back to itself" in res.stderr


def test_a_list_option_is_sized_before_it_is_built():
    res = runner.invoke(app, ["limit-curve", "--frequencies", "0.5:3.0:1e-9"])
    assert res.exit_code == 2 and "holds 2.5e+09 values; at most 10000" in res.stderr


@pytest.mark.slow
@pytest.mark.parametrize("command, args", [
    ("sensitivity", ["--parameter", "car_body.cg_height", "--factors", "1.25", "--tol",
                     "0.02"]),
    ("record-limit", ["kobe-ns", "--polarity", "+", "--tol", "0.1", "--scale-max", "2"]),
], ids=["sensitivity", "record-limit"])
def test_a_finished_study_reruns_from_its_file(command, args, tmp_path):
    """The README's rule, for the two studies that refused their own finished tables: the
    same command again resumes from its file (no run), its table drawn again whole."""
    out = tmp_path / "o"
    first = runner.invoke(app, [command, *args, "-o", str(out), "--json"])
    assert first.exit_code == 0, first.output
    table = next(out.glob("*.csv")).read_text()
    again = runner.invoke(app, [command, *args, "-o", str(out), "--json"])
    assert again.exit_code == 0, again.output
    assert again.stdout.strip().splitlines()[-1] == first.stdout.strip().splitlines()[-1]
    assert next(out.glob("*.csv")).read_text() == table
