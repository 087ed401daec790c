"""O(1) look-up in the contact geometry tables (uniform y_wr grid).

The table is the array of ``ContactTables.kernel_array()``: [branch, field, y_wr index], with
the branch and field slots ``layout.BRANCH_*`` and ``layout.FIELD_*``; positions report
``layout.TABLE_*``.
"""

from ._jit import kernel, typed_kernel
from .layout import TABLE_ABOVE, TABLE_BELOW, TABLE_OK


@kernel
def table_position(y, y0, step, n):
    """Index i and weight w with y = y0 + (i + w) step, clamped to the table, and a status."""
    t = (y - y0) / step
    if not (t >= 0.0):  # also catches NaN
        return 0, 0.0, TABLE_BELOW
    if t >= n - 1:
        return n - 2, 1.0, TABLE_ABOVE
    i = int(t)
    return i, t - i, TABLE_OK


@typed_kernel("float64(float64[:, :, ::1], int64, int64, int64, float64)")
def table_value(table, branch, field, i, w):
    """Linear interpolation of one field at a position from ``table_position``."""
    return (1.0 - w) * table[branch, field, i] + w * table[branch, field, i + 1]
