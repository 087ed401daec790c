"""Command line: ``derail --help``. One module per group of commands, each registering its
commands on the one ``app`` when imported (in the order ``--help`` lists them); heavy modules
are imported inside the commands, so that ``--help`` starts fast and never compiles a
kernel."""

# isort: off
from . import inputs, runs, curves, bands, reports, linear  # noqa: F401  (they register commands)
# isort: on
from ._app import app, main

__all__ = ["app", "main"]
