"""The limit-curve figure (and the geometry figure beside it): every label inside the figure,
none on another."""

from derail.plot import curve_figure as curve
from derail.plot import input_figures as inputs

from .figure_text import _check, text_problems  # noqa: F401


def test_geometry_and_limit_curve_figures(drawn, tmp_path):
    from derail.contact.geometry import TrackSetup, contact_tables
    from derail.studies.engine.points import CurvePoint, CurveRun

    inputs.geometry_figure(contact_tables(TrackSetup(wheel="shinkansen", rail="jis60",
                                                      wheel_radius=0.43)), tmp_path / "g.png")
    run = dict(derailed=True, status=1, mode="jumping", wheel=3, time_s=1.4,
               max_q_over_p=2.0, max_q_over_p_15ms=1.8, max_unloading=1.0, mode_load=0.0,
               max_lift_m=0.05, max_y_wr_m=0.02, rocking=True, side_lift_m=0.06, wall_s=0.8)
    pts = []
    for f, lim in ((0.5, 0.37), (1.0, 0.16), (1.5, 0.13), (2.0, 0.07), (3.0, 0.06)):
        runs = [CurveRun(frequency_hz=f, amplitude_m=a, **{**run, "derailed": a >= lim})
                for a in (0.5, 1.0, lim, lim - 0.001)]
        pts.append(CurvePoint(frequency_hz=f, limit_amplitude_m=lim, mode="jumping", wheel=3,
                              rocking=f > 1.0, non_monotonic=f == 1.0, method="margin",
                              runs=runs))
    other = [CurvePoint(**{**p.to_dict(), "limit_amplitude_m": p.limit_amplitude_m * 0.8,
                           "runs": []}) for p in pts]
    curve.limit_curve_figure(pts, tmp_path / "c.png", others={"3dof": other},
                               title="derailment limit: shinkansen car, its own wheel on "
                                     "jis60 rail, artificial wave, 200 km/h, 39dof")
    _check(drawn)


def test_compared_curves_each_in_its_colour_and_a_lone_point_drawn(drawn, tmp_path):
    """--compare: every curve in a colour of its own (not all grey), a one-frequency curve
    drawn with a marker and an axis wider than its one point; a compared curve far above the
    others is named at the top edge when the axis is set to them (the paper's Fig. 14)."""
    from matplotlib.colors import to_hex

    from derail.studies.engine.points import CurvePoint

    def pt(f, lim, mono=False):
        return CurvePoint(frequency_hz=f, limit_amplitude_m=lim, mode="jumping", wheel=3,
                          rocking=False, non_monotonic=mono, method="margin", runs=[])

    one = [pt(1.5, 0.13, mono=True)]
    curve.limit_curve_figure(one, tmp_path / "a.png", others={
        "b": [pt(1.5, 0.12)], "c": [pt(1.0, 0.9), pt(1.5, 0.1)]}, top_m=0.3)
    (fig,) = drawn
    ax = fig.axes[0]
    lo, hi = ax.get_xlim()
    assert hi - lo >= 0.9
    colours = {ln.get_label(): to_hex(ln.get_color()) for ln in ax.get_lines()}
    assert len({colours["b"], colours["c"], colours["derailment limit (this run)"]}) == 3
    assert any("c: 900 mm" in t.get_text() for t in ax.texts)
    labels = ax.get_legend_handles_labels()[1]
    assert any(lab.startswith("non-monotonic:") for lab in labels)
    _check(drawn)
