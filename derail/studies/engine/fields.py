"""What the options dataclasses of the studies share: the check of their fields' types (the
API goes through the checks the files and the CLI do) and the renamed fields of earlier
versions (taken for one release, with a warning)."""

from __future__ import annotations

import math

from derail.errors import InputError


def check_types(opts, kinds: dict) -> None:
    """Each field named in ``kinds`` is of its type (a flag a bool: "false" is text, and
    text is true): the API goes through the checks the files and the CLI do."""
    for name, kind in kinds.items():
        v = getattr(opts, name)
        if not isinstance(v, kind) or (kind is not bool and isinstance(v, bool)):
            what = "True or False" if kind is bool else kind.__name__
            raise InputError(f"`{name}` must be {what}, got {v!r}")


def options(value, cls, name: str):
    """``value`` validated as the options ``cls`` a study takes: anything else (a result of
    another study, a dict) is refused with what it is and what was expected."""
    if not isinstance(value, cls):
        raise InputError(f"`{name}` must be a {cls.__name__} (derail.{cls.__name__}(...)), got "
                         f"{type(value).__name__}")
    return value.validated()


def polarities_of(polarities) -> list:
    """The polarities of a record study: some of 1 and -1, each once, at least one."""
    pols = list(polarities) if isinstance(polarities, list | tuple) else None
    if not pols or any(p not in (1, -1) or isinstance(p, bool) for p in pols) or len(
            set(pols)) < len(pols):
        raise InputError(f"`polarities` must be 1, -1 or both, each once, got {polarities!r}")
    return pols


def renamed(old_to_new: dict):
    """A dataclass decorator: the field names of earlier versions (``old_to_new``) are still
    taken as keywords and read as attributes for one release, with a DeprecationWarning that
    names the new one (the names that say their units)."""
    import functools
    import warnings

    def deco(cls):
        init = cls.__init__

        def warn(old, level=3):
            warnings.warn(f"{cls.__name__}.{old} is deprecated: use {old_to_new[old]} (the "
                          "name says its unit)", DeprecationWarning, stacklevel=level)

        @functools.wraps(init)
        def __init__(self, *args, **kw):
            for old, new in old_to_new.items():
                if old in kw:
                    if new in kw:
                        raise TypeError(f"{cls.__name__} got both {old} and {new}")
                    warn(old)
                    kw[new] = kw.pop(old)
            init(self, *args, **kw)

        def alias(old, new):
            def get(self):
                warn(old)
                return getattr(self, new)

            def put(self, value):
                warn(old)
                setattr(self, new, value)

            return property(get, put, doc=f"Deprecated name of ``{new}``.")

        cls.__init__ = __init__
        cls.RENAMED = dict(old_to_new)
        for old, new in old_to_new.items():
            setattr(cls, old, alias(old, new))
        return cls

    return deco


def from_stored(cls, d: dict):
    """``cls(**d)`` of options a file stored, the names of earlier versions read as the new
    ones without a warning (a file is not the user's code)."""
    names = getattr(cls, "RENAMED", {})
    return cls(**{names.get(k, k): v for k, v in d.items()})


class TooManyValues(InputError):
    """A list option that would hold more than MAX_LIST_VALUES values."""


#: the most values a list option (START:STOP:STEP) may hold: sized before it is built
MAX_LIST_VALUES = 10_000


def parse_frequencies(text: str) -> list:
    """'0.5:3.0:0.25' (start:stop:step, stop included) or '0.8,1.2,1.5'; finite numbers, at
    most MAX_LIST_VALUES of them (counted before the list is made)."""
    text = str(text).strip()
    try:
        if ":" in text:
            parts = [float(x) for x in text.split(":")]
            if len(parts) != 3 or parts[2] <= 0 or not all(map(math.isfinite, parts)):
                raise ValueError
            a, b, s = parts
            n = int(math.floor((b - a) / s + 1e-9)) + 1
            if n > MAX_LIST_VALUES:
                raise TooManyValues(f"{text!r} holds {n:.3g} values; at most "
                                    f"{MAX_LIST_VALUES} (a larger step)")
            return [round(a + k * s, 10) for k in range(max(n, 0))]
        vals = [float(x) for x in text.split(",") if x.strip()]
        if not all(map(math.isfinite, vals)) or len(vals) > MAX_LIST_VALUES:
            raise ValueError
        return vals
    except TooManyValues:
        raise
    except ValueError:
        raise InputError(f"frequencies must be START:STOP:STEP or a comma list, got "
                         f"{text!r}") from None


def parse_values(text: str, option: str, unit: str, ok, expect: str) -> list:
    """A list option (START:STOP:STEP or a comma list, as ``parse_frequencies``) whose every
    value passes ``ok``; the error names the option, the unit and what is ``expect``-ed."""
    try:
        vals = parse_frequencies(text)
    except TooManyValues as exc:
        raise InputError(f"{option}: {exc}") from None
    except InputError:
        raise InputError(f"{option} must be START:STOP:STEP or a comma list of {unit}, got "
                         f"{text!r}") from None
    if not vals or not all(ok(v) for v in vals):
        raise InputError(f"{option} must be {expect}, got {text!r}")
    return vals
