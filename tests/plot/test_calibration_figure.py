"""The calibration's figure: drawn from a stand-in study, with and without an accepted car."""

import dataclasses

from derail.plot.calibration_figure import calibration_figure
from derail.studies.calibration import calibrate as cal

from ..studies.calibration.test_calibrate import _co


def test_the_figure_is_drawn_with_and_without_an_accepted_car(tmp_path):
    res = cal.calibrate(_co(tmp_path, samples=8, waves=1, wave_size=4), None)
    assert res.nearest is not None
    p = calibration_figure(res, tmp_path / "c.png", title="stand-in")
    assert p.stat().st_size > 10_000
    none = dataclasses.replace(res, accepted=(), nearest=None, accepted_extent={})
    assert calibration_figure(none, tmp_path / "n.png").stat().st_size > 10_000


def test_the_figure_says_what_it_shows(tmp_path, monkeypatch):
    """Axes named in words with units (not `kobe_scale [1]`); the spans' panel says how many
    of the values it shows, and with no accepted car explains no mark it does not draw."""
    from derail.plot import calibration_figure as cf
    from derail.plot import canvas

    figs = []
    monkeypatch.setattr(cf, "_save", lambda fig, path, dpi=110: figs.append(fig) or
                        canvas._save(fig, path, dpi))
    res = cal.calibrate(_co(tmp_path, samples=8, waves=1, wave_size=4), None)
    none = dataclasses.replace(res, accepted=(), nearest=None, accepted_extent={})
    calibration_figure(none, tmp_path / "n.png")
    ax, bx = figs[0].axes[:2]
    for label in (ax.get_xlabel(), ax.get_ylabel()):
        assert "_" not in label and label.endswith(("[mm]", "[-]")), label
    title = bx.get_title()
    assert "no car accepted" in title and "dots" not in title and "diamond" not in title
    assert f"of the {len(res.parameters)} values" in title or \
        f"the {len(res.parameters)} values" in title
