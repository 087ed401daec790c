"""The profile generators (derail.contact.shapes) against the standards' dimensions: the S1002
flange 28 mm high (EN 13715), the Shinkansen wheel's 30 mm, rails symmetric about their
centre line."""

import numpy as np
import pytest

from derail.contact import shapes


@pytest.mark.parametrize("name, height_mm", [("s1002", 28.0), ("shinkansen", 30.0)])
def test_a_wheel_flange_is_as_high_as_the_standard_says(name, height_mm):
    y, z = shapes.GENERATORS[name]()
    assert shapes.KINDS[name] == "wheel"
    assert -z.min() == pytest.approx(height_mm, abs=0.05)


@pytest.mark.parametrize("name", ["uic60", "jis60"])
def test_a_rail_head_is_symmetric_about_its_centre_line(name):
    y, z = shapes.GENERATORS[name]()
    assert shapes.KINDS[name] == "rail" and np.all(np.diff(y) > 0)
    np.testing.assert_allclose(np.interp(-y[::-1], y, z), z[::-1], atol=1e-6)
    assert z.max() == pytest.approx(0.0, abs=1e-9)  # the crown at z = 0
