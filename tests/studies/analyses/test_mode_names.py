"""How a mode is named where a name repeats (derail.studies.analyses.mode_names): the like bodies'
signs (the roll-centre rule is tested with the car's modes in test_modes.py)."""

import numpy as np


def test_names_of_like_bodies_follow_their_signs():
    """The sign pattern of like bodies: front first, against the first that moves, 0 for one
    that keeps still (a hand-made shape of the two bogies' sway)."""
    from derail.kernels import layout as L
    from derail.studies.analyses.mode_names import _signs

    shape = np.zeros(L.N_DOF, dtype=complex)
    y1 = L.TR0 + L.TR_Q_NAMES.index("y")
    shape[y1], shape[y1 + L.TR_NQ] = -1.0, 1.0
    assert _signs(shape, "truck", "y") == "(+ -)"
    shape[y1] = 0.01
    assert _signs(shape, "truck", "y") == "(0 +)"
