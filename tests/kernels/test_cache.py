"""Compiled code is cached per version of the kernels (``derail.kernels._cache``): Numba
checks a cached function against its own file only, so an edit of a module whose functions it
has compiled in must not leave the old code running."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numba
import pytest

import derail
from derail.kernels import _cache as _numba_cache

SNIPPET = ("import derail.kernels.fastsim as f; print(f.__file__); "
           "print(repr(f.creep_forces(0, 0.006, 0.004, 1e5, 0.3, 8.2e10, 0.28, 2e-4, -3e-4, 0.4, "
           "10, 10)[1]))")


def _lateral_force(pkg, cache):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache), PYTHONPATH=str(pkg))
    out = subprocess.run([sys.executable, "-c", SNIPPET],
                         env=env, capture_output=True, text=True, check=True, cwd=pkg)
    where, value = out.stdout.strip().splitlines()[-2:]
    assert Path(where).resolve().is_relative_to(pkg.resolve())  # the copy, not the checkout
    return float(value)


def test_cache_folder_is_named_by_the_kernels_digest():
    from derail.kernels import fastsim

    where = Path(fastsim.creep_forces._cache._cache_path)
    assert where.parent == Path(_numba_cache.folder())
    assert where.parent.name == f"derail-{_numba_cache.kernel_digest()}"
    assert len(_numba_cache.kernel_digest()) == 16
    # under Numba's own folder when one is set (the suite sets NUMBA_CACHE_DIR)
    assert where.parent.parent == Path(numba.config.CACHE_DIR)
    here = _numba_cache.folder()
    assert _numba_cache.cache_dir(here) == here
    assert Path(_numba_cache.cache_dir("/x")) == Path("/x") / _numba_cache.folder_name()


def test_another_librarys_cache_stays_where_numba_puts_it(tmp_path, monkeypatch):
    """derail's locator answers for derail's kernels alone: a cached function of another
    module is cached by Numba's own rule, not in derail's folder."""
    import derail.kernels.fastsim  # noqa: F401  (the locator is installed)

    (tmp_path / "other_lib.py").write_text(
        "from numba import njit\n\n@njit(cache=True)\ndef twice(x):\n    return 2 * x\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    import other_lib

    assert other_lib.twice(2) == 4
    where = Path(other_lib.twice._cache._cache_path)
    assert _numba_cache.folder_name() not in where.parts
    assert where.parent == Path(numba.config.CACHE_DIR)


@pytest.mark.slow
def test_an_edited_callee_is_not_served_from_the_cache(tmp_path):
    """creep_forces (fastsim.py) compiles Kalker's coefficients (kalker.py) in. Doubling C22 in
    kalker.py alone must change the lateral force the next process computes on the same
    cache folder; without the digest Numba would load the stale creep_forces."""
    pkg = tmp_path / "pkg"
    shutil.copytree(Path(derail.__file__).resolve().parent, pkg / "derail",
                    ignore=shutil.ignore_patterns("__pycache__"))
    cache = tmp_path / "numba"
    before = _lateral_force(pkg, cache)
    assert _lateral_force(pkg, cache) == before  # a second process loads the same code
    kalker = pkg / "derail" / "kernels" / "kalker.py"
    text = kalker.read_text()
    edited = text.replace("    return out0, out1, out2\n", "    return out0, 2.0 * out1, out2\n")
    assert edited != text
    kalker.write_text(edited)
    after = _lateral_force(pkg, cache)
    assert after != before
