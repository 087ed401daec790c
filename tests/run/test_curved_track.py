"""A car standing in the body of a curve (derail.track.curve in the assembly): at the balance
speed its wheels are loaded alike; under a cant deficiency or excess the loads move to the
outer or inner rail by the whole car's moment balance; a curve of infinite radius is straight
track to the last bit; a study on the curve at the balance speed is straight track shaken by
the ground's motion resolved into the canted plane."""

import math

import numpy as np
import pytest

from derail.kernels import layout as L
from derail.run.assembly import build_model, evaluate, static_equilibrium
from derail.run.simulate import simulate

CURVE = {"radius": 4000.0, "cant": 0.2, "hand": "right"}


def _at_rest(speed_kmh, curve=CURVE):
    """The model at rest and its wheels' work array (``curve`` None: straight track)."""
    track = {"curve": curve} if curve else {}
    m = static_equilibrium(build_model({"duration": 1.0, "speed_kmh": speed_kmh,
                                        "track": track}))
    return m, evaluate(m, m.y_static)[1]


def test_at_the_balance_speed_the_wheels_are_loaded_alike():
    """261.5 km/h balances R 4,000 m with 200 mm: every wheelset's left and right loads within
    1 % (the issue's check), each 1 / cos theta of the straight track's (the plane carries the
    weight and the centripetal force)."""
    m, work = _at_rest(261.52)
    assert m.track_info["curve"]["cant_deficiency_m"] == pytest.approx(0.0, abs=2e-4)
    p = work[:, L.W_P]
    assert np.all(np.abs(p[0::2] - p[1::2]) <= 0.01 * p[1::2])
    straight = _at_rest(261.52, curve=None)[1][:, L.W_P]
    theta = m.track_info["curve"]["cant_angle_rad"]
    assert p.sum() == pytest.approx(straight.sum() / math.cos(theta), rel=2e-3)


@pytest.mark.parametrize("speed_kmh", [300.0, 200.0])
def test_a_cant_deficiency_moves_the_load_between_the_rigid_car_and_newton(speed_kmh):
    """300 km/h (63 mm deficiency): the outer (left) wheels carry more; 200 km/h (excess): the
    inner. The load moved, times the contact points' half spacing b, is at least the rigid
    car's closed form, the lateral loads m a_y at their CG heights over the rail, and at most
    that plus the moment of the weights m g' over the lateral shift the suspension let each
    mass take (Newton for the whole car); docs/track.md says how much of the lean the model's
    linear kinematics carry."""
    m, work = _at_rest(speed_kmh)
    veh, y = m.vehicle, m.y_static
    ay = m.track_info["curve"]["lateral_acceleration_m_s2"]
    g = m.grav[L.body_dof_slot(L.CB_Z)] / -veh["car_body.mass"]  # g' of the plane
    p = work[:, L.W_P]
    moved = (p[1::2].sum() - p[0::2].sum()) * m.par[L.P_ROLL_ARM]
    masses = ([(veh["car_body.mass"], veh["car_body.cg_height"], L.body_dof_slot(L.CB_Y))]
              + [(veh["truck.mass"], veh["truck.cg_height"], L.truck_dof(k, L.TR_Y))
                 for k in range(2)]
              + [(veh["wheelset.mass"], veh["wheelset.wheel_radius"],
                  L.wheelset_dof(j, L.WS_Y)) for j in range(4)])
    rigid = sum(mass * ay * h for mass, h, _ in masses)
    lean = sum(mass * g * y[d] for mass, _, d in masses)
    assert np.sign(moved) == np.sign(ay) == np.sign(lean)
    assert abs(rigid) <= abs(moved) <= abs(rigid + lean)


def test_a_curve_of_infinite_radius_is_straight_track():
    sc = {"duration": 0.5, "excitation": {"lateral": {"type": "artificial", "amplitude": 0.1,
                                                       "frequency": 1.5, "t_start": 0.0}}}
    straight = simulate(sc)
    inf = simulate({**sc, "track": {"curve": {"radius": math.inf, "cant": 0.2}}})
    np.testing.assert_array_equal(inf.state, straight.state)
    assert "curve" not in inf.info and "curve" in simulate(
        {**sc, "track": {"curve": CURVE}}).info


@pytest.mark.slow
def test_at_the_balance_speed_the_limit_is_straight_tracks_shaken_in_the_plane():
    """The issue's check: on R 4,000 m, 200 mm at 260 km/h, 1.5 Hz, the limit amplitude A of the
    ground's horizontal motion is straight track's at 260 km/h shaken laterally by A cos theta
    and vertically by A sin theta (a left-hand curve: the plane rises toward the right, so
    the normal motion is in phase), within 3 % (3.4 mm: both found to 2 mm)."""
    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.curves.limit_curve import limit_curve

    theta = math.asin(0.2 / 1.5)

    def limit(**kw):
        opts = CurveOptions(frequencies=[1.5], speed_kmh=260.0, tol_m=2e-3, **kw).validated()
        return limit_curve(opts)[0]["limit_amplitude_m"]

    on_curve = limit(scenario={"track": {"curve": {**CURVE, "hand": "left"}}})
    straight = limit(vertical_ratio=math.tan(theta)) / math.cos(theta)
    assert on_curve == pytest.approx(straight, rel=0.03)


def test_a_train_of_one_on_the_curve_is_the_car_on_it():
    from derail.run.trainset import simulate_train

    sc = {"duration": 0.5, "speed_kmh": 300.0, "track": {"curve": CURVE},
          "excitation": {"lateral": {"type": "artificial", "amplitude": 0.1, "frequency": 1.5,
                                     "t_start": 0.0}}}
    np.testing.assert_array_equal(simulate_train(sc, cars=1).cars[0].state, simulate(sc).state)


def test_a_record_on_a_curve_runs_both_polarities():
    """The curve's outer rail is on one side: the other polarity is no mirror image."""
    from derail.studies.records.record_limit import asymmetry
    from derail.studies.records.record_options import RecordOptions

    o = RecordOptions("kobe-ns", scenario={"track": {"curve": CURVE}}).validated()
    assert "a curve" in asymmetry(o)
    assert asymmetry(RecordOptions("kobe-ns").validated()) == ""
