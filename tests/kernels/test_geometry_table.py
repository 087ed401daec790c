"""The contact tables' look-up (derail.kernels.geometry_table): position and weight on the
uniform grid, clamped with a status, and linear interpolation exact on a linear field."""

import math

import numpy as np
import pytest

from derail.kernels import layout as L
from derail.kernels.geometry_table import table_position, table_value


def test_position_and_weight_on_the_grid():
    i, w, st = table_position(0.25, 0.0, 0.1, 11)
    assert (i, st) == (2, L.TABLE_OK) and w == pytest.approx(0.5)
    assert table_position(-0.1, 0.0, 0.1, 11)[2] == L.TABLE_BELOW
    assert table_position(math.nan, 0.0, 0.1, 11)[2] == L.TABLE_BELOW
    assert table_position(2.0, 0.0, 0.1, 11) == (9, 1.0, L.TABLE_ABOVE)


def test_a_linear_field_is_interpolated_exactly():
    y = np.linspace(0.0, 1.0, 11)
    table = np.zeros((2, 3, 11))
    table[1, 2] = 3.0 * y - 1.0
    for x in (0.0, 0.33, 0.71, 0.999):
        i, w, _ = table_position(x, 0.0, 0.1, 11)
        assert table_value(table, 1, 2, i, w) == pytest.approx(3.0 * x - 1.0)
