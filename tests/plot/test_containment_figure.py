"""The containment study's figure: every label inside it, a containment limit the bracket did
not reach marked at the top edge."""

import math

from derail.plot import containment_figure as cf

from .figure_text import _check, text_problems  # noqa: F401


def test_both_limits_per_device(drawn, tmp_path):
    def pts(values):
        return [{"frequency_hz": f, "limit_amplitude_m": a} for f, a in values]

    curves = {("none", "derailment"): pts([(1.0, 0.17), (2.0, 0.08)]),
              ("none", "containment"): pts([(1.0, 0.30), (2.0, 0.08)]),
              ("guides", "derailment"): pts([(1.0, 0.17), (2.0, 0.08)]),
              ("guides", "containment"): pts([(1.0, math.nan), (2.0, 0.23)])}
    path = cf.containment_figure(curves, tmp_path / "c.png",
                                 title="derailment and containment limits")
    assert path.exists()
    labels = drawn[0].axes[0].get_legend_handles_labels()[1]
    assert "guides: containment not reached" in labels and "none: derailment limit" in labels
    _check(drawn)
