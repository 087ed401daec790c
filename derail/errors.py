"""Exceptions raised by the library. The CLI turns them into one-line messages and exit codes."""

from __future__ import annotations

import math
import numbers


class DerailError(Exception):
    """Base class of every error this package raises on purpose."""


class InputError(DerailError, ValueError):
    """Bad input: names the file (and line) or the parameter, the value, and what was
    expected.

    Parameters
    ----------
    message : str
        What is wrong and what was expected; a parameter in backticks (```tol_m```).
    path : str, optional
        The file it is about (the message starts with it).
    line : int, optional
        Its line.

    Examples
    --------
    >>> from derail import InputError
    >>> str(InputError("expected a number", path="car.toml", line=3))
    'car.toml:3: expected a number'
    """

    def __init__(self, message: str, *, path: str | None = None, line: int | None = None):
        self.path = path
        self.line = line
        where = ""
        if path is not None:
            where = f"{path}:{line}: " if line is not None else f"{path}: "
        super().__init__(where + message)


class OutputError(DerailError, OSError):
    """An output that could not be written (a full disk, a file-size limit, an I/O error):
    names the file and the cause; the previous file is kept and no temporary file is left."""

    def __init__(self, message: str, *, path: str | None = None):
        self.path = path
        super().__init__(f"{path}: {message}" if path is not None else message)


class SchedulerError(DerailError, RuntimeError):
    """A Dask scheduler that cannot be reached, does not answer as one, has lost its workers
    or was lost: names its address and what was not finished (the finished points are
    kept; the same call resumes)."""


class PlausibilityWarning(UserWarning):
    """A value far outside what the field uses: taken as given, and said once."""


def implausible(name: str, value, usual: str, hint: str = "") -> None:
    """Warn (one line) that ``name`` = ``value`` is far outside ``usual``."""
    import warnings

    warnings.warn(f"{name} = {value:g} is far outside what is usual ({usual})"
                  + (f"; {hint}" if hint else ""), PlausibilityWarning, stacklevel=3)


def finite_number(v) -> bool:
    """The one rule of a number an input gives: an int or a float (a numpy scalar of either),
    not a bool (True is not 1 m), finite (no NaN, no infinity)."""
    return (isinstance(v, numbers.Real) and not isinstance(v, bool)
            and math.isfinite(v))


def require_positive(name: str, value: float, unit: str) -> float:
    """Return ``value`` as float or raise InputError naming ``name`` if it is not a finite
    number > 0."""
    if not (finite_number(value) and value > 0.0):
        raise InputError(f"{name} must be a finite number > 0 {unit}, got {value!r}")
    return float(value)


def require_nonnegative(name: str, value: float, unit: str) -> float:
    """Return ``value`` as float or raise InputError if it is not a finite number >= 0."""
    if not (finite_number(value) and value >= 0.0):
        raise InputError(f"{name} must be a finite number >= 0 {unit}, got {value!r}")
    return float(value)


def require_finite(name: str, value: float, unit: str) -> float:
    """Return ``value`` as float or raise InputError if it is not a finite number."""
    if not finite_number(value):
        raise InputError(f"{name} must be a finite number {unit}, got {value!r}")
    return float(value)


def known_keys(given, keys, where: str) -> dict:
    """``given`` checked as a table (a dict) of some of ``keys`` (an InputError names
    ``where`` and the keys it takes); returned as it is."""
    if not isinstance(given, dict):
        raise InputError(f"{where} must be a table of {', '.join(keys)}, got {given!r}")
    extra = sorted(set(given) - set(keys))
    if extra:
        raise InputError(f"{where} has no key {', '.join(map(repr, extra))} (it takes "
                         f"{', '.join(keys)})")
    return given
