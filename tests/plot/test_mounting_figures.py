"""The irregularity and mounting figures: readable text."""

import numpy as np

from derail.plot import input_figures as inputs
from derail.plot import mounting_figures as mounting_plot

from .figure_text import _check, text_problems  # noqa: F401


def test_irregularity_and_mounting_figures(drawn, tmp_path):
    from derail.track.irregularity import Irregularity, synthesize

    x, v, slope = synthesize("paper-lateral", 400.0, 0.25, (1.0, 100.0), 3)
    irr = Irregularity(0.25, v, np.zeros_like(v), np.zeros_like(v), slope)
    inputs.irregularity_figure(irr, {"lateral": ("paper-lateral", v)}, tmp_path / "i.png")
    t = np.linspace(0.0, 2.0, 400)
    recs = [{"time": t, "q_over_p": (0.6 + 5 * a) * t, "contact": np.where(t > 1.0, 3, 1),
             "lateral_m": -0.004 * t, "attack_angle_rad": a, "mu": mu,
             "message": "derailed: mounting of the right wheel of wheelset 1 at 1.904 s "
                        "(flange tip over the rail crown)",
             "limit_q_over_p": 1.1 - 3 * a, "nadal_q_over_p": 0.9 if mu < 0.2 else 0.7}
            for a in (-0.03, 0.0, 0.03) for mu in (0.1, 0.25)]
    mounting_plot.mounting_figures(recs, tmp_path)
    _check(drawn)
