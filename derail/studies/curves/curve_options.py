"""The options of a limit curve (``CurveOptions``), validated with errors that name the
flag, the scenario all its runs share, and the parsers of list flags (frequencies, speeds,
periods)."""

from __future__ import annotations

import dataclasses
import json

from derail import __version__
from derail.errors import InputError, finite_number, implausible
from derail.kernels import layout as L
from derail.provenance import digest
from derail.run.scenario import MAX_SPEED_KMH
from derail.studies.engine.fields import (
    check_types,
    renamed,
)

MODELS = ("39dof", "9dof", "3dof")
#: bisection: halve [amp_min_m, amp_max_m] to tol; bracket: amplitudes on the grid of tol, a first
#: bracket grown from the limit of the previous frequency of the same chain; margin: the
#: bracket search steered by the safe runs' safety margins (derail.studies.engine.search)
SEARCHES = ("margin", "bracket", "bisection")
LIMITS = ("derailment", "containment")  # what a curve's limit is of (CurveOptions.limit)
#: the finest tolerance of a search [m]: a hundredth of a millimetre, 200 times finer than
#: the step-size convergence allowance (benchmarks/bench_convergence.py: 2 mm); finer only
#: adds runs (a search takes about log2((amp_max_m - amp_min_m) / tol) of them)
MIN_TOL = 1e-5
#: the sampling of a curve's wave [s] (``runners.WaveRunner``) and the highest frequency
#: it resolves at 20 samples a period (run.scenario.WAVE_SAMPLES_PER_PERIOD)
WAVE_DT = 1e-3
MAX_FREQUENCY_HZ = 1.0 / (20 * WAVE_DT)


@renamed({"amp_min": "amp_min_m", "amp_max": "amp_max_m", "tol": "tol_m",
          "scan_step": "scan_step_m", "t_start": "t_start_s", "settle": "settle_s"})
@dataclasses.dataclass
class CurveOptions:
    """The options of a derailment-limit curve.

    Parameters
    ----------
    frequencies : list of float
        The frequencies of the shaking [Hz] (``parse_frequencies`` reads "0.5:3.0:0.25").
    amp_min_m, amp_max_m : float
        The amplitude bracket [m] (0-peak of the lateral track motion); amp_max_m must
        derail.
    tol_m : float
        The tolerance of the limit [m]: a safe run within it below the limit proves it.
    wave : str
        "artificial" (the paper's wave: five cycles under an envelope) or "sine".
    t_start_s : float
        Lead-in before the wave [s]. ``settle_s``: time after it [s].
    speed_kmh : float
        Running speed [km/h].
    guard : bool
        With the anti-derailment guard.
    vertical_ratio : float
        Vertical amplitude as a share of the lateral one.
    model : str
        "39dof" (default), or the plane models "9dof" and "3dof".
    creep_method, criterion : str
        The creep force method and the derailment criterion of the runs.
    grid_amplitudes : list of float, optional
        Run these amplitudes [m] instead of searching (the safe/derailed diagram).
    check_monotonic : bool
        Run 1.5 x the limit to check that derailment persists above it.
    search : str
        "margin" (default), "bracket" or "bisection" (``derail.studies.engine.search``).
    chain : int
        Neighbouring frequencies per chain (each search seeded by its predecessor).
    scan_step_m : float
        The check below a found limit: its grid [m]; ``scan_margin`` [1]: the climb margin.
    qp_limit : float, optional
        The plane models' Q/P criterion.
    scenario : dict
        Scenario overrides every run shares (vehicle, track, solver).
    frozen_dofs : tuple of str
        DOFs of the 39DOF car held at their static place (``layout.DOF_NAMES``: "body_yaw",
        "truck1_pitch", ...): the model reduced one change at a time.

    Examples
    --------
    >>> from derail import CurveOptions
    >>> opts = CurveOptions(frequencies=[1.0, 1.5], tol_m=0.002).validated()
    >>> opts.tol_m, opts.amp_max_m
    (0.002, 1.0)
    """

    frequencies: list
    amp_min_m: float = 0.0
    amp_max_m: float = 1.0
    tol_m: float = 1e-3
    wave: str = "artificial"
    t_start_s: float = 0.3
    settle_s: float = 0.5
    speed_kmh: float = 200.0
    guard: bool = False
    vertical_ratio: float = 0.0
    model: str = "39dof"
    creep_method: str = "fastsim"
    criterion: str = "direct"
    grid_amplitudes: list | None = None
    check_monotonic: bool = True
    search: str = "margin"
    chain: int = 3
    #: the check below a found limit (``derail.studies.engine.search.scan_below``): the fixed grid
    #: k x scan_step [m] (0: no check; rounded to a multiple of tol, at least tol), scanned
    #: downward while the safe runs' climb margin is at least scan_margin
    scan_step_m: float = 0.005
    scan_margin: float = 0.5
    #: the plane models' Q/P criterion as the paper states it (``plane._qp_criterion``)
    qp_limit: float | None = None
    scenario: dict = dataclasses.field(default_factory=dict)
    #: what a point's limit is of: the derailment, or (``containment``) a wheelset passing the
    #: scenario's track.containment_offset within solver.after_derailment of its derailment
    limit: str = "derailment"
    #: a train of cars in place of the car alone (``derail.run.trainset.check_train``: cars,
    #: train file, joints, each car's phase or delay); None: the car alone
    train: dict | None = None
    #: DOFs held at their static place (layout.DOF_NAMES, e.g. "truck1_yaw"): the 39DOF model
    #: reduced toward the plane models, one change at a time (docs/limit-curves.md)
    frozen_dofs: tuple = ()

    def run_duration(self, f: float) -> float:
        """Simulated time of a run at f [Hz]: the lead-in, the wave's five cycles, the settle."""
        return self.t_start_s + 5.0 / f + self.settle_s

    def validated(self) -> CurveOptions:
        """The options checked, as a new CurveOptions with its lists as floats (this one is
        left as it was); an InputError names the field and what it takes."""
        check_types(self, {"guard": bool, "check_monotonic": bool, "scenario": dict})
        if isinstance(self.frequencies, str | bytes) or not hasattr(self.frequencies,
                                                                     "__iter__"):
            raise InputError(f"frequencies must be a list of numbers in Hz (parse_frequencies"
                             f" reads '0.5:3.0:0.25' or '1.0,1.5'), got {self.frequencies!r}")
        if not all(finite_number(x) for x in self.frequencies):
            raise InputError(f"frequencies must be numbers in Hz, got {self.frequencies!r}")
        f = [float(x) for x in self.frequencies]
        if not f:
            raise InputError("the frequency range is empty: give at least one frequency")
        if any(not x > 0 for x in f):
            raise InputError(f"frequencies must be > 0 Hz, got {f}")
        if max(f) > MAX_FREQUENCY_HZ:
            raise InputError(f"frequencies must be at most {MAX_FREQUENCY_HZ:g} Hz (the wave is "
                             f"sampled every {WAVE_DT * 1e3:g} ms, 20 samples a period; the "
                             f"paper's curves span 0.5-3 Hz), got {max(f):g} Hz")
        new = {"frequencies": f}
        from derail.track.excitation import wave_plausible

        for x in sorted(set(f)):
            wave_plausible("`frequencies`", x)
        for name, v in (("`amp_min_m`", self.amp_min_m), ("`amp_max_m`", self.amp_max_m),
                         ("`tol_m`", self.tol_m), ("`vertical_ratio`", self.vertical_ratio),
                         ("`speed_kmh`", self.speed_kmh), ("`t_start_s`", self.t_start_s),
                         ("`settle_s`", self.settle_s), ("`scan_step_m`", self.scan_step_m),
                         ("`scan_margin`", self.scan_margin)):
            if not finite_number(v):
                raise InputError(f"{name} must be a finite number, got {v!r}")
        if not (0.0 <= self.amp_min_m < self.amp_max_m <= 10.0):
            raise InputError(f"amplitude bracket must satisfy 0 <= `amp_min_m` < `amp_max_m` <= "
                             f"10 m, got [{self.amp_min_m}, {self.amp_max_m}] m")
        if not self.tol_m >= MIN_TOL:
            raise InputError(f"`tol_m` must be at least {MIN_TOL:g} m (a hundredth of a "
                             f"millimetre: the runs themselves agree to 2 mm under step "
                             f"halving), got {self.tol_m:g}")
        if self.amp_max_m > 2.0:
            implausible("`amp_max_m`", self.amp_max_m, "limits are 0.05 to 0.5 m",
                        f"amplitudes are in metres: did you mean {self.amp_max_m / 1000:g} m?")
        if self.grid_amplitudes is None and self.tol_m > self.amp_max_m - self.amp_min_m:
            raise InputError(f"`tol_m` ({self.tol_m:g} m) must not exceed the amplitude "
                             f"bracket [`amp_min_m`, `amp_max_m`] = [{self.amp_min_m:g}, "
                             f"{self.amp_max_m:g}] m (tolerances are in metres: did you mean "
                             f"{self.tol_m / 1000:g} m?)")
        if self.grid_amplitudes is None and self.tol_m > 0.1 * (self.amp_max_m - self.amp_min_m):
            implausible("`tol_m`", self.tol_m, "at most a tenth of the bracket [`amp_min_m`, "
                        f"`amp_max_m`], here {0.1 * (self.amp_max_m - self.amp_min_m):g} m",
                        f"the limit is found to {self.tol_m * 1e3:g} mm only"
                        + (f"; tolerances are in metres: did you mean {self.tol_m / 1000:g} m?"
                           if self.tol_m >= 0.1 else ""))
        if not self.scan_step_m >= 0.0:
            raise InputError(f"`scan_step_m` must be 0 (no check below the limit) or a step in "
                             f"m (a step below `tol_m` is `tol_m`), got {self.scan_step_m:g} m")
        if not 0.0 < self.scan_margin <= 1.0:
            raise InputError(f"`scan_margin` is a share of the climb threshold, above 0 and "
                             f"at most 1, got {self.scan_margin:g}")
        if not 0.0 <= self.vertical_ratio <= 10.0:
            raise InputError(f"`vertical_ratio` is a share of the lateral amplitude, 0 to 10, "
                             f"got {self.vertical_ratio}")
        if not 0.0 < self.speed_kmh <= MAX_SPEED_KMH:
            raise InputError(f"`speed_kmh` must be between 0 and {MAX_SPEED_KMH:g} km/h, got "
                             f"{self.speed_kmh:g}")
        if self.t_start_s < 0 or self.settle_s < 0:
            raise InputError("`t_start_s` and `settle_s` must be >= 0 s")
        for name, v, allowed in (("`wave`", self.wave, ("artificial", "sine")),
                                 ("`model`", self.model, MODELS),
                                 ("`creep_method`", self.creep_method,
                                  L.VEHICLE_CREEP_METHODS),
                                 ("`criterion`", self.criterion, L.CRITERION_NAMES),
                                 ("`search`", self.search, SEARCHES)):
            if v not in allowed:
                raise InputError(f"{name} must be one of {', '.join(allowed)}, got {v!r}")
        if not (isinstance(self.chain, int) and 1 <= self.chain <= 1000):
            raise InputError(f"`chain` must be a whole number of frequencies, 1 or more, got "
                             f"{self.chain!r}")
        if self.qp_limit is not None and (
                isinstance(self.qp_limit, bool) or not isinstance(self.qp_limit, (int, float))
                or not 0.0 < self.qp_limit < 100.0 or self.model == "39dof"):
            raise InputError(f"`qp_limit` is a Q/P ratio above 0 for `model` 3dof or 9dof "
                             f"(the 39dof model detects the derailment itself), got "
                             f"{self.qp_limit!r} with `model` {self.model}")
        if self.limit not in LIMITS:
            raise InputError(f"`limit` must be one of {', '.join(LIMITS)}, got {self.limit!r}")
        if self.limit == "containment":
            _check_containment(self)
        if self.train is not None:
            new["train"] = _checked_train(self)
        if self.frozen_dofs:
            new["frozen_dofs"] = _checked_frozen(self)
        if self.grid_amplitudes is not None:
            a = [float(x) for x in self.grid_amplitudes]
            if not a or any(x < 0 for x in a):
                raise InputError("grid amplitudes must be a non-empty list of values >= 0 m")
            new["grid_amplitudes"] = a
        return dataclasses.replace(self, **new)

    def key(self) -> str:
        """A digest of the options (not of the files they name: ``provenance``)."""
        return digest(json.dumps([self.options_dict(), __version__], sort_keys=True,
                                 default=str))

    def options_dict(self) -> dict:
        """The options as a plain dict, less the frequencies (a curve grows by frequencies)."""
        d = dataclasses.asdict(self)
        d.pop("frequencies")
        if d["train"] is None:  # a car alone keys as it did before trains
            d.pop("train")
        if not d["frozen_dofs"]:  # a whole car keys as it did before DOFs could be held
            d.pop("frozen_dofs")
        return d


def _checked_frozen(o: CurveOptions) -> tuple:
    """The held DOFs checked: names of layout.DOF_NAMES, each once, of one 39DOF car."""
    from derail.kernels.layout import DOF_NAMES

    names = o.frozen_dofs
    if isinstance(names, str | bytes) or not all(isinstance(n, str) for n in names):
        raise InputError(f"`frozen_dofs` must be a list of DOF names (body_yaw, truck1_pitch, "
                         f"...), got {names!r}")
    bad = [n for n in names if n not in DOF_NAMES]
    if bad or len(set(names)) < len(names):
        raise InputError(f"`frozen_dofs`: {', '.join(bad) or 'a name twice'} (the 39DOF "
                         f"model's DOFs: {', '.join(DOF_NAMES)})")
    if o.model != "39dof" or o.train is not None:
        raise InputError("`frozen_dofs` holds DOFs of the 39dof model's car alone")
    return tuple(names)


def _checked_train(o: CurveOptions) -> dict:
    """A curve's train checked (``derail.run.trainset.check_train``): 39 DOF, no containment."""
    from derail.run.trainset import check_train

    if o.model != "39dof":
        raise InputError(f"a train runs the 39dof model (the {o.model} model is one car's "
                         "plane); drop `train` or use `model` 39dof")
    if o.limit == "containment":
        raise InputError("a train stops at its first derailment for now: its containment "
                         "is not computed; drop `train` or `limit`")
    return check_train(o.train)


def _check_containment(o: CurveOptions) -> None:
    """A containment limit: 39 DOF, runs going on past their derailment, an offset to pass."""
    after = ((o.scenario or {}).get("solver") or {}).get("after_derailment", 0.0)
    offset = ((o.scenario or {}).get("track") or {}).get("containment_offset", 0.0)
    if o.model != "39dof" or not after > 0 or not offset > 0 or o.search == "margin" or \
            o.scan_step_m:
        raise InputError("`limit` containment needs `model` 39dof, a scenario with "
                         "solver.after_derailment > 0 and track.containment_offset > 0, and "
                         "`search` bracket or bisection with `scan_step_m` 0 (the margins steer "
                         f"by the derailment), got {o.model}, {after!r} s, {offset!r} m, "
                         f"{o.search}, {o.scan_step_m!r} m")


def base_scenario(opts: CurveOptions) -> dict:
    """The scenario every run of the curve shares (the shaking is swapped in per run)."""
    from derail.run.scenario import merge

    sc = {"name": "limit curve", "duration": 1.0, "speed_kmh": opts.speed_kmh,
          "track": {"guard": {"enabled": bool(opts.guard)}, "creep_method": opts.creep_method},
          "solver": {"output_dt": 5e-3, "stop_on_derailment": True},
          "derailment": {"criterion": opts.criterion}}
    return merge(sc, opts.scenario or {})


def _check_plane_options(opts: CurveOptions) -> None:
    """The plane models have no guard, and the 3DOF model no vertical motion: refuse what they
    would silently ignore."""
    if opts.guard:
        raise InputError(f"the {opts.model} model has no anti-derailment guard; drop `guard` "
                         "or use `model` 39dof")
    if opts.model == "3dof" and opts.vertical_ratio:
        raise InputError("the 3dof model has no vertical motion; drop `vertical_ratio` or use "
                         "`model` 9dof or 39dof")
    if ((opts.scenario or {}).get("track") or {}).get("curve"):
        raise InputError(f"the {opts.model} model runs on straight track; drop track.curve "
                         "or use `model` 39dof")
    if (opts.scenario or {}).get("irregularity"):
        raise InputError(f"the {opts.model} model runs on the shaking alone; it takes no "
                         "irregularity")
    velocity = ((opts.scenario or {}).get("excitation") or {}).get("apparent_velocity")
    if velocity is not None and velocity != float("inf"):
        raise InputError(f"the {opts.model} model has one wheelset, shaken at once; it takes "
                         "no excitation.apparent_velocity (use `model` 39dof)")
    if opts.creep_method != "fastsim":
        raise InputError(f"the {opts.model} model has no FASTSIM patch (its creep force is a "
                         "saturating linear law); drop `creep_method`")
    if opts.model == "3dof" and opts.criterion == "lift":
        raise InputError("the 3dof model has no vertical motion and no lift; its criterion "
                         "is Q/P or unloading (use `model` 9dof or 39dof with `criterion` "
                         "lift)")
