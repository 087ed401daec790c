"""The runners of the studies: each makes the runs of one study's kind on one shared model
(the vehicle's static equilibrium does not depend on the shaking, so a run only swaps or
scales the track-motion table) and returns each run's record (``derail.studies.engine.points``).
Thread-safe: a run copies what it changes; a set ``stop`` event ends every run in flight
(``RunInterrupted``: never a result)."""

from __future__ import annotations

import dataclasses
import threading

import numpy as np

from derail.errors import InputError
from derail.kernels import layout as L
from derail.studies.curves.curve_file import RUN_MARGINS
from derail.studies.curves.curve_options import (
    WAVE_DT,
    CurveOptions,
    _check_plane_options,
    base_scenario,
)
from derail.studies.engine.points import CurveRun, ScaleRun
from derail.studies.records.record_options import RecordOptions, record_duration, scenario_for


class DivergedRun(InputError):
    """A run diverged (the model could not follow the shaking): never a result; the point or
    the car it was for has none."""


class WaveRunner:
    """Runs the wave of the curve's options at one (frequency, amplitude) on a shared model
    (thread-safe: a run swaps in its own track-motion table); returns the run's record."""

    def __init__(self, opts: CurveOptions, stop: threading.Event | None = None):
        from derail.run.assembly import build_model, static_equilibrium

        self.opts = opts
        self.stop = stop or threading.Event()  # set: every run in flight ends (RunInterrupted)
        model = build_model(base_scenario(opts))
        if opts.model in ("3dof", "9dof"):
            from derail.vehicle.plane_models import build3, build9

            _check_plane_options(opts)
            build = build3 if opts.model == "3dof" else build9
            self.model = build(model, opts.qp_limit)
            return
        self.model = static_equilibrium(model)

    def __call__(self, f: float, a: float) -> CurveRun:
        from derail.run.simulate import RunInterrupted, simulate
        from derail.track import excitation as ex

        if self.stop.is_set():
            raise RunInterrupted("the sweep is stopping")
        o = self.opts
        dur = o.run_duration(f)
        make = ex.artificial_wave if o.wave == "artificial" else None
        if make is not None:
            lat = make(a, f, dt=WAVE_DT, t_start=o.t_start_s, duration=dur + 1.0)
            ver = (make(a * o.vertical_ratio, f, dt=WAVE_DT, t_start=o.t_start_s,
                        duration=dur + 1.0) if o.vertical_ratio else None)
        else:
            lat = ex.sine(a, f, dur + 1.0, WAVE_DT, o.t_start_s)
            ver = ex.sine(a * o.vertical_ratio, f, dur + 1.0, WAVE_DT, o.t_start_s) \
                if o.vertical_ratio else None
        t0, dt, ttab = ex.time_table(lat, ver, WAVE_DT, dur + 1.0)
        if o.model in ("3dof", "9dof"):
            from derail.vehicle.plane_models import simulate_plane

            r = simulate_plane(self.model, ttab, dur, t0=t0, dt_table=dt)
            return CurveRun(**{"frequency_hz": f, "amplitude_m": a, "derailed": r["derailed"],
                    "status": r["status"], "mode": r["mode"], "wheel": r["wheel"],
                    "time_s": r["time_s"], "max_q_over_p": r["max_q_over_p"],
                    "max_q_over_p_15ms": float("nan"),
                    "max_unloading": r["max_unloading"], "mode_load": float("nan"),
                    "max_lift_m": r["max_lift_m"], "max_y_wr_m": 0.0, "rocking": False,
                    "side_lift_m": float("nan"), "wall_s": 0.0,
                    **dict.fromkeys(RUN_MARGINS, float("nan"))})
        par = self.model.par.copy()
        par[L.P_T_T0] = t0
        par[L.P_T_DT] = dt
        model = dataclasses.replace(self.model, ttab=ttab, par=par)
        res = simulate(model.scenario, model=model, duration_s=dur, stop=self.stop)
        ind = res.indices()
        derailed = bool(res.derailed)
        if o.limit == "containment":  # past the limit: a wheelset beyond the offset
            derailed = derailed and res.info["post_derailment"]["contained"] is False
        return CurveRun(**{"frequency_hz": f, "amplitude_m": a, "derailed": derailed,
                "status": int(res.status), "mode": res.derail_mode,
                "wheel": int(res.derail_wheel),
                "time_s": float(res.derail_time) if res.derailed else float("nan"),
                "max_q_over_p": float(np.max(ind["max_q_over_p"])),
                "max_q_over_p_15ms": float(np.max(ind["max_q_over_p_15ms"])),
                "max_unloading": float(np.max(ind["max_unloading"])),
                "mode_load": float(res.info["mode_load"]) if res.derailed else float("nan"),
                "max_lift_m": float(np.max(ind["max_lift_m"])),
                "max_y_wr_m": float(np.max(ind["max_y_wr_m"])),
                "rocking": bool(res.info["rocking"]),
                "side_lift_m": float(max(res.info["side_lift_m"])),
                "wall_s": float(res.info["wall_s"]),
                **{"margin_" + k: float(v) for k, v in res.info["margins"].items()}})


class RecordRunner:
    """Runs of one record on one structure at any scale and polarity (thread-safe); a call
    returns the run's record."""

    def __init__(self, o: RecordOptions, period: float | None = None, stop=None):
        from derail.run.assembly import build_model, static_equilibrium
        from derail.run.scenario import load_scenario

        self.opts = o
        self.stop = stop or threading.Event()
        sc = load_scenario(scenario_for(o, period))
        if o.duration_s is None:
            sc.data["duration"] = record_duration(o)
        self.duration = float(sc.data["duration"])
        self.model = static_equilibrium(build_model(sc))

    def result(self, scale: float, polarity: int):
        """The whole run (a ``Result``) at ``scale`` and ``polarity``."""
        from derail.run.simulate import RunInterrupted, simulate

        if self.stop.is_set():
            raise RunInterrupted("the study is stopping")
        tt = self.model.ttab.copy()
        tt[[L.TT_LAT, L.TT_LAT_V]] *= polarity * scale
        tt[[L.TT_VER, L.TT_VER_V]] *= scale
        model = dataclasses.replace(self.model, ttab=np.ascontiguousarray(tt))
        return simulate(model.scenario, model=model, duration_s=self.duration, stop=self.stop)

    def __call__(self, scale: float, polarity: int) -> ScaleRun:
        res = self.result(scale, polarity)
        if res.status not in (0, 1):
            raise DivergedRun(f"the run at scale {scale:g}, polarity {polarity:+d} diverged "
                             f"(status {res.status}): the model cannot follow this shaking "
                             "(a diverged run is never a point); lower `scale_max`")
        return ScaleRun(scale=scale, polarity=polarity, derailed=bool(res.derailed),
                        mode=res.derail_mode, wheel=int(res.derail_wheel),
                        rocking=bool(res.derail_rocking),
                        time_s=float(res.derail_time) if res.derailed else float("nan"),
                        max_q_over_p=float(np.max(res.indices()["max_q_over_p"])),
                        **{"margin_" + k: float(v) for k, v in res.info["margins"].items()})
