"""The run figure: readable text."""

import pytest

from derail.plot import run_figure as run

from .figure_text import _check, colour_of, other_colours, text_problems  # noqa: F401


@pytest.mark.slow
def test_run_figure(drawn, tmp_path):
    from derail.run.simulate import simulate

    run.trajectory_figure(simulate("artificial_wave", duration_s=1.0), tmp_path / "r.png")
    _check(drawn)


@pytest.mark.slow
def test_a_derailment_figure_says_what_ran_and_marks_it_apart(drawn, tmp_path):
    """A run past its derailment with the speed set from outside: the title gives the speed
    that ran, in two lines; the derailment's mark has a colour no other line has; the
    wheelsets moving as one in the offset panel are each seen; every wheel panel names its
    wheelset."""
    from derail.run.simulate import simulate

    res = simulate({"name": "wave", "speed_kmh": 300.0, "duration": 4.0,
                    "excitation": {"lateral": {"type": "artificial", "amplitude": 0.2,
                                               "frequency": 1.5, "t_start": 0.0}},
                    "solver": {"after_derailment": 1.0}})
    assert res.derailed
    run.trajectory_figure(res, tmp_path / "d.png")
    (fig,) = drawn
    title = fig.texts[0].get_text()
    assert "300 km/h" in title and "200 km/h" not in title and title.count("\n") == 1
    assert colour_of(fig, "derailment").isdisjoint(other_colours(fig, "derailment"))
    for ax in fig.axes:
        labels = [ln.get_label() for ln in ax.get_lines()]
        if any(lab.endswith(("right", "left")) for lab in labels):
            assert any(lab.startswith("wheelset ") for lab in labels), labels
    _check(drawn)


@pytest.mark.slow
def test_a_second_time_axis_on_the_papers_time(drawn, tmp_path):
    """The Kobe figures carry the paper's time axis on top (the report compares times on it):
    a tick at t on the bottom is t - offset on the top, and the labels stay readable."""
    from derail.run.simulate import simulate

    run.trajectory_figure(simulate("artificial_wave", duration_s=1.0), tmp_path / "r.png",
                          paper_axis_s=3.0)
    (fig,) = drawn
    top = [a for a in fig.axes[0].child_axes]
    assert top and "paper's axis" in top[0].get_xlabel()
    assert top[0]._functions[0](8.6) == pytest.approx(5.6)
    _check(drawn)


def test_a_curves_transitions_are_shaded_once_labelled():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    run.mark_transitions(ax, {"curve": {"transitions_s": [[1.5, 5.7], [11.2, 15.4]]}})
    run.mark_transitions(ax, {})  # straight track, or a curve's body only: nothing
    spans = ax.patches
    assert len(spans) == 2
    assert [p.get_label() for p in spans][0] == "curve's transition"
    assert [h.get_label() for h in ax.get_legend_handles_labels()[0]] == [
        "curve's transition"]  # one legend entry
    plt.close(fig)
