"""Figures a reader can read (issue 29): no text leaves the figure and no two labels overlap.
Each figure is drawn as the CLI draws it and its text artists measured against the figure's
bounding box and against each other (matplotlib's get_window_extent)."""

import itertools

import numpy as np
import pytest

from derail.plot import curve_figure as curve
from derail.plot import input_figures as inputs
from derail.plot import mode_figures as modes
from derail.plot import mounting_figures as mounting_plot
from derail.plot import run_figure as run
from derail.plot import seismic


def text_problems(fig) -> list:
    """What is wrong with a figure's text: a label outside the figure, or two labels on top
    of each other (by more than 2 px each way)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    FigureCanvasAgg(fig)
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    box = fig.bbox
    texts = [t for t in _drawn_texts(fig) if t.get_visible() and t.get_text().strip()
             and t.get_window_extent(r).width > 0]
    out = []
    boxes = []
    for t in texts:
        b = t.get_window_extent(r)
        if b.x0 < box.x0 - 1 or b.y0 < box.y0 - 1 or b.x1 > box.x1 + 1 or b.y1 > box.y1 + 1:
            out.append(f"outside the figure: {t.get_text()!r}")
        boxes.append((t, b.padded(-2)))
    for (t1, b1), (t2, b2) in itertools.combinations(boxes, 2):
        if b1.overlaps(b2):
            out.append(f"overlap: {t1.get_text()!r} / {t2.get_text()!r}")
    return out + unreachable_legend_entries(fig)


def unreachable_legend_entries(fig) -> list:
    """Legend entries of horizontal or vertical lines that lie outside their axes' view:
    a reader looks for the line and cannot find it (issue 36: the overturning roll listed on
    a roll axis that never reaches it)."""
    out = []
    for ax in fig.axes:
        lo_y, hi_y = sorted(ax.get_ylim())
        lo_x, hi_x = sorted(ax.get_xlim())
        for line in ax.get_lines():
            label = line.get_label()
            if label.startswith("_"):
                continue
            x, y = np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)
            if line.get_transform() != ax.transData:  # axhline/axvline: blended transforms
                tx = line.get_transform()
                if tx.contains_branch_seperately(ax.transData)[1] and y.size and (
                        y[0] < lo_y or y[0] > hi_y):
                    out.append(f"legend entry off the axis: {label!r} at y = {y[0]:g}")
                elif tx.contains_branch_seperately(ax.transData)[0] and x.size and (
                        x[0] < lo_x or x[0] > hi_x):
                    out.append(f"legend entry off the axis: {label!r} at x = {x[0]:g}")
    return out


def _drawn_texts(fig):
    """The text artists a figure draws: its own texts, and per axes the titles, axis labels,
    annotations, legend and the tick labels of the ticks inside the view (matplotlib keeps
    labels of ticks outside it, which it does not draw)."""
    out = list(fig.texts)  # the suptitle among them
    for legend in fig.legends:
        out += legend.get_texts()
    for ax in fig.axes:
        out += [ax.title, ax._left_title, ax._right_title, ax.xaxis.label, ax.yaxis.label]
        out += ax.texts
        if ax.get_legend() is not None:
            out += ax.get_legend().get_texts()
        for axis in (ax.xaxis, ax.yaxis):
            if not axis.get_visible():
                continue
            for tick in axis._update_ticks():
                out += [lab for lab, on in ((tick.label1, tick.label1.get_visible()),
                                            (tick.label2, tick.label2.get_visible())) if on]
    return list({id(t): t for t in out}.values())


@pytest.fixture
def drawn(monkeypatch, tmp_path):
    """The figures drawn in the test, kept instead of closed."""
    from derail.plot import band_figures, canvas

    figs = []
    save = canvas._save

    def keep(fig, path, dpi=110):
        figs.append(fig)
        return save(fig, path, dpi)

    for module in (inputs, run, curve, modes, mounting_plot, seismic, band_figures):
        monkeypatch.setattr(module, "_save", keep)
    return figs


def _check(figs):
    assert figs
    problems = {i: text_problems(f) for i, f in enumerate(figs)}
    assert not any(problems.values()), problems


def test_geometry_and_limit_curve_figures(drawn, tmp_path):
    from derail.contact.geometry import TrackSetup, contact_tables
    from derail.studies.points import CurvePoint, CurveRun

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


@pytest.mark.slow
def test_run_figure(drawn, tmp_path):
    from derail.run.simulate import simulate

    run.trajectory_figure(simulate("artificial_wave", duration=1.0), tmp_path / "r.png")
    _check(drawn)


def test_tornado_figure(drawn, tmp_path):
    res = {"frequency_hz": 1.5, "base_limit_m": 0.13,
           "parameters": {"car_body.cg_height": {"0.8": 0.15, "1.25": 0.11},
                          "lateral_damper.damping": {"0.5": 0.12, "2": 0.14}},
           "base_values": {"car_body.cg_height": 1.7, "lateral_damper.damping": 3e4}}
    seismic.tornado_figure(res, tmp_path / "t.png")
    _check(drawn)


def test_the_checker_sees_a_line_the_axis_never_reaches():
    from matplotlib.figure import Figure

    fig = Figure(figsize=(4, 3))
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1], label="data")
    ax.axhline(25.0, label="overturning roll 25 deg")
    ax.set_ylim(-2, 2)
    ax.legend()
    assert any("off the axis" in p for p in text_problems(fig))


def test_the_checker_sees_a_clipped_title():
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3, 2))
    ax = fig.subplots()
    ax.set_title("a title far too long for so small a figure, cut at both of its sides")
    assert any("outside" in p for p in text_problems(fig))
    ax.set_title("")
    ax.text(0.5, 0.5, "here")
    ax.text(0.5, 0.5, "here too")
    assert any("overlap" in p for p in text_problems(fig))
    assert np.isfinite(fig.dpi)


def test_record_figure(drawn, tmp_path):
    from derail.run.scenario import SCENARIO_DIR
    from derail.track import excitation as ex
    from derail.track.structure import deck_motion

    rec = ex.process_record(ex.read_record(SCENARIO_DIR.parent / "records" / "kobe_kjma_rsn1106"
                                           / "RSN1106_KOBE_KJM000.AT2"), highpass_hz=0.05)
    inputs.excitation_figure(deck_motion(rec, 0.8, 0.05), tmp_path / "e.png")
    _check(drawn)
    ax = drawn[0].axes[0]
    lo, hi = ax.get_xlim()
    assert hi - lo < 0.5 * (rec.time[-1] - rec.time[0])  # trimmed to the strong motion


def _scale_points():
    from derail.studies.points import ScalePoint

    return [ScalePoint(polarity=p, critical_scale=1.2 + 0.3 * t, safe_scale=1.1, mode="jumping",
                       rocking=False, wheel=6, time_s=8.4, period_s=t, ground_pga_m_s2=9.8,
                       deck_pgd_m=0.2, deck_pga_m_s2=12.0 - t)
            for t in (0.0, 0.5, 1.0, 1.5) for p in (1, -1)]


def test_seismic_study_figures(drawn, tmp_path):
    from derail.run.scenario import SCENARIO_DIR
    from derail.track import excitation as ex

    rec = ex.process_record(ex.read_record(SCENARIO_DIR.parent / "records" / "kobe_kjma_rsn1106"
                                           / "RSN1106_KOBE_KJM000.AT2"), highpass_hz=0.05)
    pts = _scale_points()
    seismic.record_limit_figure(rec, pts[:2], tmp_path / "r.png",
                                title="RSN1106_KOBE_KJM000.AT2: critical run")
    seismic.safety_diagram_figure(pts, tmp_path / "s.png",
                                  title="running-safety diagram: Kobe NS, 200 km/h")
    _check(drawn)


@pytest.mark.slow
def test_modes_figure(drawn, tmp_path):
    from derail.studies.modes import linear_model, natural_modes

    modes.modes_figure(natural_modes(linear_model()), tmp_path / "m.png")
    _check(drawn)


def test_irregularity_and_mounting_figures(drawn, tmp_path):
    from derail.track.irregularity import Irregularity, synthesize

    x, v, slope = synthesize("paper-lateral", 400.0, 0.25, (1.0, 100.0), 3)
    irr = Irregularity(0.25, v, np.zeros_like(v), np.zeros_like(v), slope)
    inputs.irregularity_figure(irr, {"lateral": ("paper-lateral", v)}, tmp_path / "i.png")
    t = np.linspace(0.0, 2.0, 400)
    recs = [{"time": t, "q_over_p": 0.6 * t, "contact": np.where(t > 1.0, 3, 1),
             "lateral_m": -0.004 * t, "attack_angle_rad": a, "mu": mu,
             "message": "derailed: mounting of the right wheel of wheelset 1 at 1.904 s "
                        "(flange tip over the rail crown)",
             "limit_q_over_p": 1.1 - 3 * a, "nadal_q_over_p": 0.9 if mu < 0.2 else 0.7}
            for a in (-0.03, 0.0, 0.03) for mu in (0.1, 0.25)]
    mounting_plot.mounting_figures(recs, tmp_path)
    _check(drawn)


def test_uncertainty_figures(drawn, tmp_path, monkeypatch):
    from derail.plot import band_figures
    from derail.studies.uncertainty import PAPER_POINTS, fragility

    f = [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0]
    rng = np.random.default_rng(2)
    nominal = np.array([0.37, 0.22, 0.16, 0.12, 0.13, 0.12, 0.07, 0.07, 0.06, 0.06, 0.06])
    lim = nominal * np.exp(rng.normal(0.0, 0.2, (64, len(f))))
    b = {"frequency_hz": f, "nominal_m": list(nominal), "samples": 64,
         **{f"p{q:02d}_m": list(np.percentile(lim, q, axis=0)) for q in (5, 50, 95)},
         "mode_share": {"jumping": [1.0] * 4 + [0.4] + [0.1] * 6,
                        "mounting": [0.0] * 4 + [0.6] + [0.9] * 6,
                        "overturning": [0.0] * 11},
         "fragility": [fragility(lim[:, j]) for j in range(len(f))]}
    what = "shinkansen car, 64 samples of 31 uncertain values (seed 1), 39dof, 200 km/h"
    band_figures.band_figure(b, tmp_path / "b.png", paper_points=PAPER_POINTS,
                             title=f"derailment limit, nominal and band: {what}")
    band_figures.fragility_figure(b, lim, tmp_path / "f.png", frequencies=[1.0, 1.5, 2.5],
                                  title=f"fragility: {what}")
    pts = [figures_point(fq, a) for fq, a in zip(f, nominal, strict=True)]
    curve.limit_curve_figure(pts, tmp_path / "c.png", paper_points=PAPER_POINTS,
                               title="derailment limit: 39-DOF model, guard, 9DOF and 3DOF")
    _check(drawn)


def figures_point(f, lim):
    from derail.studies.points import CurvePoint

    return CurvePoint(frequency_hz=f, limit_amplitude_m=lim, mode="mounting", wheel=2,
                      rocking=False, non_monotonic=False, method="margin")


@pytest.mark.slow
def test_record_limit_figure_with_the_vehicle_response(drawn, tmp_path):
    from derail.run.scenario import SCENARIO_DIR
    from derail.run.simulate import simulate
    from derail.track import excitation as ex

    rec = ex.process_record(ex.read_record(SCENARIO_DIR.parent / "records" / "kobe_kjma_rsn1106"
                                           / "RSN1106_KOBE_KJM000.AT2"), highpass_hz=0.05)
    run = simulate("artificial_wave", duration=2.0)
    pts = _scale_points()[:2]
    seismic.record_limit_figure(rec, pts, tmp_path / "r.png",
                                responses={1: (run, 6), -1: (run, 7)},
                                title="RSN1106_KOBE_KJM000.AT2: critical run, the derailing "
                                      "wheel's response")
    _check(drawn)
    assert len(drawn[0].axes) == 16  # input, y_wr, lift, load per polarity, and its zoom
