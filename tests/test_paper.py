"""The paper report (issue 16): the quick variant runs every study, every section is there,
every number in it is finite, and a rerun reads the studies back from the cache."""

import math
import re

import pytest

from derail.errors import InputError
from derail.studies.paper import READ_ONLY, STUDIES, run_report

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
        for f in st.figures:
            assert (out / f).stat().st_size > 1000, f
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


def test_unknown_study_is_refused(tmp_path):
    with pytest.raises(InputError, match="unknown study 'fig99'"):
        run_report(tmp_path, only=["fig99"])
