"""The plane models' spring law (derail.kernels.plane): linear, then the stopper's stiffness
past its gap and the stiff end past its travel, odd in the extension."""

import pytest

from derail.kernels.plane import spring_force


def test_a_spring_with_a_stopper_by_hand():
    k, c, gap, k2, gap2, k3 = 1e5, 1e3, 0.02, 1e6, 0.04, 1e8
    assert spring_force(k, c, 0.01, 0.1, gap, k2, gap2, k3) == pytest.approx(1e3 + 1e2)
    assert spring_force(k, 0.0, 0.03, 0.0, gap, k2, gap2, k3) == pytest.approx(
        k * 0.03 + k2 * 0.01)
    assert spring_force(k, 0.0, 0.05, 0.0, gap, k2, gap2, k3) == pytest.approx(
        k * 0.05 + k2 * 0.03 + k3 * 0.01)
    assert spring_force(k, 0.0, -0.05, 0.0, gap, k2, gap2, k3) == pytest.approx(
        -spring_force(k, 0.0, 0.05, 0.0, gap, k2, gap2, k3))
