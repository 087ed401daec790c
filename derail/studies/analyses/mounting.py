"""Single-wheelset flange-mounting study (paper section 6(1), Figs. 7-10; MODEL 13.1).

One wheelset (lateral, vertical, roll; yaw held at the attack angle) on two rail masses, built
from the vehicle model with every other DOF frozen and the wheelset's primary springs removed:
the same contact, rail and integrator kernels as the vehicle, no copy of them. Loads at the
axle-spring points (lateral spacing 2 b_p), the paper's Fig. 7:

    F_wza = P_s - alpha F_v (right, A side),  F_wzb = P_s + alpha F_v (left),
    F_wy = alpha F_h toward the right rail,    alpha = (t - t0) / t1 from t0 on,

with P_s the static wheel load (the axle-box forces carry P_s less half the wheelset's weight,
so that each wheel carries P_s at rest). Presets: t0 = t1 = 4 s; F_v = F_h = 60 kN for
attack angles >= 0, F_v = 120 kN and F_h = 240 kN below. The right wheel climbs.

Attack angle: that of the right (climbing) wheel, positive when its flange leads into the
rail; in the vehicle's frame the wheelset's yaw is minus the attack angle.

Mounting: the right wheel's flange tip passes the rail crown (y_wr > y_tip). The mounting-limit
Q/P is the largest Q/P of the right wheel up to then (the paper's Fig. 10 "maximum Q/P"); the
Q/P at the start of mounting is taken where the contact leaves the 70 deg flank toward the tip.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np

from derail import __version__
from derail.constants import GRAVITY
from derail.errors import InputError
from derail.io import hdf5_axis, hdf5_column
from derail.kernels.layout import DOF_NAMES, N_DOF, VEHICLE_CREEP_METHODS
from derail.provenance import code_digest
from derail.studies.engine.driver import StudyResult, open_study
from derail.studies.engine.driver import sweep as sweep_cases
from derail.studies.engine.executor import Executor
from derail.studies.engine.store import Store
from derail.vehicle.criteria import nadal_limit

T0 = 4.0
T1 = 4.0


def preset_forces(attack_angle: float) -> tuple[float, float]:
    """(F_v, F_h) [N] of the paper for an attack angle."""
    return (60e3, 60e3) if attack_angle >= 0 else (120e3, 240e3)


@dataclasses.dataclass
class MountingCase:
    attack_angle: float = 0.0
    mu: float = 0.25
    speed_kmh: float = 200.0
    f_v: float | None = None
    f_h: float | None = None
    t0: float = T0
    t1: float = T1
    duration: float = 14.0
    wheel: str = "shinkansen"
    rail: str = "jis60"
    creep_method: str = "fastsim"

    def validated(self) -> MountingCase:
        """This case checked (attack angle in rad, 0 <= mu <= 1); returns it."""
        if not (abs(self.attack_angle) <= 0.2 and math.isfinite(self.attack_angle)):
            raise InputError(f"attack angle is in rad (-0.05 to 0.05 in the paper), got "
                             f"{self.attack_angle}")
        if not (0.0 <= self.mu <= 1.0):
            raise InputError(f"mu must be between 0 and 1, got {self.mu}")
        if not self.speed_kmh > 0:
            raise InputError(f"speed must be > 0 km/h, got {self.speed_kmh}")
        if not (self.t1 > 0 and self.t0 >= 0 and self.duration > self.t0):
            raise InputError("need t1 > 0, t0 >= 0 and a duration longer than t0")

        if self.creep_method not in VEHICLE_CREEP_METHODS:
            raise InputError(f"creep method must be one of {', '.join(VEHICLE_CREEP_METHODS)}, "
                             f"got {self.creep_method!r}")
        return self


def build(case: MountingCase):
    """(model with its statics and the case's initial state, (F_v, F_h)) of the
    single-wheelset model for a case."""
    from derail.kernels import layout as L
    from derail.run.assembly import build_model, static_equilibrium

    case = case.validated()
    sc = {"duration": case.duration, "speed_kmh": case.speed_kmh,
          "track": {"wheel": case.wheel, "rail": case.rail, "friction": case.mu,
                    "creep_method": case.creep_method},
          "solver": {"output_dt": 2e-3, "stop_on_derailment": True}}
    mask = np.zeros(N_DOF, dtype=bool)
    for name in ("wheelset1_y", "wheelset1_z", "wheelset1_roll", "rail1_y", "rail2_y"):
        mask[DOF_NAMES.index(name)] = True
    vehicle = build_model(sc, dof_mask=mask)
    veh = vehicle.vehicle
    ws = L.BODY_WHEELSET0
    keep = (vehicle.el_i[:, L.EI_A] != ws) & (vehicle.el_i[:, L.EI_B] != ws)
    ps = float(vehicle.ps[0])
    f0 = ps - 0.5 * veh["wheelset.mass"] * GRAVITY
    fv, fh = preset_forces(case.attack_angle)
    fv = case.f_v if case.f_v is not None else fv
    fh = case.f_h if case.f_h is not None else fh
    bp = veh["primary.half_spacing"]
    ext0 = np.zeros(N_DOF)
    ext1 = np.zeros(N_DOF)
    ext0[L.wheelset_dof(0, L.WS_Z)] = -2.0 * f0
    # right box at y = -b_p pushes down with f0 - alpha F_v, left box at +b_p with f0 + alpha F_v
    ext1[L.wheelset_dof(0, L.WS_ROLL)] = -2.0 * bp * fv
    ext1[L.wheelset_dof(0, L.WS_Y)] = -fh
    par = vehicle.par.copy()
    par[L.P_EXT_T0] = case.t0
    par[L.P_EXT_T1] = case.t1
    model = static_equilibrium(dataclasses.replace(
        vehicle, el_i=np.ascontiguousarray(vehicle.el_i[keep]),
        el_f=np.ascontiguousarray(vehicle.el_f[keep]),
        labels=[lab for lab, k in zip(vehicle.labels, keep, strict=True) if k],
        ext0=ext0, ext1=ext1, par=par))
    y = model.y_static.copy()
    y[L.wheelset_dof(0, L.WS_YAW)] = -case.attack_angle
    return dataclasses.replace(model, y_static=y), (fv, fh)


def run_case(case: MountingCase) -> dict:
    """Run one case; the record of Fig. 8-10 quantities."""
    from derail.run.simulate import simulate

    model, (fv, fh) = build(case)
    y0 = model.y_static
    res = simulate(model.scenario, model=model)
    p = res.wheel["P"][:, 0]
    q = res.wheel["Q"][:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        qp = np.where(p > 1.0, q / p, np.nan)
    tab = model.tables
    fl = tab.branches["flange"]
    # end of the flank: past the largest flange angle, where gamma has fallen by 1 deg
    sel = (tab.y_wr > tab.y_jump) & (fl["valid"] > 0)
    i_max = int(np.argmax(np.where(sel, fl["gamma"], -1.0)))
    after = np.flatnonzero((np.arange(tab.y_wr.size) > i_max)
                           & (fl["gamma"] < fl["gamma"][i_max] - math.radians(1.0)))
    y_start = float(tab.y_wr[after[0]]) if after.size else float("nan")
    ywr = res.wheel["y_wr"][:, 0]
    k_start = np.flatnonzero(ywr > y_start)
    mounted = bool(res.derailed and res.derail_wheel == 0)
    finite = np.isfinite(qp)
    limit = float(np.max(qp[finite])) if finite.any() else float("nan")
    g = tab.flange_angle
    return {"attack_angle_rad": case.attack_angle, "mu": case.mu, "f_v_N": fv, "f_h_N": fh,
            "creep_method": case.creep_method,
            "mounted": mounted, "mounting_time_s": float(res.derail_time) if mounted
            else float("nan"),
            "limit_q_over_p": limit,
            "q_over_p_at_start": float(qp[k_start[0]]) if k_start.size and
            np.isfinite(qp[k_start[0]]) else float("nan"),
            "flange_angle_rad": g,
            "nadal_q_over_p": nadal_limit(g, case.mu),
            "message": res.message,
            "time": res.time, "q_over_p": qp, "y_wr": ywr,
            "lateral_m": res.column("wheelset1_y") - y0[DOF_NAMES.index("wheelset1_y")],
            "contact": res.wheel["contact"][:, 0]}


SERIES = ("time", "q_over_p", "y_wr", "lateral_m", "contact")
SERIES_UNITS = {"time": "s", "q_over_p": "1", "y_wr": "m", "lateral_m": "m",
                "contact": "0 air, 1 tread, 2 two-point, 3 flange"}


KIND = "mounting study"


def sweep(angles, mus, *, workers: int | None = None, out=None, progress=None,
          fresh: bool = False, scheduler=None, **kw) -> StudyResult:
    """All (attack angle, mu) cases, on threads (the run loop releases the GIL) or Dask.

    Parameters
    ----------
    angles : list of float
        Attack angles [rad] of the climbing wheel.
    mus : list of float
        Friction coefficients.
    workers, scheduler, fresh
        As for ``limit_curve``.
    out : str or Path, optional
        The study's HDF5 file, rewritten after every case (its time series included); a
        rerun with the same cases resumes from it.
    progress : callable, optional
        ``progress(done, total, note)`` after each case (as every study calls it).
    **kw
        Other ``MountingCase`` fields (``speed_kmh``, ``creep_method``, ...).

    Returns
    -------
    StudyResult
        A record per case (mu by mu, angles in order): the mounting-limit Q/P, whether and
        when the wheel mounted, Nadal's limit, and the time series.

    Examples
    --------
    >>> from derail.studies.analyses.mounting import preset_forces
    >>> preset_forces(0.0)
    (60000.0, 60000.0)
    """
    cases = [MountingCase(attack_angle=float(a), mu=float(m), **kw).validated()
             for m in mus for a in angles]
    if not cases:
        raise InputError("no cases: give at least one attack angle and one mu")
    executor = Executor(workers, scheduler)
    with open_study(_store(out, cases) if out is not None else None, fresh) as store:
        read = dict(store.points) if store is not None else {}

        def solve(k, finished, report):
            rec = {"case": k, **run_case(cases[k])}
            finished(rec)
            return [rec]

        done = sweep_cases(executor, [k for k in range(len(cases)) if k not in read], solve,
                           lambda k: (_case_task, dataclasses.asdict(cases[k]), k),
                           store=store, key=lambda r: r["case"], total=len(cases),
                           progress=progress, describe=_describe,
                           known=read, read_back_note="")
        recs = tuple({k: v for k, v in done[i].items() if k != "case"}
                     for i in range(len(cases)))
        return StudyResult(points=recs, out=Path(out) if out is not None else None,
                           runs=len(cases) - len(read), read_back=len(read))


def _describe(rec) -> str:
    return (f"{rec['attack_angle_rad']:+.3f} rad, mu {rec['mu']:g}: "
            + ("mounted" if rec["mounted"] else "not mounted")
            + f", limit Q/P {rec['limit_q_over_p']:.3g}")


def _case_task(case_dict, k):
    """One Dask task: one case's record."""
    return [{"case": k, **run_case(MountingCase(**case_dict))}]


def _store(path, cases):
    """The study's store: a record per case, its time series as datasets in group caseNNN."""
    from derail.run.scenario import scenario_inputs

    first = cases[0]
    prov = {**scenario_inputs({"track": {"wheel": first.wheel, "rail": first.rail}}),
            "cases": json.dumps([dataclasses.asdict(c) for c in cases], sort_keys=True),
            "package code": code_digest(), "derail version": __version__}
    return Store(path, KIND, prov, key=lambda p: int(p["case"]),
                 options={"cases": [dataclasses.asdict(c) for c in cases]},
                 layout=_layout, total=len(cases), arrays=SERIES, reread=_reread)


def _layout(h, recs) -> None:
    """A summary column per quantity along the cases; every case's time series in group
    caseNNN (NNN: its place in the study)."""
    case = hdf5_axis(h, "case", np.array([r["case"] for r in recs], dtype=np.int64), "1",
                     "case (attack angle, mu); its series in group caseNNN")
    for k, unit in (("attack_angle_rad", "rad"), ("mu", "1"), ("f_v_N", "N"),
                    ("f_h_N", "N"), ("limit_q_over_p", "1"), ("q_over_p_at_start", "1"),
                    ("nadal_q_over_p", "1"), ("mounting_time_s", "s"),
                    ("flange_angle_rad", "rad")):
        hdf5_column(h, k, np.array([r[k] for r in recs], dtype=float), case, unit,
                    k.replace("_", " "))
    hdf5_column(h, "mounted", np.array([r["mounted"] for r in recs], dtype=np.int8), case,
                "1", "the wheel mounted the rail", flag_values=np.array([0, 1], np.int8),
                flag_meanings="not_mounted mounted")
    for r in recs:
        g = h.create_group(f"case{int(r['case']):03d}")
        g.attrs["summary"] = json.dumps(summary(r), default=float)
        t = hdf5_axis(g, "time", np.asarray(r["time"]), "s", "time")
        for k in SERIES[1:]:
            d = g.create_dataset(k, data=r[k], compression="gzip")
            d.attrs["units"] = SERIES_UNITS[k]
            d.attrs["long_name"] = k.replace("_", " ")
            if k == "contact":
                d.attrs["units"] = "1"
                d.attrs["flag_values"] = np.arange(4, dtype=np.int8)
                d.attrs["flag_meanings"] = "air tread two_point flange"
            d.dims[0].attach_scale(t)


def _reread(path, points) -> list:
    """The records read back with their time series (from their caseNNN groups)."""
    import h5py

    out = []
    with h5py.File(path, "r") as h:
        for p in points:
            g = h.get(f"case{int(p['case']):03d}")
            if g is None:
                raise ValueError(f"case {p['case']} has no time series")
            out.append({**p, **{k: np.asarray(g[k][()]) for k in SERIES}})
    return out


def summary(rec: dict) -> dict:
    """A case's record without its time series."""
    return {k: v for k, v in rec.items() if k not in SERIES and k != "case"}
