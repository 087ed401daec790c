"""The typed points of the studies and their runs: one run (``CurveRun``, ``ScaleRun``) and
one point (``CurvePoint``, ``ScalePoint``, ``SampleCurve``), as the studies make them, the
store keeps them (``to_dict``: plain JSON) and reads them back (``from_dict``).

A record's fields are fixed: one made with a missing or an unknown field is an error, not a
point with a hole. ``record["field"]`` and ``record.get("field")`` read a field as well as
``record.field`` does (the JSON a store writes and ``--json`` prints has the same names).

``wheel`` is the wheel's array index in memory (2 (wheelset - 1) + 0 right / 1 left, -1 for
none: the kernels' order), in its car ``car`` (counted from 1 in a train, front first; 0 for a
car run alone); every plain form a reader sees (``to_dict``: the stores' JSON, ``--json``)
names it as the paper counts, "wheelset 4 right" or in a train "car 3, wheelset 4 right" (""
for none), and ``from_dict`` reads the name back. ``wheel_name`` gives the name of a record's
wheel."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import ClassVar

from derail.kernels.layout import MARGIN_NAMES, wheel_name, wheel_of_name

NAN = math.nan


class PointRecord:
    """What every record has: read access by name, and its plain-JSON form."""

    def __getitem__(self, name: str):
        try:
            return getattr(self, name)
        except AttributeError:
            raise KeyError(name) from None

    def __contains__(self, name: str) -> bool:
        return name in self.field_names()

    def get(self, name: str, default=None):
        """A field by name, or ``default``."""
        return getattr(self, name, default)

    def keys(self):
        """The field names."""
        return list(self.field_names())

    def items(self):
        """(name, value) of every field."""
        return [(k, getattr(self, k)) for k in self.field_names()]

    def __iter__(self):
        return iter(self.field_names())

    def __len__(self) -> int:
        return len(self.field_names())

    @classmethod
    def field_names(cls) -> tuple:
        """The record type's field names, in order."""
        return tuple(f.name for f in dataclasses.fields(cls))

    def to_dict(self) -> dict:
        """The record as plain JSON (its wheel by name, its runs as dicts)."""
        return {k: self.wheel_name if k == "wheel" else _plain(v)
                for k, v in ((k, getattr(self, k)) for k in self.field_names())}

    @property
    def wheel_name(self) -> str:
        """The wheel as the paper counts it, "wheelset 4 right", in a train "car 3, wheelset
        4 right" ("" for none)."""
        return wheel_name(self.wheel, getattr(self, "car", 0))

    @classmethod
    def from_dict(cls, d: dict):
        """A record back from ``to_dict``'s form; a field it lacks or does not have is an error."""
        names = set(cls.field_names())
        extra = sorted(set(d) - names)
        if extra:
            raise ValueError(f"{cls.__name__} has no fields {extra}")
        return cls(**{k: cls._read(k, v) for k, v in d.items()})

    @classmethod
    def _read(cls, name, value):
        """A field read back from JSON: a point's runs made into their record type, a wheel's
        name into its index."""
        run_type = getattr(cls, "RUN_TYPE", None)
        if name == "runs" and run_type is not None:
            return [run_type.from_dict(r) for r in value]
        if name == "wheel":
            return wheel_of_name(value)
        return value




def _plain(v):
    if isinstance(v, PointRecord):
        return v.to_dict()
    if isinstance(v, list | tuple):
        return [_plain(x) for x in v]
    return v


@dataclass(frozen=True)
class CurveRun(PointRecord):
    """One run of a limit curve: the shaking, the outcome, the indirect indices and the
    safety margins (the largest share of each derailment threshold it reached; NaN for the
    plane models)."""

    frequency_hz: float
    amplitude_m: float
    derailed: bool
    status: int
    mode: str
    wheel: int
    time_s: float
    max_q_over_p: float
    max_q_over_p_15ms: float
    max_unloading: float
    mode_load: float
    max_lift_m: float
    max_y_wr_m: float
    rocking: bool
    side_lift_m: float
    wall_s: float
    car: int = 0  # the derailing wheel's car in a train (from 1), 0: a car alone or none
    margin_climb: float = NAN
    margin_roll: float = NAN
    margin_lift: float = NAN


assert tuple("margin_" + k for k in MARGIN_NAMES) == CurveRun.field_names()[-3:]


@dataclass(frozen=True)
class CurvePoint(PointRecord):
    """One frequency's limit: the smallest derailing amplitude, the derailment at it (mode,
    wheel, rocking, the indices of that run), whether a larger amplitude was safe, the search
    that found it and every run it made."""

    frequency_hz: float
    limit_amplitude_m: float
    mode: str
    wheel: int
    rocking: bool
    non_monotonic: bool
    method: str
    runs: list = field(default_factory=list)
    time_s: float = NAN
    max_q_over_p: float = NAN
    max_q_over_p_15ms: float = NAN
    max_unloading: float = NAN
    mode_load: float = NAN
    max_lift_m: float = NAN
    side_lift_m: float = NAN
    car: int = 0  # the car of ``wheel`` in a train (from 1), 0: a car alone or none
    RUN_TYPE: ClassVar[type] = CurveRun


@dataclass(frozen=True)
class ScaleRun(PointRecord):
    """One run of a record study: the record scaled by ``scale`` with its lateral component
    along ``polarity`` (+1 or -1) of the track."""

    scale: float
    polarity: int
    derailed: bool
    mode: str
    wheel: int
    rocking: bool
    time_s: float
    max_q_over_p: float
    car: int = 0  # the derailing wheel's car in a train (from 1), 0: a car alone or none
    margin_climb: float = NAN
    margin_roll: float = NAN
    margin_lift: float = NAN

    @property
    def amplitude_m(self) -> float:
        """The abscissa the searches of ``derail.studies.engine.search`` read: here the scale."""
        return self.scale


@dataclass(frozen=True)
class ScalePoint(PointRecord):
    """The critical scale of a record for one polarity (inf: no derailment up to the largest
    scale tried), the derailment at it, and, in a safety diagram, the deck's period and the
    accelerations at the critical scale."""

    polarity: int
    critical_scale: float
    mode: str
    rocking: bool
    wheel: int
    time_s: float
    runs: list = field(default_factory=list)
    note: str = ""
    safe_scale: float = NAN
    period_s: float = NAN
    ground_pga_m_s2: float = NAN
    deck_pgd_m: float = NAN
    deck_pga_m_s2: float = NAN
    car: int = 0  # the car of ``wheel`` in a train (from 1), 0: a car alone or none
    RUN_TYPE: ClassVar[type] = ScaleRun


@dataclass(frozen=True)
class SampleCurve(PointRecord):
    """One sample's curve of an uncertainty study (``sample`` -1: the nominal one): the
    sampled values (SI, the vehicle file's names) and the proven point of every frequency."""

    sample: int
    values: dict
    points: list = field(default_factory=list)

    @classmethod
    def _read(cls, name, value):
        if name == "points":
            return [CurvePoint.from_dict(p) for p in value]
        return value
