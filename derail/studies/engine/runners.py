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
    (thread-safe: a run swaps in its own track-motion table); returns the run's record. With
    ``opts.train`` the model is the train's (``derail.run.trainset``)."""

    def __init__(self, opts: CurveOptions, stop: threading.Event | None = None):
        from derail.run.assembly import build_model, static_equilibrium
        from derail.track.curve import curve_of

        self.opts = opts
        self.stop = stop or threading.Event()  # set: every run in flight ends (RunInterrupted)
        self.curve = curve_of(base_scenario(opts).get("track"))  # the wave in its plane
        self.train = None
        if opts.train is not None:
            from derail.run.trainset import build_train

            t = opts.train
            self.train = build_train(base_scenario(opts), t["cars"], t["train"], t["joints"])
            return
        mask = None
        if opts.frozen_dofs:
            from derail.kernels.layout import DOF_NAMES

            mask = [name not in opts.frozen_dofs for name in DOF_NAMES]
        model = build_model(base_scenario(opts), dof_mask=mask)
        if opts.model in ("3dof", "9dof"):
            from derail.vehicle.plane_models import build3, build9

            _check_plane_options(opts)
            build = build3 if opts.model == "3dof" else build9
            self.model = build(model, opts.qp_limit)
            return
        self.model = static_equilibrium(model)

    def _table(self, f: float, a: float):
        """(t0, dt, ttab) of the run's wave at f [Hz] and amplitude a [m]."""
        from derail.track import excitation as ex

        o = self.opts
        dur = o.run_duration(f)
        if o.wave == "artificial":
            lat = ex.artificial_wave(a, f, dt=WAVE_DT, t_start=o.t_start_s, duration=dur + 1.0)
            ver = (ex.artificial_wave(a * o.vertical_ratio, f, dt=WAVE_DT, t_start=o.t_start_s,
                                      duration=dur + 1.0) if o.vertical_ratio else None)
        else:
            lat = ex.sine(a, f, dur + 1.0, WAVE_DT, o.t_start_s)
            ver = ex.sine(a * o.vertical_ratio, f, dur + 1.0, WAVE_DT, o.t_start_s) \
                if o.vertical_ratio else None
        t0, dt, ttab = ex.time_table(lat, ver, WAVE_DT, dur + 1.0)
        return t0, dt, (ttab if self.curve is None else self.curve.in_track_plane(ttab))

    def __call__(self, f: float, a: float) -> CurveRun:
        from derail.run.simulate import RunInterrupted, simulate

        if self.stop.is_set():
            raise RunInterrupted("the sweep is stopping")
        o = self.opts
        dur = o.run_duration(f)
        t0, dt, ttab = self._table(f, a)
        if self.train is not None:
            from derail.run.trainset import car_delays, shaken, simulate_train

            t = o.train
            extra = car_delays(self.train.cars[0], len(self.train.cars), t["car_delay_s"],
                               t["car_phase_deg"], frequency_hz=f)
            res = simulate_train(None, model=shaken(self.train, ttab, t0, dt, extra),
                                 duration_s=dur, stop=self.stop)
            at = res.cars[res.derail_car - 1] if res.derailed else None
            return curve_run(f, a, res.cars, res.status, at, res.derail_car, res.derail_wheel,
                             res.derail_mode, res.derail_time, res.info["wall_s"])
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
        derailed = bool(res.derailed)
        if o.limit == "containment":  # past the limit: a wheelset beyond the offset
            derailed = derailed and res.info["post_derailment"]["contained"] is False
        return curve_run(f, a, [res], int(res.status), res if res.derailed else None, 0,
                         int(res.derail_wheel), res.derail_mode, res.derail_time,
                         res.info["wall_s"], derailed=derailed)


def curve_run(f, a, cars, status, at, car, wheel, mode, time, wall, derailed=None) -> CurveRun:
    """The record of a run of one car or of a train: ``cars`` each car's Result, ``at`` the
    one that derailed (None: none), ``car`` its number in a train (0: a car alone); the
    indices and margins the largest of any car's, the mode's load and the rocking the
    derailing car's (of any car where none derailed)."""
    ind = [c.indices() for c in cars]

    def most(name):
        return float(max(np.max(i[name]) for i in ind))

    return CurveRun(**{"frequency_hz": f, "amplitude_m": a,
            "derailed": at is not None if derailed is None else derailed,
            "status": int(status), "mode": mode, "wheel": int(wheel), "car": int(car),
            "time_s": float(time) if at is not None else float("nan"),
            "max_q_over_p": most("max_q_over_p"),
            "max_q_over_p_15ms": most("max_q_over_p_15ms"),
            "max_unloading": most("max_unloading"),
            "mode_load": float(at.info["mode_load"]) if at is not None else float("nan"),
            "max_lift_m": most("max_lift_m"), "max_y_wr_m": most("max_y_wr_m"),
            "rocking": bool(at.info["rocking"] if at is not None
                            else any(c.info["rocking"] for c in cars)),
            "side_lift_m": float(max(max(c.info["side_lift_m"]) for c in cars)),
            "wall_s": float(wall),
            **{"margin_" + k: float(max(c.info["margins"][k] for c in cars))
               for k in cars[0].info["margins"]}})


class RecordRunner:
    """Runs of one record on one structure at any scale and polarity (thread-safe); a call
    returns the run's record. With ``o.train`` the model is the train's."""

    def __init__(self, o: RecordOptions, period: float | None = None, stop=None):
        from derail.run.assembly import build_model, static_equilibrium
        from derail.run.scenario import load_scenario
        from derail.track.curve import curve_of

        self.opts = o
        self.stop = stop or threading.Event()
        sc = load_scenario(scenario_for(o, period))
        if o.duration_s is None:
            sc.data["duration"] = record_duration(o)
        self.duration = float(sc.data["duration"])
        self.curve = curve_of(sc.data["track"])  # a run's table scaled in the ground's axes
        self.train = None
        if o.train is not None:
            from derail.run.trainset import build_train

            t = o.train
            self.train = build_train(sc, t["cars"], t["train"], t["joints"],
                                     car_delay_s=t["car_delay_s"])
            return
        self.model = static_equilibrium(build_model(sc))

    def _scaled(self, ttab, scale: float, polarity: int) -> np.ndarray:
        """The table at ``scale`` with the ground's horizontal motion along ``polarity`` (on a
        curve: scaled in the ground's axes, then resolved into the track's plane)."""
        curve = self.curve
        tt = ttab.copy() if curve is None else curve.in_track_plane(ttab, inverse=True)
        tt[[L.TT_LAT, L.TT_LAT_V]] *= polarity * scale
        tt[[L.TT_VER, L.TT_VER_V]] *= scale
        return np.ascontiguousarray(tt if curve is None else curve.in_track_plane(tt))

    def run(self, scale: float, polarity: int):
        """The run at ``scale`` and ``polarity``: the car's Result, or a train's TrainResult."""
        from derail.run.simulate import RunInterrupted, simulate

        if self.stop.is_set():
            raise RunInterrupted("the study is stopping")
        if self.train is not None:
            from derail.run.trainset import simulate_train

            tm = self.train
            tt = self._scaled(tm.args[4], scale, polarity)
            cars = [dataclasses.replace(m, ttab=tt) for m in tm.cars]
            tm = dataclasses.replace(tm, cars=cars, args=tm.args[:4] + (tt,) + tm.args[5:])
            return simulate_train(None, model=tm, duration_s=self.duration, stop=self.stop)
        model = dataclasses.replace(self.model,
                                    ttab=self._scaled(self.model.ttab, scale, polarity))
        return simulate(model.scenario, model=model, duration_s=self.duration, stop=self.stop)

    def result(self, scale: float, polarity: int):
        """The whole run (a ``Result``) at ``scale`` and ``polarity``: of the car, or of a
        train's car that derailed first (its front car where none did)."""
        res = self.run(scale, polarity)
        if self.train is None:
            return res
        return res.cars[max(res.derail_car, 1) - 1]

    def __call__(self, scale: float, polarity: int) -> ScaleRun:
        res = self.run(scale, polarity)
        if res.status not in (0, 1):
            raise DivergedRun(f"the run at scale {scale:g}, polarity {polarity:+d} diverged "
                             f"(status {res.status}): the model cannot follow this shaking "
                             "(a diverged run is never a point); lower `scale_max`")
        cars = res.cars if self.train is not None else [res]
        at = res if self.train is None else (cars[res.derail_car - 1] if res.derailed
                                             else None)
        return ScaleRun(scale=scale, polarity=polarity, derailed=bool(res.derailed),
                        mode=res.derail_mode, wheel=int(res.derail_wheel),
                        car=int(res.derail_car) if self.train is not None else 0,
                        rocking=bool(at.derail_rocking) if at is not None else False,
                        time_s=float(res.derail_time) if res.derailed else float("nan"),
                        max_q_over_p=float(max(np.max(c.indices()["max_q_over_p"])
                                               for c in cars)),
                        **{"margin_" + k: float(max(c.info["margins"][k] for c in cars))
                           for k in cars[0].info["margins"]})
