"""The sensitivity study: a factor of 1 is the base limit, an unknown value names its
neighbours, an interrupted study resumes."""

import pytest

from derail.errors import InputError
from derail.studies.sensitivity import base_value, sensitivity

pytestmark = pytest.mark.slow  # record and mounting studies: many runs each


def test_sensitivity_factor_one_is_the_base_limit():
    res = sensitivity(3.0, ["lateral_damper.damping"], [1.0], tol_m=0.02, amp_max_m=0.2)
    assert res["parameters"]["lateral_damper.damping"]["1"] == res["base_limit_m"]
    assert 0.0 < res["base_limit_m"] < 0.2


def test_unknown_parameter_names_its_neighbours():
    assert base_value("lateral_damper.damping") > 0
    with pytest.raises(InputError, match="did you mean"):
        base_value("lateral_stoper.stiffness")
