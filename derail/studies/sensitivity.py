"""The limit amplitude of the artificial wave at one frequency when one value of the vehicle
file is scaled by each factor: which estimate the answer hangs on (docs/seismic.md)."""

from __future__ import annotations

import math

from derail.errors import InputError
from derail.studies.executor import Executor


def base_value(name: str, vehicle: str = "shinkansen") -> float:
    from derail.vehicle.parameters import load_vehicle

    veh = load_vehicle(vehicle)
    if name not in veh.values:
        close = sorted(k for k in veh.values if k.split(".")[-1] == name.split(".")[-1])
        raise InputError(f"the vehicle has no value {name!r}"
                         + (f"; did you mean {', '.join(close)}?" if close else
                            "; names are SECTION.KEY as in data/vehicles/shinkansen.toml"))
    return veh.values[name]


def sensitivity(frequency: float, parameters, factors, *, tol=1e-3, workers=None,
                progress=None, **curve_kw) -> dict:
    """The limit amplitude at ``frequency`` with each parameter scaled by each factor (and
    the base). {"base_limit_m", "parameters": {name: {factor: limit_m}}, "points": [...]}"""
    from derail.studies.limit_curve import CurveOptions, WaveRunner, solve_point

    if not parameters:
        raise InputError("give at least one --parameter SECTION.KEY")
    if not factors or any(not (f > 0 and math.isfinite(f)) for f in factors):
        raise InputError(f"--factors must be positive numbers, got {factors}")
    from derail.vehicle.parameters import load_vehicle

    tasks = [(p, f) for p in parameters for f in factors]
    bases = {p: base_value(p) for p in parameters}
    for name, fac in tasks:  # every case's vehicle is checked before any run
        try:
            load_vehicle("shinkansen", {name: bases[name] * fac})
        except InputError as exc:
            raise InputError(f"{name} x {fac:g} = {bases[name] * fac:g} is not a valid "
                             f"vehicle: {exc}") from None
    executor = Executor(workers)
    seed = {}

    def one(task):
        name, fac = task
        sc = {"vehicle": {"overrides": {name: bases[name] * fac}}} if name else {}
        o = CurveOptions(frequencies=[frequency], tol=tol, scenario=sc, **curve_kw).validated()
        ev = WaveRunner(o, stop=executor.stop)
        # the bracket search starts from the base limit (the first bracket only: the limit
        # is proven by its own runs)
        return solve_point(ev, frequency, o, guess=seed.get("base"))

    res = {("", 1.0): one(("", 1.0))}
    seed["base"] = res[("", 1.0)]["limit_amplitude_m"]
    if progress is not None:
        progress(1, 1 + len(tasks), f"base: {seed['base'] * 1e3:.1f} mm")
    for k, (task, pt) in enumerate(executor.map(one, tasks), start=2):
        res[task] = pt
        if progress is not None:
            progress(k, 1 + len(tasks), f"{task[0]} x {task[1]:g}: "
                                        f"{pt['limit_amplitude_m'] * 1e3:.1f} mm")
    out = {"frequency_hz": frequency, "base_limit_m": res[("", 1.0)]["limit_amplitude_m"],
           "parameters": {p: {f"{f:g}": res[(p, f)]["limit_amplitude_m"] for f in factors}
                          for p in parameters},
           "base_values": bases, "modes": {f"{t[0] or 'base'}@{t[1]:g}": r["mode"]
                                           for t, r in res.items()},
           "points": [{"parameter": t[0], "factor": t[1], "limit_amplitude_m":
                       r["limit_amplitude_m"], "mode": r["mode"], "runs": len(r["runs"])}
                      for t, r in res.items()]}
    return out
