"""The scenario's tables of what a wheel meets after its derailment (``derail.track.
containment``): defaults with their sources, and bad values named with what was expected."""

import pytest

from derail.errors import InputError
from derail.run.scenario import load_scenario
from derail.track.off_rail import Bed, Guides


def test_the_defaults_fit_the_geometry_they_describe():
    """The bed lies below the flange's reach (the wheel must drop to meet it), the guide
    clears the rail top in running and reaches below it once a wheel is on the bed, and its
    gap exceeds the 0.09 m a wheelset moves before a wheel drops off its rail's field edge."""
    bed, g = Bed(), Guides()
    assert 0.03 < bed.depth < 0.4 and 0.0 <= bed.friction <= 1.0
    assert 0.0 < g.clearance < bed.depth - 0.03
    assert g.gap > 0.09 and not g.enabled


def test_bad_containment_inputs_are_named():
    with pytest.raises(InputError, match=r"track.bed.depth must be a number > 0"):
        load_scenario({"track": {"bed": {"depth": -0.1}}})
    with pytest.raises(InputError, match=r"\[guides\] has unknown keys \['gapp'\]"):
        load_scenario({"guides": {"gapp": 0.1}})
    with pytest.raises(InputError, match=r"solver.after_derailment must be >= 0"):
        load_scenario({"solver": {"after_derailment": -1.0}})
    with pytest.raises(InputError, match=r"guides.enabled must be true or false"):
        load_scenario({"guides": {"enabled": "yes"}})
    with pytest.raises(InputError, match=r"guides.gap must exceed 0.09 m"):  # never touched
        load_scenario({"guides": {"enabled": True, "gap": 0.05}})
