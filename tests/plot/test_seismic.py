"""The record-limit, safety-diagram and tornado figures: readable text, the record's
response panels."""

import pytest

from derail.plot import seismic

from .figure_text import _check, text_problems  # noqa: F401


def test_tornado_figure(drawn, tmp_path):
    res = {"frequency_hz": 1.5, "base_limit_m": 0.13,
           "parameters": {"car_body.cg_height": {"0.8": 0.15, "1.25": 0.11},
                          "lateral_damper.damping": {"0.5": 0.12, "2": 0.14}},
           "base_values": {"car_body.cg_height": 1.7, "lateral_damper.damping": 3e4}}
    seismic.tornado_figure(res, tmp_path / "t.png")
    _check(drawn)


def _scale_points():
    from derail.studies.engine.points import ScalePoint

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
def test_record_limit_figure_with_the_vehicle_response(drawn, tmp_path):
    from derail.run.scenario import SCENARIO_DIR
    from derail.run.simulate import simulate
    from derail.track import excitation as ex

    rec = ex.process_record(ex.read_record(SCENARIO_DIR.parent / "records" / "kobe_kjma_rsn1106"
                                           / "RSN1106_KOBE_KJM000.AT2"), highpass_hz=0.05)
    run = simulate("artificial_wave", duration_s=2.0)
    pts = _scale_points()[:2]
    seismic.record_limit_figure(rec, pts, tmp_path / "r.png",
                                responses={1: (run, 6), -1: (run, 7)},
                                title="RSN1106_KOBE_KJM000.AT2: critical run, the derailing "
                                      "wheel's response")
    _check(drawn)
    assert len(drawn[0].axes) == 16  # input, y_wr, lift, load per polarity, and its zoom


def test_a_mirror_image_is_not_drawn_as_a_run_of_its_own(drawn, tmp_path):
    """The other polarity of a mirror-symmetric car is its original's mirror image, not a
    run: the record figure has the original's columns only and says so; the safety diagram
    one line per quantity, named for both polarities."""
    import dataclasses

    from derail.run.scenario import SCENARIO_DIR
    from derail.studies.records.record_limit import mirrored
    from derail.track import excitation as ex

    rec = ex.process_record(ex.read_record(SCENARIO_DIR.parent / "records" / "kobe_kjma_rsn1106"
                                           / "RSN1106_KOBE_KJM000.AT2"), highpass_hz=0.05)
    first = [p for p in _scale_points() if p.polarity == -1]
    pts = [q for p in first for q in (dataclasses.replace(p, runs=[]),
                                      mirrored(dataclasses.replace(p, runs=[])))]
    seismic.record_limit_figure(rec, pts[:2], tmp_path / "r.png")
    seismic.safety_diagram_figure(pts, tmp_path / "s.png")
    rfig, sfig = drawn
    assert len(rfig.axes) == 2  # polarity -1 and its zoom
    assert "(polarity +1: its mirror image)" in rfig.axes[0].get_title()
    labels = sfig.axes[0].get_legend_handles_labels()[1]
    assert labels[0] == "polarity -1 (and +1, its mirror image)" and len(labels) == 2
    assert len(sfig.axes[1].get_lines()) == 2
    _check(drawn)
