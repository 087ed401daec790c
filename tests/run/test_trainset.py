"""A train of cars (derail.run.trainset): one car is the car's run, cars joined by nothing are
that many cars each running as the car alone, the joints carry nothing at rest, and the
shaking of a passing wave reaches each car later by its distance along the train."""

import math

import numpy as np
import pytest

from derail.errors import InputError
from derail.kernels import layout as L
from derail.run.simulate import simulate
from derail.run.trainset import build_train, simulate_train

#: 1.5 Hz, 130 mm: the default car derails (mounting, wheelset 4) at 2.42 s
SC = {"duration": 3.0, "excitation": {"lateral": {"type": "artificial", "amplitude": 0.13,
                                                   "frequency": 1.5, "t_start": 0.5}}}


@pytest.fixture(scope="module")
def car():
    return simulate(SC)


def test_a_train_of_one_car_is_the_car(car):
    one = simulate_train(SC, cars=1)
    np.testing.assert_array_equal(one.cars[0].state, car.state)
    assert one.derailed and car.derailed and one.derail_time == car.derail_time
    assert (one.derail_car, one.derail_wheel) == (1, car.derail_wheel)
    assert one.message.startswith("derailed: mounting of car 1, the right wheel of wheelset 4")


def test_cars_joined_by_nothing_each_run_as_the_car(car):
    """Three cars, no joint: each car's trajectory is the car's to the last bit, and the
    first derailment is the front car's (the cars derail together; the front one is named)."""
    three = simulate_train(SC, cars=3, joints=False)
    for res in three.cars:
        np.testing.assert_array_equal(res.state, car.state)
    assert three.derail_car == 1 and three.derail_time == car.derail_time
    assert not three.cars[1].derailed and three.cars[0].derailed


def test_the_joints_carry_nothing_at_rest():
    """The coupled train at rest: every acceleration as small as the car's alone at its
    static state (the couplers' and dampers' free lengths are the ends' distances at rest)."""
    from derail.kernels.fastsim import GRID_SCRATCH
    from derail.kernels.train import train_rhs
    from derail.run.assembly import evaluate

    tm = build_train(SC, cars=3)
    y = tm.y_static
    n = len(tm.cars)
    dydt = np.zeros_like(y)
    train_rhs(0.0, y, *tm.args, dydt, np.zeros((n * L.N_WHEEL, L.N_WORK)),
              np.zeros((n * L.N_BODY, L.N_FRAME)), np.zeros((n, tm.args[12].shape[1])),
              np.zeros(tm.args[14].shape[0]), np.zeros(n * L.N_DOF), np.empty(GRID_SCRATCH))
    alone = evaluate(tm.cars[0], tm.cars[0].y_static, 0.0)[0]
    for c in range(n):
        np.testing.assert_allclose(dydt[c * L.N_STATE:(c + 1) * L.N_STATE], alone, atol=1e-9)
    assert len(tm.labels) == 5 * (n - 1)


def test_a_passing_wave_reaches_each_car_later_by_its_distance():
    """At 250 m/s the front wheelset of car 2 (25 m behind car 1's) shakes 0.1 s after car 1's;
    a wave at 1e9 m/s moves the coupled train as uniform shaking does (its delays of 2.5-4.5e-8
    s shift no displacement by 1e-7 m; the rail masses' velocities, ringing in contact, by
    their acceleration times the delay); infinity is the uniform run to the last bit."""
    sc = {**SC, "excitation": {**SC["excitation"], "apparent_velocity": 250.0}}
    tm = build_train(sc, cars=3)
    assert tm.cars[1].par[L.P_DELAY0] == pytest.approx(0.1)
    assert tm.cars[2].par[L.P_DELAY0 + 3] == pytest.approx((50.0 + 20.0) / 250.0)
    short = {**SC, "duration": 1.5}
    fast = {**short, "excitation": {**SC["excitation"], "apparent_velocity": 1e9}}
    base = simulate_train(short, cars=2)
    moved = simulate_train(fast, cars=2).cars[1].state
    np.testing.assert_allclose(moved[:, :L.N_DOF], base.cars[1].state[:, :L.N_DOF], rtol=0.0,
                               atol=1e-7)
    inf = {**short, "excitation": {**SC["excitation"], "apparent_velocity": math.inf}}
    np.testing.assert_array_equal(simulate_train(inf, cars=2).cars[1].state,
                                  base.cars[1].state)


@pytest.mark.parametrize("cars", [0, 17, True, 2.0])
def test_a_number_of_cars_is_an_integer_from_1_to_16(cars):
    with pytest.raises(InputError, match="cars must be an integer from 1 to 16"):
        build_train(SC, cars=cars)


def test_what_a_train_does_not_take_yet_is_refused():
    with pytest.raises(InputError, match="after_derailment"):
        build_train({**SC, "solver": {"after_derailment": 1.0}}, cars=2)


def test_a_car_in_anti_phase_shakes_half_a_period_later():
    """RTRI's experiment: the middle car's shaking 180 deg behind at 1.5 Hz is 1/3 s later,
    on top of a passing wave's delay; a phase needs a periodic wave, and one per car."""
    tm = build_train(SC, cars=3, car_phase_deg=[0, 180, 0])
    assert tm.cars[1].par[L.P_DELAY0 + 2] == pytest.approx(1.0 / 3.0)
    assert tm.cars[2].par[L.P_DELAY0] == 0.0
    sc = {**SC, "excitation": {**SC["excitation"], "apparent_velocity": 250.0}}
    both = build_train(sc, cars=3, car_delay_s=[0.0, 0.5, 0.0])
    assert both.cars[1].par[L.P_DELAY0] == pytest.approx(0.1 + 0.5)
    with pytest.raises(InputError, match="3 numbers >= 0, one per car"):
        build_train(SC, cars=3, car_phase_deg=[0, 180])
    with pytest.raises(InputError, match="not both"):
        build_train(SC, cars=3, car_phase_deg=[0, 0, 0], car_delay_s=[0, 0, 0])
    from derail.run.scenario import SCENARIO_DIR

    with pytest.raises(InputError, match="periodic wave"):
        build_train(SCENARIO_DIR / "kobe_200kmh.toml", cars=3, car_phase_deg=[0, 180, 0])


def test_a_train_that_stays_on_says_which_cars_rocked():
    """No car derails: the message says so of the train, and names each car whose side
    rocked off its rails (the bundled Kobe run: the first and the last car among them)."""
    from derail.run.scenario import SCENARIO_DIR

    quiet = simulate_train({"duration": 0.5}, cars=2)
    assert quiet.message == "2 cars: completed 0.5 s without derailment of any car"
    kobe = simulate_train(SCENARIO_DIR / "kobe_200kmh.toml", cars=3)
    assert not kobe.derailed
    assert kobe.message.startswith("3 cars: completed 15 s without derailment of any car; "
                                   "car 1: the right side rocked")
    assert "; car 3: the right side rocked" in kobe.message


def test_a_study_swaps_a_trains_shaking_as_a_new_train_would_take_it():
    """``shaken``: another wave and each car's delay on the built train give the arrays a
    train built with them has (the studies build the train once and swap per run)."""
    from derail.run.trainset import shaken
    from derail.track import excitation as ex

    sc = {**SC, "excitation": {**SC["excitation"], "apparent_velocity": 250.0}}
    built = build_train(sc, cars=3, car_delay_s=[0.0, 0.2, 0.0])
    plain = build_train(sc, cars=3)
    t0, dt, ttab = built.cars[0].par[L.P_T_T0], built.cars[0].par[L.P_T_DT], built.args[4]
    swapped = shaken(plain, ttab, t0, dt, [0.0, 0.2, 0.0])
    np.testing.assert_array_equal(swapped.args[0], built.args[0])
    for c in range(3):
        np.testing.assert_array_equal(swapped.cars[c].par, built.cars[c].par)
    t1, dt1, other = ex.time_table(ex.sine(0.05, 1.0, 3.0, 1e-3, 0.3), None, 1e-3, 3.0)
    moved = shaken(plain, other, t1, dt1)
    assert moved.args[4] is other and moved.cars[2].ttab is other
    np.testing.assert_array_equal(moved.args[0][:, L.P_DELAY0:L.P_DELAY0 + 4],
                                  plain.args[0][:, L.P_DELAY0:L.P_DELAY0 + 4])
    assert (moved.args[0][:, L.P_T_DT] == dt1).all()


@pytest.mark.parametrize(("given", "match"), [
    ([3], "must be a table"),
    ({"cars": 3, "couplers": 1}, "no key 'couplers'"),
    ({"cars": 0}, "train.cars must be an integer from 1 to 16"),
    ({"joints": "yes"}, "train.joints` must be true or false"),
    ({"cars": 3, "car_phase_deg": [0, 180]}, "train.car_phase_deg` must be 3 numbers"),
    ({"car_phase_deg": [0, 1, 0], "car_delay_s": [0, 0, 0]}, "not both"),
    ({"train": "no_such_train"}, "no_such_train"),
])
def test_a_studys_train_is_checked_field_by_field(given, match):
    from derail.run.trainset import check_train

    with pytest.raises(InputError, match=match):
        check_train(given)


def test_a_studys_train_is_filled_in_from_its_file():
    from derail.run.trainset import check_train

    assert check_train(None) is None
    t = check_train({"car_phase_deg": [0, 180, 0]})  # the bundled train has three cars
    assert t == {"cars": None, "train": "shinkansen_3car", "joints": True,
                 "car_phase_deg": [0.0, 180.0, 0.0], "car_delay_s": None}


def test_a_trains_columns_are_named_by_car(car):
    three = simulate_train(SC, cars=3, joints=False)
    np.testing.assert_array_equal(three.column("car2_body_roll"), car.column("body_roll"))
    assert three.state_names[L.N_STATE] == "car2_" + L.STATE_NAMES[0]
    assert len(three.state_names) == 3 * L.N_STATE
    for bad in ("car4_body_roll", "body_roll", "carx_body_roll"):
        with pytest.raises(InputError, match="a train's columns are car1_"):
            three.column(bad)
    with pytest.raises(InputError):
        three.column("car2_no_such_column")


def test_the_joints_pull_the_cars_equal_and_opposite_at_every_step():
    """Newton's third law through a run: a joined train shaken to derailment (1.5 Hz,
    200 mm), at every 5th output step the joints' generalised forces on the car bodies (the
    rates with the joints less those without) sum to zero laterally and vertically (to
    round-off of their kN), and their yaw moments about car 1's centre (car c's centre
    c x 25 m behind) balance to a millionth of the run's largest: what is left is the second-order
    moment of the lengthwise dampers' forces over the cars' lateral offsets."""
    from derail.kernels.fastsim import GRID_SCRATCH
    from derail.kernels.train import train_rhs

    sc = {"duration": 3.0, "excitation": {"lateral": {"type": "artificial", "amplitude": 0.2,
                                                       "frequency": 1.5, "t_start": 0.5}}}
    tm = build_train(sc, cars=3)
    res = simulate_train(sc, model=tm)
    assert res.derailed
    n = len(tm.cars)
    free = tm.args[:14] + (tm.args[14][:0], tm.args[15][:0], tm.args[16])

    def gen(y, args):
        g = np.zeros(n * L.N_DOF)
        train_rhs(0.0, y, *args, np.zeros_like(y), np.zeros((n * L.N_WHEEL, L.N_WORK)),
                  np.zeros((n * L.N_BODY, L.N_FRAME)), np.zeros((n, args[12].shape[1])),
                  np.zeros(args[14].shape[0]), g, np.empty(GRID_SCRATCH))
        return g

    largest = np.zeros(3)
    moment_left = 0.0
    for k in range(0, res.cars[0].time.size, 5):
        j = gen(np.concatenate([c.state[k] for c in res.cars]), tm.args) - gen(
            np.concatenate([c.state[k] for c in res.cars]), free)
        body = j.reshape(n, L.N_DOF)[:, L.CB0:L.CB0 + L.CB_NQ]
        fy, fz = body[:, L.CB_Y], body[:, L.CB_Z]
        mz = body[:, L.CB_YAW] - 25.0 * np.arange(n) * fy
        largest = np.maximum(largest, [abs(fy).max(), abs(fz).max(), abs(mz).max()])
        assert abs(fy.sum()) <= 1e-9 * max(abs(fy).max(), 1.0)
        assert abs(fz.sum()) <= 1e-9 * max(abs(fz).max(), 1.0)
        moment_left = max(moment_left, abs(mz.sum()))
    assert largest[0] > 1e3 and largest[2] > 1e4  # the joints did pull
    assert moment_left <= 1e-6 * largest[2]


def test_each_car_runs_over_the_irregularity_where_it_stands():
    """Two cars joined by nothing on the paper's lateral irregularity, no shaking: car 2 runs
    over the track car 1 ran over 25 m (0.45 s at 200 km/h) later, from the same rest on ideal
    track (the fade-in starts at the front wheelset), so its motion is car 1's 0.45 s later,
    to the 2e-8 m the state at rest creeps while car 2 waits (the static solution's residual:
    the rail masses), against the track's 5 mm; a train of one runs on the car's own table,
    bitwise."""
    sc = {"duration": 1.5, "irregularity": {"lateral": "paper-lateral", "seed": 1}}
    two = simulate_train(sc, cars=2, joints=False)
    lag = int(round(0.45 / 1e-3))  # output rows (solver.output_dt 1 ms)
    first, second = two.cars[0].state, two.cars[1].state
    assert abs(first[:, L.WS0]).max() > 1e-3  # the track moved the car
    np.testing.assert_allclose(second[lag:, :L.N_DOF], first[:-lag, :L.N_DOF], rtol=0,
                               atol=1e-7)
    np.testing.assert_array_equal(simulate_train(sc, cars=1).cars[0].state,
                                  simulate(sc).state)


def test_a_studys_train_file_is_in_its_provenance(tmp_path):
    """An edited train file under the same name is not the stored one: its digest is part of
    what a train's study depends on (a car alone's provenance is as before)."""
    from derail.run.trainset import check_train, train_inputs
    from derail.studies.curves.curve_file import provenance
    from derail.studies.curves.curve_options import CurveOptions
    from derail.vehicle.couplers import TRAIN_DIR

    path = tmp_path / "t.toml"
    path.write_text((TRAIN_DIR / "shinkansen_3car.toml").read_text())
    before = train_inputs(check_train({"train": str(path)}))
    path.write_text(path.read_text().replace("yaw_damping = { value = 1.5e5",
                                             "yaw_damping = { value = 2.5e5"))
    assert train_inputs(check_train({"train": str(path)})) != before
    assert train_inputs(None) == {}
    assert "train file" not in provenance(CurveOptions(frequencies=[1.5]).validated())
    assert "train file" in provenance(CurveOptions(frequencies=[1.5],
                                                   train={"cars": 2}).validated())
