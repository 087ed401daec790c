"""The ``derail`` application: its options (--version, --debug) and the entry point that
turns an unforeseen error into one line."""

from __future__ import annotations

import sys
import time
from typing import Annotated

import typer

app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                  pretty_exceptions_enable=False,
                  help="Railway vehicles on shaking tracks, to the derailment. SI units.")
_DEBUG = {"on": False}
#: when the command line started (this module is among the first it imports): the time a
#: command reports includes start-up and compilation from here
STARTED = time.perf_counter()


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


#: commands that evaluate a kernel a handful of times: their process runs the kernels' Python
#: source as it is (NUMBA_DISABLE_JIT=1, the same code and numbers, tests/system/test_nojit.py).
#: Importing Numba and loading a compiled kernel costs more than a second; one patch by the
#: interpreted FASTSIM takes milliseconds.
PLAIN_KERNEL_COMMANDS = ("creep",)


def _command(argv) -> str | None:
    return next((a for a in argv[1:] if not a.startswith("-")), None)


_TERMINATED = {"on": False}
#: set once a command has said what its Ctrl-C kept (derail.cli.util.command_errors)
INTERRUPT_SAID = {"on": False}


def _interrupt(signum, frame) -> None:
    """Ctrl-C: KeyboardInterrupt, as Python's own handler, and noted (an extension module
    whose import it interrupts turns it into ImportError)."""
    _SIGNALLED["on"] = True
    raise KeyboardInterrupt


#: set once SIGINT or SIGTERM arrived
_SIGNALLED = {"on": False}


def _terminate(signum, frame) -> None:
    """SIGTERM ends a command as Ctrl-C does (runs in flight stopped and never counted,
    finished points kept, the same message), then exits 143."""
    _TERMINATED["on"] = True
    _SIGNALLED["on"] = True
    raise KeyboardInterrupt


def _one_line_warnings() -> None:
    """A plausibility warning on the command line is one line on stderr, once per value."""
    import warnings

    from derail.errors import PlausibilityWarning

    said = set()

    def show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, PlausibilityWarning):
            if str(message) not in said:
                said.add(str(message))
                from .flags import as_flags

                typer.echo(f"warning: {as_flags(str(message))}", err=True)
            return
        default(message, category, filename, lineno, file, line)

    default = warnings.showwarning
    warnings.showwarning = show
    warnings.simplefilter("always", PlausibilityWarning)


def _exit_interrupted() -> None:
    """Exit 130 (143 on SIGTERM) once the command has said what it kept. Not through the
    interpreter's finalization: a Ctrl-C that interrupted an import could still end the
    process by the signal there (return code -2 instead of 130, measured). The command has
    closed its files, its lock and its cluster by now; only the streams need flushing."""
    import os

    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(143 if _TERMINATED["on"] else 130)


def main() -> None:
    import signal

    if _command(sys.argv) in PLAIN_KERNEL_COMMANDS and "numba" not in sys.modules:
        import os

        os.environ.setdefault("NUMBA_DISABLE_JIT", "1")
    signal.signal(signal.SIGTERM, _terminate)
    # Ctrl-C is noted as it raises KeyboardInterrupt; a SIGINT the parent chose to ignore (a
    # script's background job) stays ignored, as POSIX has it
    if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:
        signal.signal(signal.SIGINT, _interrupt)
    _one_line_warnings()
    try:
        app()
    except SystemExit as exc:
        if exc.code == 130 and not INTERRUPT_SAID["on"]:
            # a Ctrl-C that typer turned into exit 130 before a command could say anything
            typer.echo("interrupted", err=True)
        if exc.code == 130:
            _exit_interrupted()
        # the command is over, its outputs complete and said: a signal now (the interpreter
        # closing down) has nothing left to stop, and would end the process by the signal,
        # without a word (-15 seen by a parent, measured)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        raise
    except KeyboardInterrupt:
        typer.echo("interrupted", err=True)
        _exit_interrupted()
    except Exception as exc:  # an error we did not foresee: one line, the traceback on ask
        if _SIGNALLED["on"] and not _DEBUG["on"]:  # a signal turned into another error (an
            typer.echo("interrupted", err=True)     # import it cut short: ImportError)
            _exit_interrupted()
        if _DEBUG["on"]:
            raise
        typer.echo(f"error: unexpected {type(exc).__name__}: {exc} (rerun with derail --debug "
                   "... for the traceback, and please report it)", err=True)
        sys.exit(1)
