"""The figure checks themselves (they must see what they look for) and the atomic write of
a figure."""

import numpy as np
import pytest

from .figure_text import _check, text_problems  # noqa: F401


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


def test_a_figure_is_written_whole_or_the_old_one_kept(tmp_path, monkeypatch):
    from derail.plot.canvas import _plt, _save

    fig, ax = _plt().subplots()
    ax.plot([0, 1], [0, 1])
    path = _save(fig, tmp_path / "f.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    before = path.read_bytes()

    def broken(*args, **kw):
        raise RuntimeError("the renderer failed")

    monkeypatch.setattr(fig, "savefig", broken)
    with pytest.raises(RuntimeError):
        _save(fig, path)
    assert path.read_bytes() == before and not list(tmp_path.glob("*.tmp"))
