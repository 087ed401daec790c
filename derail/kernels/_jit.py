"""The one place that owns the Numba decorator options and where compiled code is cached.

``cache=True`` keeps compiled code between runs. Numba checks a cached function against its
own source file only, not against the files of the functions it calls and has compiled in:
an edit of ``fastsim.py`` leaves the cached run loop of ``vehicle.py`` with the old FASTSIM,
and after an update a run would silently compute with the old kernels (measured: after
issue 13 changed the FASTSIM march, a warm ``derail limit-curve`` on the old cache still
spent the old march's 36 s in its runs, not the new one's 26 s). So the
cache goes into a folder named by a digest of every kernel module's source and the Numba
version (``KERNEL_DIGEST``): under NUMBA_CACHE_DIR when it is set, else in this package's
``__pycache__`` (or the user's cache folder where that is not writable). Changed kernels
compile afresh; a folder of an older version is simply no longer read.

``nogil=True`` lets sweeps run kernels in threads. ``fastmath`` stays off: archived results
must not depend on reassociation, and the NaN checks that report divergence must keep
working. ``no_cfunc_wrapper``: no kernel is used as a first-class function value, so the
C-callable wrapper Numba builds by default for every function is never called; not building
it takes about 1 s off a cold start (13.1-13.5 s against 14.0-14.7 s, three pairs
alternated, benchmarks/RESULTS.md).
"""

import hashlib
import os
from pathlib import Path

import numba
from numba import njit


def _kernel_digest() -> str:
    """sha256 of the Numba version and every kernel module's name and source, 16 hex digits."""
    h = hashlib.sha256(numba.__version__.encode())
    for p in sorted(Path(__file__).resolve().parent.glob("*.py")):
        h.update(p.name.encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


KERNEL_DIGEST = _kernel_digest()


def _cache_base() -> Path:
    if numba.config.CACHE_DIR:
        return Path(numba.config.CACHE_DIR)
    here = Path(__file__).resolve().parent
    if os.access(here, os.W_OK):
        return here / "__pycache__"
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "derail" / "numba"


# read by each cached dispatcher when it is decorated, so it is set before any kernel exists
numba.config.CACHE_DIR = str(_cache_base() / f"derail-{KERNEL_DIGEST}")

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
    right-hand side took the cold start from 14 to 19 s: the rest keeps its calls."""
    return njit(inline="always", **JIT_OPTIONS)(fn)
