"""Exceptions raised by the library. The CLI turns them into one-line messages and exit codes."""

from __future__ import annotations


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


class PlausibilityWarning(UserWarning):
    """A value far outside what the field uses: taken as given, and said once."""


def implausible(name: str, value, usual: str, hint: str = "") -> None:
    """Warn (one line) that ``name`` = ``value`` is far outside ``usual``."""
    import warnings

    warnings.warn(f"{name} = {value:g} is far outside what is usual ({usual})"
                  + (f"; {hint}" if hint else ""), PlausibilityWarning, stacklevel=3)


#: Hz: the shaking frequencies studied for running safety: the paper sweeps 0.5-3.0 Hz, and
#: the ground motion that sways a car on its suspension (body modes 0.5-1.3 Hz) carries its
#: energy below about 5 Hz
USUAL_FREQUENCY_HZ = 5.0
#: g: a peak acceleration of the track beyond any recorded strong motion's (the largest PGA
#: recorded is about 4 g, KiK-net IWTH25 in the 2008 Iwate-Miyagi earthquake; 2.7 g at K-NET
#: MYG004 in 2011; Kobe JMA 0.83 g)
USUAL_PEAK_ACCELERATION_G = 4.0


def wave_plausible(name: str, frequency_hz: float, amplitude_m: float | None = None) -> None:
    """Warn (one line) of a wave beyond the shaking the field studies: a frequency above
    USUAL_FREQUENCY_HZ, or a peak acceleration (2 pi f)^2 A above USUAL_PEAK_ACCELERATION_G."""
    import math

    if frequency_hz > USUAL_FREQUENCY_HZ:
        implausible(name, frequency_hz, f"running-safety studies shake at up to "
                    f"{USUAL_FREQUENCY_HZ:g} Hz; the paper at 0.5-3 Hz", "at a higher "
                    "frequency a few centimetres are already several g of shaking")
    if amplitude_m is not None:
        g = (2 * math.pi * frequency_hz) ** 2 * abs(amplitude_m) / 9.80665
        if g > USUAL_PEAK_ACCELERATION_G:
            implausible(f"the peak acceleration of {name} at {frequency_hz:g} Hz", g,
                        f"strong motion reaches {USUAL_PEAK_ACCELERATION_G:g} g at the most; "
                        "value in g")


def require_positive(name: str, value: float, unit: str) -> float:
    """Return ``value`` as float or raise InputError naming ``name`` if it is not finite and > 0."""
    v = float(value)
    if not (v > 0.0) or v != v or v == float("inf"):
        raise InputError(f"{name} must be a finite number > 0 {unit}, got {value!r}")
    return v


def require_nonnegative(name: str, value: float, unit: str) -> float:
    """Return ``value`` as float or raise InputError if it is not finite and >= 0."""
    v = float(value)
    if not (v >= 0.0) or v == float("inf"):
        raise InputError(f"{name} must be a finite number >= 0 {unit}, got {value!r}")
    return v


def require_finite(name: str, value: float, unit: str) -> float:
    v = float(value)
    if v != v or v in (float("inf"), float("-inf")):
        raise InputError(f"{name} must be a finite number {unit}, got {value!r}")
    return v
