"""The figures of a run's inputs: an excitation trimmed to its strong motion, readable text."""

from derail.plot import input_figures as inputs

from .figure_text import _check, text_problems  # noqa: F401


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
