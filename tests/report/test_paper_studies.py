"""The paper's studies (derail.report.paper_studies): the geometry row on the car's own
profiles against the paper's 70 deg flange angle, and the band study without a band says so
instead of reading a default folder; a second car is a column of its own (issue 38)."""

import pytest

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


@pytest.mark.slow
def test_a_second_car_is_a_column_of_its_own(tmp_path):
    """`derail paper --vehicle A --vehicle B` (issue 38): a column per car, the car-dependent
    studies run for each (figures in car-NAME/), the car-independent ones once."""
    from derail.vehicle.parameters import load_vehicle
    from derail.vehicle.vehicle_file import write_vehicle

    veh = load_vehicle()
    vals = {k: veh[k] for k in veh.ranges}
    vals["primary.vertical_stiffness"] = 2.0e6  # x 1.7: the 1.5 Hz limit falls (sensitivity)
    fit = write_vehicle("shinkansen", vals, tmp_path / "stiff.toml", "stiff", "a test car")
    from derail.report.paper import run_report

    rep = run_report(tmp_path / "r", quick=True, only=["geometry", "limit-curve"],
                     vehicles=("shinkansen", str(fit)))
    text = rep["report"].read_text()
    assert "| ours: shinkansen | verdict | ours: stiff | verdict |" in text
    assert "`" + str(fit) + "` (inferred)" in text
    import matplotlib.image as plt_image

    img = plt_image.imread(tmp_path / "r" / "car-stiff" / "fig14_limit_curve.png")
    assert img.shape[0] > 200 and img.shape[1] > 200 and img.std() > 0.01  # drawn
    assert not (tmp_path / "r" / "car-stiff" / "fig02_03_geometry.png").exists()
    row = next(line for line in text.splitlines() if "| limit at 1.5 Hz |" in line)
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[4] != cells[6], row  # ours for each car: the stiffer primary derails lower
    geo = next(line for line in text.splitlines() if "| flange height over the rail" in line)
    g = [c.strip() for c in geo.strip("|").split("|")]
    assert g[4] == g[6] and g[5] == g[7]  # the same profiles: the same row for both
