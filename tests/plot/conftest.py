"""The figures a test draws, kept instead of closed, for their text to be checked."""

import pytest

from derail.plot import containment_figure as containment
from derail.plot import curve_figure as curve
from derail.plot import input_figures as inputs
from derail.plot import mode_figures as modes
from derail.plot import mounting_figures as mounting_plot
from derail.plot import run_figure as run
from derail.plot import seismic
from derail.plot import train_figure as train


@pytest.fixture
def drawn(monkeypatch, tmp_path):
    """The figures drawn in the test, kept instead of closed."""
    from derail.plot import band_figures, canvas

    figs = []
    save = canvas._save

    def keep(fig, path, dpi=110):
        figs.append(fig)
        return save(fig, path, dpi)

    for module in (inputs, run, curve, modes, mounting_plot, seismic, band_figures,
                   containment, train):
        monkeypatch.setattr(module, "_save", keep)
    return figs
