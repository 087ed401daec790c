"""The natural-modes figure: readable text."""

import pytest

from derail.plot import mode_figures as modes

from .figure_text import _check, text_problems  # noqa: F401


@pytest.mark.slow
def test_modes_figure(drawn, tmp_path):
    from derail.studies.analyses.modes import linear_model, natural_modes

    modes.modes_figure(natural_modes(linear_model()), tmp_path / "m.png")
    _check(drawn)
