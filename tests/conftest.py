"""Test set-up: private Numba and table caches, and the reference data kept in the repository
(tests/reference, data/records: a clone holds everything the tests need)."""

import os
import shutil
import tempfile
from pathlib import Path

# before numba is imported anywhere. A fresh compiled-code cache for every run (CI, the
# README's command), or the one DERAIL_TEST_NUMBA_CACHE names (tasks.py test --fast, a
# developer's loop: derail.kernels._cache keys its folders by the kernels' source, so edited
# kernels compile afresh there too). Both under one temporary folder, removed when the
# session ends (they must exist before pytest's tmp_path_factory does)
SCRATCH = Path(tempfile.mkdtemp(prefix="derail-test-"))
os.environ["NUMBA_CACHE_DIR"] = (os.environ.get("DERAIL_TEST_NUMBA_CACHE")
                                 or str(SCRATCH / "numba"))
os.environ["DERAIL_CACHE_DIR"] = str(SCRATCH / "tables")

import pytest  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "tests" / "reference"
RECORDS = ROOT / "data" / "records"


@pytest.fixture(scope="session")
def reference_data() -> Path:
    """The validation files (provenance and licences in tests/reference/README.md)."""
    assert REFERENCE.is_dir(), f"{REFERENCE} is part of the repository"
    return REFERENCE


@pytest.fixture(scope="session")
def records() -> Path:
    """The earthquake records (data/records, with their README)."""
    return RECORDS


def pytest_sessionfinish(session, exitstatus):
    """Leave nothing in the system's temporary folder: the session's caches go with it."""
    shutil.rmtree(SCRATCH, ignore_errors=True)
