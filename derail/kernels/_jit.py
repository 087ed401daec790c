"""The one place that owns the Numba decorator options.

``cache=True`` keeps compiled code between runs, in a folder per version of the kernels'
source (``derail.kernels._cache``, installed below before any kernel exists: Numba alone would
not notice an edit of a file whose functions a cached one has compiled in). ``nogil=True`` lets
sweeps run kernels in threads. ``fastmath`` stays off: archived results must not depend on
reassociation, and the NaN checks that report divergence must keep working.
``no_cfunc_wrapper``: no kernel is used as a first-class function value, so the C-callable
wrapper Numba builds by default for every function is never called; not building it takes
about 1 s off a cold start (13.1-13.5 s against 14.0-14.7 s, three pairs alternated,
benchmarks/RESULTS.md).
"""

import os

if os.environ.get("NUMBA_DISABLE_JIT", "0") == "1":
    # the kernels as plain Python (as Numba itself leaves them under NUMBA_DISABLE_JIT=1),
    # without importing Numba: what a one-patch command needs (``derail creep``)
    def njit(*args, **_options):
        if len(args) == 1 and callable(args[0]):
            return args[0]
        return lambda fn: fn
else:
    from numba import njit

    from derail.kernels import _cache

    _cache.install()  # before the first kernel is decorated (typed ones compile now)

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
    ``inline="always"``): a compiled function is a library of its own that links in, and
    optimizes and emits again, the code of everything it calls, so a helper with one call
    site, or one called in a loop, is cheaper inlined. Which helpers are inlined, and what
    each choice measured, is in benchmarks/RESULTS.md ("Inlined kernels")."""
    return njit(inline="always", **JIT_OPTIONS)(fn)
