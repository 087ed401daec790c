"""The containment study's figure: every label inside it, a containment limit the bracket did
not reach marked at the top edge."""

import math

from derail.plot import containment_figure as cf

from .figure_text import _check, text_problems  # noqa: F401


def test_both_limits_per_device(drawn, tmp_path):
    """The guides' derailment curve (the car's own) drawn once under both names; a point
    contained up to its search's top (680 mm at 1 Hz, 260 mm at 2 Hz for two devices) is an
    arrow at that top, not at the axis' edge, and two devices' arrows stand apart."""
    def pts(values, tops=()):
        tops = dict(tops)
        return [{"frequency_hz": f, "limit_amplitude_m": a,
                 "contained_to_m": tops.get(f, math.nan)} for f, a in values]

    der = pts([(1.0, 0.17), (2.0, 0.065)])
    curves = {("none", "derailment"): der,
              ("none", "containment"): pts([(1.0, 0.30), (2.0, math.nan)], [(2.0, 0.26)]),
              ("guides", "derailment"): der,
              ("guides", "containment"): pts([(1.0, math.nan), (2.0, math.nan)],
                                             [(1.0, 0.68), (2.0, 0.26)])}
    path = cf.containment_figure(curves, tmp_path / "c.png",
                                 title="derailment and containment limits")
    assert path.exists()
    ax = drawn[0].axes[0]
    labels = ax.get_legend_handles_labels()[1]
    assert "none, guides: derailment limit" in labels
    assert "guides: contained up to the search's top" in labels
    arrows = [c.get_offsets() for c in ax.collections]
    heights = sorted(round(float(y)) for o in arrows for y in o[:, 1])
    assert heights == [260, 260, 680]
    xs = {round(float(x), 3) for o in arrows for x, y in o if round(float(y)) == 260}
    assert len(xs) == 2
    _check(drawn)
