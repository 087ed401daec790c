"""The options of an uncertainty study: the curve every sample runs, the number of samples
and the seed of their Latin hypercube."""

from __future__ import annotations

import dataclasses

from derail.errors import InputError
from derail.studies.curves.curve_options import CurveOptions, base_scenario


@dataclasses.dataclass
class UncertaintyOptions:
    """The options of an uncertainty study.

    Parameters
    ----------
    curve : CurveOptions
        The curve every sample runs.
    samples : int
        Samples of the Latin hypercube over the vehicle's ranged values.
    seed : int
        Its seed: the same seed draws the same samples.

    Examples
    --------
    >>> from derail import CurveOptions, UncertaintyOptions
    >>> UncertaintyOptions(CurveOptions(frequencies=[1.5]), samples=4).validated().samples
    4
    """

    curve: object  # CurveOptions
    samples: int = 64
    seed: int = 1

    def validated(self) -> UncertaintyOptions:
        """The options checked, as new options holding the checked curve (these are left as
        they were); an InputError names the field and what it takes."""
        for name, v, lo in (("`samples`", self.samples, 1), ("`seed`", self.seed, 0)):
            if isinstance(v, bool) or not isinstance(v, int) or v < lo:
                raise InputError(f"{name} must be a whole number >= {lo}, got {v!r}")
        if self.samples > 100000:
            raise InputError(f"`samples` {self.samples} is more than this study is for "
                             "(at most 100000)")
        if not isinstance(self.curve, CurveOptions):
            raise InputError(f"`curve` must be a CurveOptions, got {type(self.curve).__name__}")
        curve = self.curve.validated()
        if curve.grid_amplitudes is not None:
            raise InputError("the uncertainty study finds each sample's limit by search; "
                             "it takes no grid")
        veh = vehicle_of(curve)
        if not veh.ranges:
            raise InputError("the vehicle has no ranged value: give an uncertain value "
                             "range = [low, high] and range_source = \"...\"", path=veh.path)
        return dataclasses.replace(self, curve=curve)


def vehicle_of(curve_opts):
    """The vehicle the curve's runs use, with the curve's own overrides."""
    from derail.vehicle.parameters import load_vehicle

    veh = base_scenario(curve_opts).get("vehicle", {})
    return load_vehicle(veh.get("file") or veh.get("name", "shinkansen"),
                        veh.get("overrides") or None)
