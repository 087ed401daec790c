"""Where Numba caches derail's compiled kernels: one folder per version of their source.

Numba checks a cached function against its own source file only, not against the files of
the functions it has compiled in. After an edit of ``kernels/fastsim.py`` (or an update of
derail) the cached run loop of ``kernels/dynamics.py`` would keep the old FASTSIM and a run
would silently compute with the old kernels. So the cache folder is named by a digest of
every kernel module's source: changed kernels compile afresh, and the folder of an older
version is no longer read (``tests/test_numba_cache.py``). Numba's own index already refuses
entries written by another Numba version.

``configure()`` runs when the ``derail`` package is imported, before any kernel module (and
its ``cache=True`` dispatchers) exists: the folder goes under NUMBA_CACHE_DIR when that is
set, else into the kernels' ``__pycache__``, or the user's cache folder where that is not
writable.
"""

import os
import sys
from pathlib import Path

KERNELS = Path(__file__).resolve().parent / "kernels"


def kernel_digest() -> str:
    """The digest of every kernel module's name and source (16 hex digits). Cheap (well under
    a millisecond), as it runs in every process that imports derail, Dask's workers included."""
    from derail.provenance import tree_digest

    return tree_digest(KERNELS, "*.py", recursive=False)


KERNEL_DIGEST = kernel_digest()
FOLDER = f"derail-{KERNEL_DIGEST}"


def cache_dir(base: str | None) -> str:
    """This version's folder under ``base`` (kept as it is if it is that folder already, as
    in a child process that inherited it)."""
    if base:
        b = Path(base)
        return str(b if b.name == FOLDER else b / FOLDER)
    if os.access(KERNELS, os.W_OK):
        return str(KERNELS / "__pycache__" / FOLDER)
    user = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return str(user / "derail" / "numba" / FOLDER)


def configure() -> str:
    """Point Numba's cache at this version's folder; returns it. Numba reads NUMBA_CACHE_DIR
    when it is imported, so before that the variable is set (child processes inherit it),
    and after it Numba's config itself."""
    numba = sys.modules.get("numba")
    config = getattr(numba, "config", None)
    if config is not None:
        config.CACHE_DIR = cache_dir(config.CACHE_DIR)
        return config.CACHE_DIR
    path = cache_dir(os.environ.get("NUMBA_CACHE_DIR"))
    os.environ["NUMBA_CACHE_DIR"] = path
    return path


def has_compiled(stem: str = "dynamics") -> bool:
    """True when this version's cache folder holds compiled code of ``kernels/<stem>.py``
    (False on the first run after an install or an edit of a kernel: it will compile)."""
    folder = os.environ.get("NUMBA_CACHE_DIR")
    if not folder or os.environ.get("NUMBA_DISABLE_JIT", "0") == "1":
        return True
    return any(Path(folder).rglob(f"{stem}.*.nbi"))
