"""Containment limits (docs/post-derailment.md): per frequency of the artificial wave the
derailment limit and the containment limit, the smallest amplitude at which a wheelset passes
the containment offset within ``after_derailment_s`` of its derailment, for the car with each
containment device and without.

Both are limit curves (``derail.studies.limit_curve``), so they share its search, proof (a run
past the limit at it and one within ``tol_m`` below that is not), resume, Dask and files: the
containment curve's runs go on past their derailment (``solver.after_derailment``) and count
as past their limit when a wheelset's offset passed ``track.containment_offset``
(``CurveOptions.limit``). Its search is the unsteered bracket: the runs' margins are those of
the derailment. The axle boxes' guides touch nothing before a derailment (a guide reaches the
rail only once a wheel has dropped off it), so the car with guides has the derailment limit of
the car without; that curve is computed once.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from derail.errors import InputError
from derail.studies.options import CurveOptions

#: the devices a study compares: none, the axle boxes' L-shaped guides
#: (``derail.track.off_rail.Guides``), the paper's guard inside the gauge (Eq. 19-20, a
#: linear spring past its gap: it holds the wheelset at any offset, so its containment limit
#: is an upper bound; it is not a guard a wheel can climb over)
DEVICES = ("none", "guides", "guard")


@dataclasses.dataclass
class ContainmentOptions:
    """A containment study: the frequencies [Hz], the devices (DEVICES), the containment
    offset [m] and the time a run goes on after its derailment [s]; ``curve``: further
    CurveOptions fields every curve shares (``tol_m``, ``amp_max_m``, ``speed_kmh``, ...)."""

    frequencies: list
    devices: tuple = DEVICES
    containment_offset_m: float = 0.5
    after_derailment_s: float = 2.0
    curve: dict = dataclasses.field(default_factory=dict)

    def validated(self) -> ContainmentOptions:
        bad = [d for d in self.devices if d not in DEVICES]
        if bad or not self.devices:
            raise InputError(f"`devices` must be some of {', '.join(DEVICES)}, got "
                             f"{list(self.devices)!r}")
        for name in ("containment_offset_m", "after_derailment_s"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not 0 < v < 100:
                raise InputError(f"`{name}` must be a number above 0, got {v!r}")
        for key in ("frequencies", "guard", "limit", "search", "scan_step_m", "scenario"):
            if key in self.curve:
                raise InputError(f"`curve` may not set {key!r}: the study sets it per curve")
        return self

    def curves(self) -> list:
        """(device, limit, CurveOptions) of every curve the study computes, in order."""
        out = []
        for device in self.devices:
            scenario = {"guides": {"enabled": device == "guides"}}
            common = dict(self.curve, frequencies=list(self.frequencies),
                          guard=device == "guard")
            if device != "guides":
                out.append((device, "derailment",
                            CurveOptions(**common, scenario=scenario).validated()))
            contained = {**scenario, "solver": {"after_derailment": self.after_derailment_s},
                         "track": {"containment_offset": self.containment_offset_m}}
            out.append((device, "containment", CurveOptions(
                **common, limit="containment", search="bracket", scan_step_m=0.0,
                scenario=contained).validated()))
        return out


def containment(opts: ContainmentOptions, out, *, workers=None, scheduler=None, progress=None,
                fresh: bool = False) -> dict:
    """Every curve of the study into ``out`` (a folder: DEVICE-LIMIT.h5, each resumable as a
    limit curve). Returns {(device, "derailment" | "containment"): CurveResult}; the guides'
    derailment curve is the car's without a device."""
    from derail.studies.limit_curve import limit_curve

    opts = opts.validated()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    curves = opts.curves()
    res = {}
    n = len(opts.frequencies)
    for k, (device, limit, co) in enumerate(curves):
        def step(done, total, note, k=k, device=device, limit=limit):
            if progress is not None:
                progress(k * n + done, len(curves) * n, f"{device}, {limit}: {note}")

        res[(device, limit)] = limit_curve(co, out / f"{device}-{limit}.h5", workers=workers,
                                           scheduler=scheduler, progress=step, fresh=fresh)
    if "guides" in opts.devices:
        if ("none", "derailment") not in res:  # the car's own, without a device
            base = CurveOptions(**dict(opts.curve, frequencies=list(opts.frequencies)))
            res[("none", "derailment")] = limit_curve(base.validated(),
                                                      out / "none-derailment.h5",
                                                      workers=workers, scheduler=scheduler,
                                                      fresh=fresh)
        res[("guides", "derailment")] = res[("none", "derailment")]
    return res

