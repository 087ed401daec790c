"""The paper's studies (derail.report.paper_studies): the geometry row on the car's own
profiles against the paper's 70 deg flange angle, and the band study without a band says so
instead of reading a default folder."""

from derail.report.paper_studies import band_study, geometry_study


def test_the_geometry_rows_compare_the_flange_with_the_paper(tmp_path):
    st = geometry_study(tmp_path, quick=True)
    rows = {r.quantity: r for r in st.rows}
    angle = rows["largest flange contact angle"]  # the paper: 70 deg
    assert angle.verdict == "agree" and abs(float(angle.ours) - 70.0) < 1.0
    height = rows["flange height over the rail crown"]  # the paper: about 30 mm
    assert height.verdict == "agree" and abs(float(height.ours) - 30.0) < 1.0
    assert (tmp_path / st.figures[0]).is_file()


def test_the_band_study_without_a_band_folder_says_so(tmp_path):
    st = band_study(tmp_path, False)
    assert [r.verdict for r in st.rows] == ["no value"] and "no band folder" in st.rows[0].ours
