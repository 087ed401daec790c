"""The options of the record studies (``RecordOptions``: the record limit and the
running-safety diagram), checked with errors that name the parameter, and the scenario of
their runs."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np

from derail.errors import InputError
from derail.provenance import code_digest, digest, file_digest
from derail.run.scenario import scenario_inputs
from derail.studies.engine.fields import check_types, renamed
from derail.track.excitation import find_record

POLARITIES = (1, -1)


@renamed({"duration": "duration_s", "structure_period": "structure_period_s"})
@dataclasses.dataclass
class RecordOptions:
    """The options of the record studies (``record_limit``, ``safety_diagram``).

    Parameters
    ----------
    record : str
        The lateral ground-motion record: a PEER .AT2, K-NET/KiK-net ASCII or CSV file, or a
        bundled record's name (``"kobe-ns"``).
    vertical : str, optional
        The vertical record, scaled alike.
    speed_kmh : float
        Running speed [km/h].
    duration_s : float, optional
        Run length [s]; None: to 5 s past the record's 95 % Arias time.
    highpass_hz : float
        High-pass corner of the record's processing [Hz].
    scale_max : float
        The largest scale tried [1].
    tol : float
        Tolerance on the critical scale [1].
    structure_period_s : float
        Natural period of a viaduct deck under the track [s] (0: the ground).
    structure_damping : float
        Its damping ratio [1].
    guard : bool
        With the anti-derailment guard.
    scenario : dict
        Scenario overrides of the runs.
    search : str
        "margin" (default) or "bisection".

    Examples
    --------
    >>> from derail import RecordOptions
    >>> RecordOptions("kobe-ns", duration_s=9.0).validated().duration_s
    9.0
    """

    record: str
    vertical: str | None = None
    speed_kmh: float = 200.0
    duration_s: float | None = None  # None: to 5 s past the record's 95 % Arias time
    highpass_hz: float = 0.05
    scale_max: float = 4.0
    tol: float = 0.01
    structure_period_s: float = 0.0
    structure_damping: float = 0.05
    guard: bool = False
    scenario: dict = dataclasses.field(default_factory=dict)
    #: margin: the bracket search on the grid k x tol steered by the safe runs' margins
    #: (derail.studies.engine.search); bisection: halve [0, scale_max] to tol
    search: str = "margin"
    #: a train of cars in place of the car alone (``derail.run.trainset.check_train``: cars,
    #: train file, joints, each car's delay); None: the car alone
    train: dict | None = None

    def validated(self) -> RecordOptions:
        """The options checked (errors name the parameter), a bundled record's name made
        its file."""
        from derail.track.structure import check_structure

        check_types(self, {"guard": bool, "scenario": dict})

        files = {}
        for name in ("record", "vertical"):
            p = getattr(self, name)
            if p is not None:
                p = find_record(p)
                if not p.is_file():
                    raise InputError("is not a record file (give the .AT2, K-NET or CSV "
                                     "file)", path=str(p))
                files[name] = str(p)
        if not (0.0 < self.tol < self.scale_max <= 100.0):
            raise InputError(f"need 0 < `tol` < `scale_max` <= 100, got tol {self.tol:g}, "
                             f"scale max {self.scale_max:g}")
        if self.duration_s is not None and (isinstance(self.duration_s, bool) or not isinstance(
                self.duration_s, int | float)):
            raise InputError(f"`duration_s` must be a number of seconds or None, got "
                             f"{self.duration_s!r}")
        if self.duration_s is not None and not 0.0 < self.duration_s < 1e4:
            raise InputError(f"`duration_s` must be > 0 s, got {self.duration_s:g}")
        if not 0.0 < self.speed_kmh <= 600.0:
            raise InputError(f"`speed_kmh` must be between 0 and 600, got {self.speed_kmh:g}")
        check_structure(self.structure_period_s, self.structure_damping, "`structure_period_s`")
        if self.search not in ("margin", "bisection"):
            raise InputError(f"`search` must be margin or bisection, got {self.search!r}")
        from derail.run.trainset import check_train

        files["train"] = check_train(self.train)
        if files["train"] and files["train"]["car_phase_deg"] is not None:
            raise InputError("a record has no phase: give the cars of a record study delays "
                             "(`train.car_delay_s`), not `train.car_phase_deg`")
        return dataclasses.replace(self, **files)  # a bundled record's name: its file

    def key(self) -> str:
        """A digest of the options (not of the files they name: ``provenance``)."""
        from derail import __version__

        d = dataclasses.asdict(self)
        if d["train"] is None:  # a car alone keys as it did before trains
            d.pop("train")
        return digest(json.dumps([d, __version__], sort_keys=True, default=str))

    def provenance(self) -> dict:
        """What the numbers depend on: the options, the record files, the vehicle, profiles
        and material, the package's code and version."""
        from derail import __version__

        out = {"options": self.key(), "record file": file_digest(self.record)}
        if self.vertical:
            out["vertical record file"] = file_digest(self.vertical)
        from derail.run.trainset import train_inputs

        return {**out, **scenario_inputs(scenario_for(self)), **train_inputs(self.train),
                "package code": code_digest(), "derail version": __version__}


def arias_end(acc, dt, share=0.95) -> float:
    """Time at which the record's Arias intensity (integral of a^2) reaches ``share``."""
    e = np.cumsum(np.asarray(acc) ** 2)
    return float(np.searchsorted(e, share * e[-1]) * dt)


def record_duration(o: RecordOptions) -> float:
    """The run length of a record's runs [s]: ``duration_s``, else 5 s past the record's 95 %
    Arias time (at most the record's length)."""
    if o.duration_s is not None:
        return float(o.duration_s)
    from derail.track import excitation as ex

    rec = ex.read_record(o.record)
    return min(arias_end(rec.acc, rec.dt) + 5.0, rec.dt * rec.npts)


def scenario_for(o: RecordOptions, period: float | None = None) -> dict:
    from derail.run.scenario import merge

    lat = {"type": "record", "file": str(Path(o.record).resolve()), "highpass_hz": o.highpass_hz}
    ex = {"lateral": lat, "vertical": {"type": "none"}}
    if o.vertical:
        ex["vertical"] = {"type": "record", "file": str(Path(o.vertical).resolve()),
                          "highpass_hz": o.highpass_hz}
    sc = {"name": f"record limit: {Path(o.record).name}", "duration": o.duration_s or 1.0,
          "speed_kmh": o.speed_kmh, "excitation": ex,
          "track": {"guard": {"enabled": bool(o.guard)}},
          "structure": {"period": o.structure_period_s if period is None else period,
                        "damping": o.structure_damping},
          "solver": {"output_dt": 5e-3, "stop_on_derailment": True}}
    return merge(sc, o.scenario or {})
