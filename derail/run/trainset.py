"""A train of cars run as one (issue 51): the scenario's car repeated, the cars joined at their
ends by a train file's couplers and inter-car dampers (``derail.vehicle.couplers``), each car a
block of the flat state of ``kernels.train``, each wheelset shaken where it stands (the
scenario's ``excitation.apparent_velocity`` delays the shaking along the whole train). A car
alone is this with one car: ``simulate_train(sc, cars=1)`` is ``simulate(sc)``.
"""

from __future__ import annotations

import dataclasses
import math
import time as _time

import numpy as np

from derail.errors import InputError, finite_number, known_keys
from derail.kernels import layout as L
from derail.run.assembly import Model, build_model, irregularity_table, with_statics
from derail.run.result import wheel_label
from derail.run.simulate import _integrate, _side_lift_note, car_result
from derail.track.excitation import passage_delays
from derail.vehicle.couplers import TrainSpec, check_cars, joint_elements, load_train


@dataclasses.dataclass(frozen=True)
class TrainModel:
    """The cars' models (each at its place along the line, its shaking delayed for it), the
    train file, and the stacked arrays ``kernels.train.run`` takes."""

    cars: list
    spec: TrainSpec
    args: tuple
    labels: list
    passing: np.ndarray  # each wheelset's delay by the passing wave alone [s], car by car

    @property
    def y_static(self) -> np.ndarray:
        """The train at rest: each car's static state (the joints carry no static load: the
        cars are alike and stand at one height)."""
        return np.concatenate([m.y_static for m in self.cars])


@dataclasses.dataclass(frozen=True)
class TrainResult:
    """A train's run: each car's Result (``cars[c]``, its trajectory, wheels and indices) and
    the train's outcome, its first derailment named by car and wheel."""

    cars: list
    status: int  # the train's (layout.STATUS_*): a car that did not derail stopped with it
    derailed: bool
    derail_car: int
    derail_wheel: int
    derail_mode: str
    derail_time: float
    message: str
    info: dict

    @property
    def state_names(self) -> list:
        """The train's state columns: each car's (layout.STATE_NAMES) after its "carN_"."""
        return [f"car{c + 1}_{n}" for c in range(len(self.cars)) for n in L.STATE_NAMES]

    def column(self, name: str) -> np.ndarray:
        """A state column of one car by its train name, ``"car2_body_roll"`` (cars counted
        from 1, front first; after the prefix the car's own names, ``Result.column``)."""
        head, _, rest = str(name).partition("_")
        c = head.removeprefix("car")
        if not (head.startswith("car") and c.isdigit() and 1 <= int(c) <= len(self.cars)):
            raise InputError(f"no column {name!r}: a train's columns are car1_... to "
                             f"car{len(self.cars)}_... followed by a car's own name "
                             "(car2_body_roll)")
        return self.cars[int(c) - 1].column(rest)


def _refuse_what_a_train_lacks(model: Model, n: int) -> None:
    d = model.scenario.data
    if n > 1 and model.par[L.P_CURVE_ON] > 0 and math.isfinite(model.par[L.P_CURVE_S1]):
        raise InputError("a train runs in a curve's body only for now: each car has its own "
                         "track-following frame, and in a transition the joints between two "
                         "cars' frames would need the frames' relative geometry; drop "
                         "track.curve.start and the transitions")
    if float(d["solver"]["after_derailment"]) > 0.0:
        raise InputError("a train stops at its first derailment for now: set "
                         "solver.after_derailment = 0")
    if d.get("external"):
        raise InputError("a train takes no external forces on its cars for now: drop the "
                         "scenario's [external]")


def per_car(given, n: int, name: str) -> list:
    """``given`` checked as ``n`` numbers >= 0, one per car (front first), as floats."""
    if (isinstance(given, str | bytes) or not hasattr(given, "__len__") or len(given) != n
            or not all(finite_number(v) and v >= 0 for v in given)):
        raise InputError(f"`{name}` must be {n} numbers >= 0, one per car (front first), got "
                         f"{given!r}")
    return [float(v) for v in given]


def car_delays(model: Model, n: int, car_delay_s=None, car_phase_deg=None,
               frequency_hz=None) -> np.ndarray:
    """Each car's own delay of the shaking [s]: ``car_delay_s`` as given, or ``car_phase_deg``
    of the periodic lateral wave of ``frequency_hz`` (default: the scenario's sine or
    artificial wave's; phase / 360 / frequency: a car in anti-phase, 180 deg, shakes half a
    period later); zeros for neither."""
    if car_delay_s is not None and car_phase_deg is not None:
        raise InputError("give each car's shaking a delay (car_delay_s) or a phase "
                         "(car_phase_deg), not both")
    if car_delay_s is not None:
        return np.array(per_car(car_delay_s, n, "car_delay_s"))
    if car_phase_deg is None:
        return np.zeros(n)
    out = np.array(per_car(car_phase_deg, n, "car_phase_deg"))
    if frequency_hz is None:
        lat = model.scenario.data["excitation"].get("lateral") or {}
        if lat.get("type") not in ("sine", "artificial"):
            raise InputError("a car's phase is of a periodic wave (excitation.lateral.type "
                             "sine or artificial); give a record's cars delays (car_delay_s)")
        frequency_hz = float(lat["frequency"])
    return out / 360.0 / float(frequency_hz)


def train_inputs(train: dict | None) -> dict:
    """What a study's numbers depend on of its train (``check_train``'s form): the train
    file's digest, so that an edited file is never taken for the stored one ({} for none)."""
    if not train:
        return {}
    from derail.io import named_file
    from derail.provenance import file_digest
    from derail.vehicle.couplers import TRAIN_DIR

    return {"train file": file_digest(named_file(train["train"], TRAIN_DIR))}


#: what a study's train holds (``check_train``): the fields and their defaults
TRAIN_FIELDS = {"cars": None, "train": "shinkansen_3car", "joints": True,
                "car_phase_deg": None, "car_delay_s": None}


def check_train(given, where: str = "train") -> dict | None:
    """A study's train (``CurveOptions.train``, ``RecordOptions.train``) checked and filled in:
    None (the car alone), or {"cars": N (None: the train file's), "train": the train file or
    name, "joints": bool, "car_phase_deg" or "car_delay_s": one number a car, or None}; an
    InputError names the field. The train file is read to count its cars."""
    if given is None:
        return None
    out = {**TRAIN_FIELDS, **known_keys(given, TRAIN_FIELDS, f"`{where}`")}
    if not isinstance(out["joints"], bool):
        raise InputError(f"`{where}.joints` must be true or false, got {out['joints']!r}")
    if out["cars"] is not None:
        out["cars"] = check_cars(out["cars"], f"{where}.cars")
    n = load_train(out["train"], out["cars"]).cars
    if out["car_phase_deg"] is not None and out["car_delay_s"] is not None:
        raise InputError(f"`{where}`: give each car's shaking a delay (car_delay_s) or a "
                         "phase (car_phase_deg), not both")
    for name in ("car_phase_deg", "car_delay_s"):
        if out[name] is not None:
            out[name] = per_car(out[name], n, f"{where}.{name}")
    out["train"] = str(out["train"])
    return out


def build_train(scenario, cars: int | None = None, train="shinkansen_3car",
                joints: bool = True, car_delay_s=None, car_phase_deg=None) -> TrainModel:
    """The train of ``cars`` (default: the train file's) copies of the scenario's car, each
    ``car.length`` behind the one before, joined by the train file's joints (``joints`` False:
    by nothing, N independent cars). Each wheelset's shaking is delayed by the scenario's
    passing wave and by its car's ``car_delay_s`` or ``car_phase_deg`` (``car_delays``)."""
    spec = load_train(train, cars)
    if not joints:
        spec = spec.without_joints()
    n = check_cars(spec.cars)
    base = with_statics(build_model(scenario))
    _refuse_what_a_train_lacks(base, n)
    offsets = base.par[L.P_L0:L.P_L0 + L.N_WHEELSET]
    along = np.concatenate([offsets + c * spec["car.length"] for c in range(n)])
    wave = passage_delays(along, base.scenario.data["excitation"].get("apparent_velocity"))
    delays = wave + np.repeat(car_delays(base, n, car_delay_s, car_phase_deg), L.N_WHEELSET)
    track = irregularity_table(base.scenario, base.par[L.P_SPEED], along[-1]) if (
        n > 1 and base.par[L.P_USE_IRR] > 0.0) else None  # the whole train's stretch of track
    if track is not None:
        base = dataclasses.replace(base, par=base.par.copy(), xtab=track[2])
        base.par[L.P_X_X0], base.par[L.P_X_DX] = track[0], track[1]
    models = []
    for c in range(n):
        par = base.par.copy()
        par[L.P_L0:L.P_L0 + L.N_WHEELSET] = along[c * L.N_WHEELSET:(c + 1) * L.N_WHEELSET]
        par[L.P_DELAY0:L.P_DELAY0 + L.N_WHEELSET] = delays[c * L.N_WHEELSET:
                                                            (c + 1) * L.N_WHEELSET]
        models.append(dataclasses.replace(base, par=par) if c else base)
    cp_i, cp_f, labels = joint_elements(spec, base.vehicle["car_body.cg_height"], n)
    per_car = [m.train_args() for m in models]
    stacked = [np.ascontiguousarray(np.concatenate([a[k] for a in per_car]))
               for k in (0, 1, 6, 7, 8, 9, 10, 11, 12, 13)]
    par, ps, body_ref, body_dof, minv, grav, ext0, ext1, el_i, el_f = stacked
    cp_dof = np.concatenate([np.where(base.body_dof >= 0, base.body_dof + c * L.N_DOF, -1)
                             for c in range(n)])
    args = (par, ps, base.geo, base.ctab, base.ttab, base.xtab, body_ref, body_dof, minv, grav,
            ext0, ext1, el_i, el_f, cp_i, np.ascontiguousarray(cp_f),
            np.ascontiguousarray(cp_dof))
    return TrainModel(cars=models, spec=spec, args=args, labels=labels,
                      passing=wave)


def shaken(tm: TrainModel, ttab: np.ndarray, t0: float, dt: float,
           car_delay_s=None) -> TrainModel:
    """The train with another track-motion table (``ttab`` from ``t0`` every ``dt`` [s]) and
    each car's own delay ``car_delay_s`` [s] (None: none) on top of the passing wave: what a
    study swaps in per run (the train's statics do not depend on the shaking)."""
    n = len(tm.cars)
    extra = np.zeros(n) if car_delay_s is None else np.asarray(car_delay_s, dtype=float)
    delays = (tm.passing + np.repeat(extra, L.N_WHEELSET)).reshape(n, L.N_WHEELSET)
    par = tm.args[0].copy()
    par[:, L.P_T_T0] = t0
    par[:, L.P_T_DT] = dt
    par[:, L.P_DELAY0:L.P_DELAY0 + L.N_WHEELSET] = delays
    cars = [dataclasses.replace(m, par=par[c].copy(), ttab=ttab) for c, m in enumerate(tm.cars)]
    args = (par, tm.args[1], tm.args[2], tm.args[3], ttab) + tm.args[5:]
    return dataclasses.replace(tm, cars=cars, args=args)


def car_wheel_label(car: int, wheel: int) -> str:
    """``"car 2, the right wheel of wheelset 3"`` (car and wheel counted from 1 and 0)."""
    return f"car {car}, {wheel_label(wheel)}"


def simulate_train(scenario, cars: int | None = None, train="shinkansen_3car", *,
                   joints: bool = True, car_delay_s=None, car_phase_deg=None,
                   duration_s: float | None = None, progress=None, stop=None,
                   model: TrainModel | None = None) -> TrainResult:
    """Run a scenario with a train of cars from rest, up to the first derailment of any wheel
    of any car (or the end): ``build_train``'s train, or ``model``. Returns each car's Result
    and the train's outcome."""
    tm = model if model is not None else build_train(scenario, cars, train, joints,
                                                     car_delay_s, car_phase_deg)
    first = tm.cars[0]
    t_end = float(duration_s if duration_s is not None else first.scenario.data["duration"])
    if not t_end > 0:
        raise InputError(f"`duration_s` must be > 0 s, got {t_end}")
    y = tm.y_static.copy()
    t0 = _time.perf_counter()
    run = _integrate(first, y, t_end, progress, stop, train=tm.args)
    wall = _time.perf_counter() - t0
    derailed = run.status == L.STATUS_DERAILED
    wheel = int(run.info[L.I_WHEEL]) if derailed else -1
    car_of = wheel // L.N_WHEEL if derailed else -1
    runs = [_car_run(run, c, car_of) for c in range(len(tm.cars))]
    results = [car_result(m, r, y[c * L.N_STATE:(c + 1) * L.N_STATE], t_end, wall)
               for c, (m, r) in enumerate(zip(tm.cars, runs, strict=True))]
    if derailed:
        local = wheel % L.N_WHEEL
        message = results[car_of].message.replace(
            f"of {wheel_label(local)}", f"of {car_wheel_label(car_of + 1, local)}", 1)
    elif run.status != L.STATUS_DONE:  # diverged, or off the tables: the run says how
        message = f"{len(tm.cars)} cars: {results[0].message}"
    else:
        message = (f"{len(tm.cars)} cars: completed {t_end:g} s without derailment of any car"
                   + "".join(f"; car {c + 1}: {_side_lift_note(r.info)} and landed"
                             for c, r in enumerate(runs) if L.rocked(r.info)))
    return TrainResult(cars=results, status=int(run.status), derailed=derailed,
                       derail_car=car_of + 1 if derailed else 0,
                       derail_wheel=wheel % L.N_WHEEL if derailed else -1,
                       derail_mode=results[car_of].derail_mode if derailed else "",
                       derail_time=float(run.info[L.I_TIME]) if derailed else float("nan"),
                       message=message,
                       info={"cars": len(tm.cars), "train": tm.spec.name, "wall_s": wall,
                             "joints": tm.labels, **run.totals})


def _car_run(run, c: int, derailed_car: int):
    """Car c's share of the train's run: its records, its own margins and side lifts, the
    train's outcome where the derailment is its own (a car that did not derail stopped with
    the train)."""
    from derail.kernels.train import TRAIN_MAXIMA

    info = run.info.copy()
    for slot in TRAIN_MAXIMA:
        info[slot] = run.car_info[c, slot]
    status = run.status
    if status == L.STATUS_DERAILED:
        if c == derailed_car:
            info[L.I_WHEEL] = int(run.info[L.I_WHEEL]) % L.N_WHEEL
        else:
            status = L.STATUS_DONE
            info[L.I_STATUS] = status
    w = slice(c * L.N_WHEEL, (c + 1) * L.N_WHEEL)
    return dataclasses.replace(run, out_y=run.out_y[:, c * L.N_STATE:(c + 1) * L.N_STATE],
                               out_w=run.out_w[:, w], indices=run.indices[w], info=info,
                               status=status)

