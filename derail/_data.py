"""Where the package's data lives: the top-level ``data/`` of the repository, which the wheel
ships as the package ``derail.data`` (pyproject.toml maps one onto the other), so a checkout,
an editable install and an installed wheel read the same files through
``importlib.resources``."""

from importlib.resources import files
from pathlib import Path

#: the data folder (profiles, vehicles, materials, scenarios, records); a wheel is installed
#: unpacked, so it is a folder on disk
DATA = Path(str(files("derail.data")))
#: the documentation pages (docs/ of the repository, ``derail.docs`` in a wheel)
DOCS = Path(str(files("derail.docs")))
