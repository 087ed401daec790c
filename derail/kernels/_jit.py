"""The one place that owns the Numba decorator options.

``cache=True`` keeps compiled code between runs, in a folder per version of the kernels'
source (``derail._numba_cache``, set up when the package is imported: Numba alone would not
notice an edit of a file whose functions a cached one has compiled in). ``nogil=True`` lets
sweeps run kernels in threads. ``fastmath`` stays off: archived results must not depend on
reassociation, and the NaN checks that report divergence must keep working.
``no_cfunc_wrapper``: no kernel is used as a first-class function value, so the C-callable
wrapper Numba builds by default for every function is never called; not building it takes
about 1 s off a cold start (13.1-13.5 s against 14.0-14.7 s, three pairs alternated,
benchmarks/RESULTS.md).
"""

from numba import njit

JIT_OPTIONS = {"cache": True, "nogil": True, "fastmath": False, "error_model": "numpy",
               "no_cfunc_wrapper": True}


def kernel(fn):
    """Compile ``fn`` with the project's options (identity under NUMBA_DISABLE_JIT=1)."""
    return njit(**JIT_OPTIONS)(fn)


def typed_kernel(signature):
    """``kernel`` compiled for one ``signature`` only. For small helpers called with a module
    constant (a table row or field, an extrapolation rule): Numba types such an argument as
    the literal value and would compile the helper again for every constant it is called
    with (eight times each for ``sample_uniform`` and ``table_value``, 3 s of a cold start);
    with a signature the constants are passed as int64 and the helper is compiled once."""
    return njit(signature, **JIT_OPTIONS)


def inline_kernel(fn):
    """``kernel`` whose calls from other kernels are inlined into them (Numba IR level,
    ``inline="always"``). Every compiled function is a library of its own that links in, and
    optimizes and emits again, the code of everything it calls; the run loop's small helpers
    (the RK-Gill step, the derailment tests, the indices) cost a library each for nothing:
    inlined, the first run of a cold start takes 3.8-4.3 s instead of 4.6-5.0 s (three pairs
    alternated), with bitwise the same runs. In the contact chain, the patch and its
    normal-tangential solve (one call site each) are inlined into the wheel's contact: the
    right-hand side compiles in 6.0-6.1 s instead of 6.9-7.4 and the flange case runs 3-5 %
    faster (two pairs alternated; bitwise the same runs). Inlining the wheel's contact into
    the right-hand side as well, or the creep forces into the solve, compiled slower again
    (6.5-6.7 s) for no runtime gain beyond the noise, and inlining every small helper of the
    right-hand side took the cold start from 14 to 19 s: the rest keeps its calls. FASTSIM's
    march is inlined into its grid, where each call cost a reference count of the array
    (``fastsim_grid``)."""
    return njit(inline="always", **JIT_OPTIONS)(fn)
