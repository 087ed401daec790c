"""derail: direct simulation of railway-vehicle derailment on tracks shaken by earthquakes."""

from . import _numba_cache

__version__ = "0.3.0"

# before any kernel module is imported: compiled code is cached per version of the kernels
_numba_cache.configure()
