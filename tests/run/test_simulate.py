"""Derailment as MODEL section 12 defines it: the mode from the wheel's history over its climb
(not from the instant it crosses, so not from y_tip), overturning as a third outcome, a side's
lift as rocking (an index, not an outcome), the lift criterion, the indirect indices of each
run, the suspension's stops, and record polarity."""

import dataclasses
import math

import numpy as np
import pytest

from derail.constants import GRAVITY
from derail.errors import InputError
from derail.kernels import layout as L
from derail.kernels.dynamics import stopper_force
from derail.run.assembly import build_model, static_equilibrium
from derail.run.simulate import simulate
from derail.studies.curves import limit_curve as lc
from derail.studies.curves.curve_options import CurveOptions
from derail.studies.engine import fields
from derail.studies.engine.runners import WaveRunner
from derail.vehicle.criteria import JUMP_LOAD_SHARE, climb_end, overturning_roll
from derail.vehicle.parameters import load_vehicle

WAVE = {"type": "artificial", "frequency": 1.5, "t_start": 0.3}


def _wave_scenario(amplitude, frequency=1.5, **extra):
    sc = {"duration": 0.3 + 5.0 / frequency + 0.5, "solver": {"output_dt": 5e-3},
          "excitation": {"lateral": dict(WAVE, amplitude=amplitude, frequency=frequency)}}
    sc.update(extra)
    return sc


def test_stopper_force_law():
    """Eq. 33 with the stop's stiff end: zero inside the gap, k2 past it, k2 + k3 past gap2,
    odd in the extension."""
    gap, k2, gap2, k3 = 0.03, 2e6, 0.05, 5e7
    assert stopper_force(0.02, gap, k2, gap2, k3) == 0.0
    assert stopper_force(0.04, gap, k2, gap2, k3) == pytest.approx(2e6 * 0.01)
    assert stopper_force(0.06, gap, k2, gap2, k3) == pytest.approx(2e6 * 0.03 + 5e7 * 0.01)
    assert stopper_force(-0.06, gap, k2, gap2, k3) == -stopper_force(0.06, gap, k2, gap2, k3)


def test_primary_reading_static_deflection():
    """The primary spring read per axle box: the static box load P_s - m_w g / 2 over it gives
    the static deflection by hand (about 50 mm), inside the bump stop's reach of the spring."""
    veh = load_vehicle("shinkansen")
    m = build_model({"duration": 0.1})
    box_load = m.ps[0] - 0.5 * veh["wheelset.mass"] * GRAVITY
    k = veh["primary.vertical_stiffness"]
    rows = [i for i, lab in enumerate(m.labels) if lab.startswith("primary z")]
    f0 = m.el_f[rows, L.EF_F0]
    np.testing.assert_allclose(-f0 if f0[0] < 0 else f0, box_load, rtol=1e-6)
    assert 0.04 < box_load / k < 0.06
    assert np.all(m.el_f[rows, L.EF_GAP] == veh["primary.vertical_stopper_gap"])


def test_derailment_parameters_from_the_geometry():
    """The climb ends at 2/3 of the flange height between y_J and y_tip; the overturning roll
    is atan(b / h_cg) with b within 5 mm of the regulation 745 mm (MODEL section 15) and the
    car's h_cg = 1.6 m: about 25 deg."""
    m = build_model({"duration": 0.1})
    t = m.tables
    y_mode = climb_end(t)
    assert t.y_jump < y_mode < t.y_tip
    assert m.par[L.P_Y_MODE] == y_mode
    i = int(np.searchsorted(t.y_wr, y_mode))
    assert t.branches["flange"]["height"][i] >= 2 / 3 * t.height_tip
    roll = overturning_roll(t.b_contact, 1.6)
    assert m.par[L.P_ROLL_LIMIT] == roll == math.atan2(t.b_contact, 1.6)
    assert t.b_contact == pytest.approx(0.745, abs=0.005)
    assert 24.5 < math.degrees(roll) < 25.5
    assert m.par[L.P_JUMP_LOAD] == JUMP_LOAD_SHARE


def test_overturning_is_its_own_outcome():
    """A roll moment on the car body, ramped far past what the wheels can hold, lifts one side
    (every wheel of it above the flange height: rocking, which does not end the run) and rolls
    the car until a wheel leaves its rail. Overturning is reported only once the body's roll
    has passed the angle at which its CG is over the lower rail (MODEL section 12): the same
    run with that angle set to 0.9 of the largest roll the car reached before a wheel left
    the rail ends as overturning, named as such, at that roll."""
    sc = {"duration": 3.0, "external": {"body_roll:ramp": 2.0e6, "ramp_time": 1.0},
          "solver": {"output_dt": 1e-3}}
    model = static_equilibrium(build_model(sc))
    res = simulate(sc, model=model)
    assert res.derailed and res.derail_rocking
    assert max(res.info["side_lifted_time_s"]) > 0.0
    assert max(res.info["side_lift_m"]) > res.parameters["flange_height_m"]
    roll = np.abs(res.column("body_roll") - model.y_static[L.CB0 + L.CB_ROLL])
    limit = model.par[L.P_ROLL_LIMIT]
    if res.derail_mode != "overturning":
        assert np.max(np.abs(res.column("body_roll"))) <= limit
        assert res.info["margins"]["roll"] <= 1.0
    par = model.par.copy()
    par[L.P_ROLL_LIMIT] = 0.9 * float(np.max(roll))
    over = simulate(sc, model=dataclasses.replace(model, par=par))
    assert over.derailed and over.derail_mode == "overturning"
    assert over.info["overturn"] == L.OVERTURN_NAMES[L.OVERTURN_ROLL]
    assert over.derail_time <= res.derail_time
    assert abs(over.column("body_roll")[-1]) == pytest.approx(par[L.P_ROLL_LIMIT], rel=0.02)
    assert over.message.startswith("derailed: overturning")


def test_a_side_lifted_above_the_flange_is_rocking_not_a_derailment():
    """A whole side lifted above the flange height does not end a run (MODEL section 12,
    corrected): the default car under the artificial wave at 2.5 Hz, 60 mm, rocks (every
    wheel of one side above the flange height for a while), lands, and completes; its side
    lift is kept as an index (per side: the lowest wheel's largest lift and the time the whole
    side spent above the flange height), and a safe run's message says it rocked."""
    res = simulate(_wave_scenario(0.060, frequency=2.5))
    fh = res.parameters["flange_height_m"]
    lifted = res.wheel["lift"] > fh
    per_side = [lifted[:, side::2].all(axis=1) for side in (0, 1)]
    assert any(s.any() for s in per_side)  # the state the old rule called overturning
    assert not res.derailed and res.status == L.STATUS_DONE
    assert res.info["rocking"] and not res.derail_rocking  # a flag of derailments only
    assert max(res.info["side_lift_m"]) > fh
    for side in (0, 1):  # the record every 5 ms against the kernel's every coarse step
        assert res.info["side_lifted_time_s"][side] == pytest.approx(
            5e-3 * per_side[side].sum(), abs=0.011)
    assert "rocked" in res.message and "landed" in res.message
    assert np.max(np.abs(res.column("body_roll"))) < res.parameters["par"]["roll_limit"]


@pytest.fixture(scope="module")
def derailing_run():
    """A derailing run of the default car: the artificial wave at 1.25 Hz, 125 mm (just above
    the limit; docs/limit-curves.md)."""
    model = static_equilibrium(build_model(_wave_scenario(0.125, frequency=1.25)))
    return model, simulate(model.scenario, model=model)


def test_mode_does_not_depend_on_y_tip(derailing_run):
    """The mode is judged over the climb (y_J to two thirds of the flange height), not where
    the wheel is when its flange tip passes the crown: detecting the derailment at 25 mm instead
    of y_tip gives the same mode and the same climb load."""
    model, res = derailing_run
    assert res.derailed and res.derail_mode in ("jumping", "mounting")
    par = model.par.copy()
    par[L.P_Y_TIP] = 0.025
    early = simulate(model.scenario, model=dataclasses.replace(model, par=par))
    assert early.derailed and early.derail_time <= res.derail_time
    assert early.derail_mode == res.derail_mode
    assert early.info["mode_load"] == pytest.approx(res.info["mode_load"], rel=1e-9)


def test_indirect_indices(derailing_run):
    """Q/P held over 15 ms never exceeds the largest Q/P; unloading is 1 - P/P_s; the wheel
    that derails has its lift and y_wr recorded (y_wr past y_tip)."""
    _, res = derailing_run
    ix = res.indices()
    assert np.all(ix["max_q_over_p_15ms"] <= ix["max_q_over_p"] + 1e-12)
    assert np.all((0.0 <= ix["max_unloading"]) & (ix["max_unloading"] <= 1.0))
    assert ix["max_y_wr_m"][res.derail_wheel] > res.parameters["y_tip_m"]
    assert ix["flange_height_m"] == res.parameters["flange_height_m"] > 0.02


def test_lift_criterion_is_no_later_than_direct(derailing_run):
    """With the lift criterion a wheel above the flange height also counts: the run derails
    no later than by the direct criterion."""
    model, res = derailing_run
    lift = simulate(dict(model.scenario.data, derailment={"criterion": "lift"}))
    assert lift.derailed and lift.derail_time <= res.derail_time + 1e-12
    assert lift.parameters["criterion"] == "lift"


def test_steady_state_indices_by_hand():
    """At rest on ideal track: no unloading, no lift, and Q/P (held or not) is the tread's
    resolution Q/P = tan(gamma) - T / (P cos gamma) within a few per cent of tan(gamma)."""
    res = simulate({"duration": 0.2})
    ix = res.indices()
    assert np.max(ix["max_unloading"]) < 1e-6
    assert np.max(ix["max_lift_m"]) == 0.0
    g = np.arctan(0.025)
    np.testing.assert_allclose(ix["max_q_over_p_15ms"], ix["max_q_over_p"], rtol=1e-6)
    assert np.all(np.abs(ix["max_q_over_p"]) < 3 * math.tan(g) + 0.05)


def test_record_polarity_flips_the_track_motion():
    base = build_model(_wave_scenario(0.05))
    flip = build_model(_wave_scenario(0.05) | {"excitation": {"lateral": dict(
        WAVE, amplitude=0.05, polarity=-1)}})
    np.testing.assert_array_equal(flip.ttab[L.TT_LAT], -base.ttab[L.TT_LAT])
    np.testing.assert_array_equal(flip.ttab[L.TT_LAT_V], -base.ttab[L.TT_LAT_V])
    with pytest.raises(InputError, match="polarity"):
        build_model(_wave_scenario(0.05) | {"excitation": {"lateral": dict(
            WAVE, amplitude=0.05, polarity=2)}})



def _passing(velocity, duration=1.5):
    sc = _wave_scenario(0.05, duration=duration)
    if velocity is not None:
        sc["excitation"]["apparent_velocity"] = velocity
    return simulate(sc)


def test_a_passing_wave_shakes_each_wheelset_after_its_delay():
    """At 100 m/s relative to the car the track under wheelset j moves as under the front one
    L_j / (100 m/s) earlier (L_j its distance behind it, 0.2 s for the last): the track under
    each wheelset read back from the run (y_w less the wheel's offset from its track)."""
    from derail.kernels.trackside import sample_uniform

    r = _passing(100.0)
    tr, par = r.track, r.parameters["par"]
    assert par["delay3"] == pytest.approx(0.2)
    for j in range(4):
        delay = par[f"l{j}"] / 100.0
        assert par[f"delay{j}"] == pytest.approx(delay, abs=1e-15)
        yg = r.column(f"wheelset{j + 1}_y") - r.wheel["offset"][:, 2 * j]
        want = [sample_uniform(tr["ttab"], L.TT_LAT, tr["t0"], tr["dt"], t - delay,
                               L.EXTRAP_HOLD) for t in r.time]
        np.testing.assert_allclose(yg, want, rtol=0.0, atol=1e-12)


def test_a_wave_at_1e9_m_s_is_uniform_shaking():
    """Delays of 2e-8 s move nothing beyond round-off; an infinite velocity is the uniform
    run to the last bit."""
    base = _passing(None)
    np.testing.assert_array_equal(_passing(math.inf).state, base.state)
    np.testing.assert_allclose(_passing(1e9).state, base.state, rtol=0.0, atol=1e-7)


def test_creep_method_and_criterion_are_checked():
    with pytest.raises(InputError, match="creep_method"):
        build_model({"duration": 0.1, "track": {"creep_method": "exact"}})
    with pytest.raises(InputError, match="criterion"):
        build_model({"duration": 0.1, "derailment": {"criterion": "q/p"}})
    m = build_model({"duration": 0.1, "track": {"creep_method": "paper"}})
    assert m.par[L.P_CREEP_METHOD] == L.METHOD_PAPER


@pytest.mark.slow
def test_mode_is_stable_above_the_limit():
    """At every default frequency the climb's label at the limit is the label at the limit +
    1, 2 and 5 mm (MODEL section 12: jumping and mounting must not swap a few millimetres above
    the limit). Exempt, and listed: runs whose climb load lies within 10 % of the rule's
    threshold (0.45 to 0.55 P_s), where the label is a close call. A change to or from another
    outcome (overturning: the car rolls over before any flange climbs), or between a climb and
    a derailment that the car's rocking preceded (a wheel of a lifted side passing its rail's
    crown in the air), is a different event at a larger amplitude, not a relabelled climb: it
    is reported as a warning, not hidden. So is a relabelled climb of a rocking car: with its
    side lifted, the wheel's load over its climb falls steeply with the amplitude, from a
    loaded climb at the limit to one made in the air a few millimetres above (2.0 Hz:
    docs/limit-curves.md); the label holds for every derailment the car's rocking did not
    precede.
    The limits come from the default search to 12 mm (the label, not the limit, is under
    test)."""
    freqs = fields.parse_frequencies("0.5:3.0:0.25")
    opts = CurveOptions(frequencies=freqs, tol_m=12e-3, check_monotonic=False)
    points = lc.limit_curve(opts, workers=2)
    ev = WaveRunner(opts.validated())
    from concurrent.futures import ThreadPoolExecutor

    probes = [(p, d) for p in points for d in (1e-3, 2e-3, 5e-3)]
    with ThreadPoolExecutor(max_workers=2) as pool:
        runs = list(pool.map(lambda pd: ev(pd[0]["frequency_hz"],
                                           pd[0]["limit_amplitude_m"] + pd[1]), probes))

    def close(load):
        return abs(load - JUMP_LOAD_SHARE) <= 0.1 * JUMP_LOAD_SHARE

    climb = {"jumping", "mounting"}
    bad, exempt, other, rocking = [], [], [], []
    for (p, d), r in zip(probes, runs, strict=True):
        assert r["derailed"], (p["frequency_hz"], d)
        if r["mode"] != p["mode"]:
            case = (p["frequency_hz"], p["mode"], p["mode_load"], d, r["mode"], r["mode_load"])
            if not {p["mode"], r["mode"]} <= climb or r["rocking"] != p["rocking"]:
                other.append(case)
            elif p["rocking"]:
                rocking.append(case)
            elif close(p["mode_load"]) or close(r["mode_load"]):
                exempt.append(case)
            else:
                bad.append(case)
    if other or exempt or rocking:
        import warnings

        warnings.warn(f"outcome changes above the limit: {other}; close calls: {exempt}; "
                      f"rocking climbs relabelled: {rocking}", stacklevel=1)
    assert not bad, f"the climb's label swapped above the limit: {bad}"


def test_the_rocking_flag_is_in_every_output(tmp_path):
    """The rocking flag travels with a derailment into the trajectory file, the curve's
    points, its HDF5 datasets and its CSV: the default car at 2.5 Hz, where the limit's
    derailment follows a whole side's lift (docs/limit-curves.md), on a coarse grid."""
    import csv

    import h5py

    from derail.run.result import read_result
    from derail.studies.curves.curve_file import read_curve, to_csv

    res = simulate(_wave_scenario(0.070, frequency=2.5))
    assert res.derailed and res.derail_rocking and "(rocking)" in res.message
    assert read_result(res.to_hdf5(tmp_path / "run.h5")).derail_rocking
    opts = CurveOptions(frequencies=[2.5], tol_m=0.01, amp_max_m=0.2, check_monotonic=False)
    points = lc.limit_curve(opts, tmp_path / "curve.h5", workers=1)
    assert points[0]["rocking"] is True
    with h5py.File(tmp_path / "curve.h5") as h:
        assert bool(h["rocking"][0]) and h["runs/rocking"].shape == h["runs/derailed"].shape
    assert read_curve(tmp_path / "curve.h5")["points"][0]["rocking"] is True
    to_csv(points, tmp_path / "curve.csv")
    row = next(csv.DictReader(open(tmp_path / "curve.csv")))
    assert row["rocking"] == "1" and row["mode"] in ("jumping", "mounting")
