"""The paper report (issue 16): the quick variant runs every study, every section is there,
every number in it is finite, and a rerun reads the studies back from the cache."""

import math
import re

import matplotlib.image as plt_image
import pytest

from derail.errors import InputError
from derail.report.paper import run_report
from derail.report.paper_studies import READ_ONLY, STUDIES

pytestmark = pytest.mark.slow  # whole commands, reports and clusters

SECTIONS = ("(Figs. 2-3)", "(Figs. 8-10)", "(Fig. 11)", "(Figs. 12-13)", "(Fig. 14)")


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    # the band study reads the files of derail uncertainty: none here (tests/test_uncertainty
    # reads one), so its row says how to make them
    return out, run_report(out, quick=True, band=out / "no-band", band_3dof=out / "no-band")


def test_every_section_and_figure_is_there(quick):
    out, rep = quick
    text = rep["report"].read_text()
    assert "## Summary" in text and "quick variant" in text
    for s in SECTIONS:
        assert re.search(r"^## .*" + re.escape(s), text, re.M), s
    for st in rep["studies"]:
        assert st.rows and (st.figures or st.key in READ_ONLY), st.key
        for f in st.figures:  # each an image the report links, drawn (not blank)
            img = plt_image.imread(out / f)
            assert img.shape[0] > 200 and img.shape[1] > 200 and img.std() > 0.01, f
    assert [st.key for st in rep["studies"]] == list(STUDIES)


def test_every_number_is_finite_and_every_row_has_a_verdict(quick):
    _, rep = quick
    for st in rep["studies"]:
        for r in st.rows:
            assert r.verdict in ("agree", "differ", "no value"), r
            if isinstance(r.ours, float):
                assert math.isfinite(r.ours), (st.key, r.quantity)
    text = rep["report"].read_text()
    table = text.split("## Summary")[1].split("\n## ")[0]
    assert "nan" not in table and "inf" not in table


def test_differences_link_their_explanation(quick):
    out, rep = quick
    text = rep["report"].read_text()
    for st in rep["studies"]:
        if any(r.verdict == "differ" for r in st.rows):
            link = re.search(r"\[" + re.escape(st.explained_in) + r"\]\(([^)]+)\)", text)
            assert link and (out / link.group(1)).resolve().exists(), st.key


def test_rerun_reads_the_studies_back(quick):
    out, _ = quick
    rep = run_report(out, quick=True, band=out / "no-band", band_3dof=out / "no-band")
    assert all(st.cached for st in rep["studies"] if st.key not in READ_ONLY)
    band = next(st for st in rep["studies"] if st.key == "band")
    assert [r.verdict for r in band.rows] == ["no value"]
    assert "derail uncertainty" in band.rows[0].ours


def test_only_one_study_writes_the_report_of_the_whole_folder(quick):
    """--only reruns one study; the report holds every study of the folder, read back, and
    a folder lacking some says which in its head."""
    out, _ = quick
    rep = run_report(out, quick=True, only=["geometry"], band=out / "no-band",
                     band_3dof=out / "no-band")
    keys = [st.key for st in rep["studies"]]
    assert keys == [k for k in STUDIES if k not in READ_ONLY]
    text = rep["report"].read_text()
    assert "without the studies band" in text
    alone = run_report(out / "alone", quick=True, only=["geometry"])
    assert [st.key for st in alone["studies"]] == ["geometry"]
    head = alone["report"].read_text().split("## Summary")[0]
    assert "without the studies mounting" in head


def test_a_quick_report_has_its_own_folder(tmp_path, monkeypatch):
    from typer.testing import CliRunner

    from derail.cli import app

    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(app, ["paper", "--quick", "--only", "geometry", "--quiet"])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "results" / "paper-quick" / "report.md").exists()
    assert not (tmp_path / "results" / "paper").exists()


def test_unknown_study_is_refused(tmp_path):
    with pytest.raises(InputError, match="unknown study 'fig99'"):
        run_report(tmp_path, only=["fig99"])


def test_geometry_rows_are_of_the_cars_own_profiles(quick, tmp_path):
    """The report's geometry study is of the default car's wheel on its own rail: its flange
    height and y_J are what `derail geometry --wheel shinkansen --rail jis60` prints (issue 36:
    it once computed S1002 on UIC60 under this title)."""
    from typer.testing import CliRunner

    from derail.cli import app

    _, rep = quick
    geo = next(st for st in rep["studies"] if st.key == "geometry")
    assert "Shinkansen wheel on JIS 60 kg rail" in geo.title
    rows = {r.quantity: r.ours for r in geo.rows}
    res = CliRunner().invoke(app, ["geometry", "--wheel", "shinkansen", "--rail", "jis60",
                                   "--no-plot", "-o", str(tmp_path / "geo")])
    assert res.exit_code == 0, res.output
    printed = dict(re.findall(r"^\s+(flange take-over y_J|rigid height at y_tip)\s+([\d.]+) mm",
                              res.stdout, re.M))
    assert rows["flange height over the rail crown"] == pytest.approx(
        float(printed["rigid height at y_tip"]), abs=1e-3)
    assert rows["flange take-over y_J"] == pytest.approx(
        float(printed["flange take-over y_J"]), abs=1e-3)



def test_each_car_is_named_for_what_it_is(tmp_path):
    """The report's column heads: the bundled car is the representative one, a calibration's
    file inferred, a car with optional model forms a variant naming them, any other file
    another car (a copy of the representative file is not it)."""
    from derail.vehicle.parameters import VEHICLE_DIR
    from derail.vehicle.parameters import car_label as _car_label

    copy = tmp_path / "copy.toml"
    copy.write_text((VEHICLE_DIR / "shinkansen.toml").read_text())
    assert _car_label("shinkansen") == "representative"
    assert _car_label("shinkansen_paper") == "inferred"
    assert _car_label("shinkansen_arb") == "model-form variant: anti_roll_bar"
    assert _car_label(str(copy)) == "another car"


def test_no_lock_file_is_left_behind(quick):
    """A study read back from the cache gives its file back: no PATH.lock stays (a lock
    file is a command's, removed when it ends)."""
    out, _ = quick
    run_report(out, quick=True, band=out / "no-band", band_3dof=out / "no-band")
    assert not list(out.rglob("*.lock"))
