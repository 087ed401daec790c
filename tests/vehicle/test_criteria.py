"""The derailment criteria (derail.vehicle.criteria) against their closed forms: Nadal's limit
and the overturning roll of a rigid body about the lower rail."""

import math

import pytest

from derail.vehicle.criteria import nadal_limit, overturning_roll


def test_nadal_at_70_degrees_and_mu_025():
    # (tan 70 - 0.25) / (1 + 0.25 tan 70) = 1.4806 (Nadal 1896, as EN 14363 uses it)
    assert nadal_limit(math.radians(70.0), 0.25) == pytest.approx(1.4806, abs=1e-4)
    assert nadal_limit(math.radians(70.0), 0.0) == pytest.approx(math.tan(math.radians(70)))
    assert nadal_limit(math.radians(70.0), 0.4) < nadal_limit(math.radians(70.0), 0.25)


def test_a_body_overturns_when_its_cg_passes_over_the_rail():
    assert overturning_roll(0.75, 0.75) == pytest.approx(math.pi / 4)
    assert overturning_roll(0.75, 1.8) == pytest.approx(math.atan(0.75 / 1.8))
