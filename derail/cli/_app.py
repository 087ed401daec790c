"""The ``derail`` application: its options (--version, --debug) and the entry point that
turns an unforeseen error into one line."""

from __future__ import annotations

import sys
from typing import Annotated

import typer

app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                  pretty_exceptions_enable=False,
                  help="Railway vehicles on shaking tracks, to the derailment. SI units.")
_DEBUG = {"on": False}


def _version(value: bool) -> None:
    if value:
        from derail import __version__

        typer.echo(f"derail {__version__}")
        raise typer.Exit()


@app.callback()
def _options(debug: Annotated[bool, typer.Option(
        "--debug", help="show the traceback of an unexpected error")] = False,
        version: Annotated[bool, typer.Option("--version", callback=_version, is_eager=True,
                                              help="print the version and exit")] = False,
) -> None:
    """Railway vehicles on shaking tracks, to the derailment. SI units."""
    _DEBUG["on"] = debug


def main() -> None:
    try:
        app()
    except KeyboardInterrupt:
        typer.echo("interrupted", err=True)
        sys.exit(130)
    except Exception as exc:  # an error we did not foresee: one line, the traceback on ask
        if _DEBUG["on"]:
            raise
        typer.echo(f"error: unexpected {type(exc).__name__}: {exc} (rerun with derail --debug "
                   "... for the traceback, and please report it)", err=True)
        sys.exit(1)
