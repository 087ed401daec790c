"""The run figure: readable text."""

import pytest

from derail.plot import run_figure as run

from .figure_text import _check, text_problems  # noqa: F401


@pytest.mark.slow
def test_run_figure(drawn, tmp_path):
    from derail.run.simulate import simulate

    run.trajectory_figure(simulate("artificial_wave", duration=1.0), tmp_path / "r.png")
    _check(drawn)
