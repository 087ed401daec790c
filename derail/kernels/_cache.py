"""Where Numba caches derail's compiled kernels: one folder per version of their source.

Numba checks a cached function against its own source file only, not against the files of
the functions it has compiled in. After an edit of ``kernels/fastsim.py`` (or an update of
derail) the cached run loop of ``kernels/train.py`` would keep the old FASTSIM and a run
would silently compute with the old kernels. So the cache folder is named by a digest of
every kernel module's source: changed kernels compile afresh, and the folder of an older
version is no longer read (``tests/kernels/test_cache.py``). Numba's own index already refuses
entries written by another Numba version.

The folder is derail's own: ``install()`` (run by ``_jit`` before the first
kernel is decorated, never by ``import derail``) puts a cache locator first in Numba's list
that answers for the files of ``derail/kernels`` alone, so the process's environment and
every other library's cached functions stay as they were. The folder goes under Numba's
cache folder when one is set (NUMBA_CACHE_DIR), else into the kernels' ``__pycache__``, or
the user's cache folder where that is not writable.
"""

import functools
import hashlib
import os
from pathlib import Path

KERNELS = Path(__file__).resolve().parent


@functools.cache
def kernel_digest() -> str:
    """The digest of every kernel module's name and source (16 hex digits), once a process:
    the cache's own key, over the files of this folder alone (the kernels import nothing of
    derail's upper layers, ``derail.provenance`` included)."""
    h = hashlib.sha256()
    for p in sorted(KERNELS.glob("*.py")):
        for part in (p.name.encode(), p.read_bytes()):
            h.update(len(part).to_bytes(8, "little"))
            h.update(part)
    return h.hexdigest()[:16]


def folder_name() -> str:
    """This version's folder name, ``derail-<digest>``."""
    return f"derail-{kernel_digest()}"


def cache_dir(base: str | None) -> str:
    """This version's folder under ``base`` (kept as it is if it is that folder already)."""
    if base:
        b = Path(base)
        return str(b if b.name == folder_name() else b / folder_name())
    if os.access(KERNELS, os.W_OK):
        return str(KERNELS / "__pycache__" / folder_name())
    user = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return str(user / "derail" / "numba" / folder_name())


def numba_base() -> str | None:
    """Numba's own cache folder setting: its config once Numba is imported (it reads
    NUMBA_CACHE_DIR then), else the variable."""
    import sys

    config = getattr(sys.modules.get("numba"), "config", None)
    if config is not None:
        return config.CACHE_DIR or None
    return os.environ.get("NUMBA_CACHE_DIR") or None


def folder() -> str:
    """The folder this process caches derail's kernels in."""
    return cache_dir(numba_base())


def _locator_class():
    from numba.core.caching import _CacheLocator, _SourceFileBackedLocatorMixin

    class KernelCacheLocator(_SourceFileBackedLocatorMixin, _CacheLocator):
        """derail's kernels in this version's folder; any other file: not ours (None)."""

        def __init__(self, py_func, py_file):
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno
            self._cache_path = os.path.join(folder(),
                                            self.get_suitable_cache_subpath(py_file))

        def get_cache_path(self):
            return self._cache_path

        @classmethod
        def from_function(cls, py_func, py_file):
            try:
                ours = Path(py_file).resolve().parent == KERNELS
            except (OSError, ValueError):
                ours = False
            return super().from_function(py_func, py_file) if ours else None

    return KernelCacheLocator


def install() -> None:
    """Put derail's locator first in Numba's list (once; before the kernels are decorated)."""
    from numba.core.caching import CompileResultCacheImpl

    classes = CompileResultCacheImpl._locator_classes
    if not any(getattr(c, "__name__", "") == "KernelCacheLocator" for c in classes):
        CompileResultCacheImpl._locator_classes = [_locator_class(), *classes]


def has_compiled(stem: str = "train") -> bool:
    """True when this version's cache folder holds compiled code of ``kernels/<stem>.py``
    (False on the first run after an install or an edit of a kernel: it will compile)."""
    if os.environ.get("NUMBA_DISABLE_JIT", "0") == "1":
        return True
    return any(Path(folder()).rglob(f"{stem}.*.nbi"))
