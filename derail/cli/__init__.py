"""Command line: ``derail --help``. One module per command, named after it (``inputs`` and
``runs`` hold the small commands of inputs and of a run), each registering its commands on the
one ``app`` by its decorator when imported (in the order ``--help`` lists them); heavy modules
are imported inside the commands, so that ``--help`` starts fast and never compiles a
kernel.

This package's own import is light: the console script imports it, then calls ``main``,
which loads the commands inside its Ctrl-C handling (a Ctrl-C at any moment of a command's
life, its start-up included, exits 130 with one line)."""

from __future__ import annotations

import os
import sys


def _load():
    # isort: off
    from . import (inputs, runs, limit_curve, mounting, containment, uncertainty,  # noqa: F401, I001
                   calibrate, paper, records, sensitivity, modes)
    # isort: on
    from . import _app

    return _app


def main() -> None:
    try:
        app_module = _load()
    except KeyboardInterrupt:  # nothing has started yet: nothing to close or keep
        print("interrupted", file=sys.stderr, flush=True)
        sys.stdout.flush()
        os._exit(130)  # not through finalization, where a second signal would kill it
    app_module.main()


def __getattr__(name):  # PEP 562: ``derail.cli.app`` loads the commands
    if name == "app":
        return _load().app
    raise AttributeError(f"module 'derail.cli' has no attribute {name!r}")


__all__ = ["app", "main"]
