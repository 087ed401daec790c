"""The kernels' decorators (derail.kernels._jit): the options the package relies on (cached,
the GIL released for the sweeps' threads, IEEE arithmetic), and one compiled signature for a
typed kernel."""

import numpy as np

from derail.kernels._jit import JIT_OPTIONS, kernel, typed_kernel


def test_the_options_the_package_relies_on():
    assert JIT_OPTIONS["nogil"] is True  # threads run the loop in parallel
    assert JIT_OPTIONS["cache"] is True and JIT_OPTIONS["fastmath"] is False


def test_a_kernel_computes_as_its_python_source():
    def add(x, y):
        return x + 2.0 * y

    k = kernel(add)
    assert k(1.0, 2.0) == add(1.0, 2.0) == 5.0


def test_a_typed_kernel_takes_its_one_signature():
    @typed_kernel("float64(float64[::1], int64)")
    def at(a, i):
        return a[i]

    assert at(np.array([1.0, 2.0]), 1) == 2.0
    assert len(getattr(at, "signatures", [None])) == 1
