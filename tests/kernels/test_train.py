"""A train of cars (derail.kernels.train): one car is the train of one to the last bit, cars
joined by nothing are independent cars, and a coupler between two car bodies pulls them with
equal and opposite forces, k times its extension (Newton's third law, Hooke by hand)."""

import numpy as np
import pytest

from derail.kernels import layout as L
from derail.kernels.fastsim import GRID_SCRATCH

FLANGE = {"duration": 0.3, "speed_kmh": 200.0, "external": {"body_y": 8.0e4},
          "solver": {"output_dt": 1e-3}}


@pytest.fixture(scope="module")
def model():
    from derail.run.assembly import build_model, static_equilibrium

    return static_equilibrium(build_model(FLANGE))


def _stacked(model, n, couplers=None):
    """The model as a train of ``n`` copies of its car (all at its place on the line)."""
    one = model.train_args()
    rows = [np.ascontiguousarray(np.repeat(a, n, axis=0)) if k in (0, 1, 6, 7, 8, 9, 10, 11,
                                                                    12, 13) else a
            for k, a in enumerate(one)]
    dof = np.concatenate([np.where(model.body_dof >= 0, model.body_dof + c * L.N_DOF, -1)
                          for c in range(n)])
    cp_i, cp_f = couplers if couplers is not None else (rows[14], rows[15])
    return (*rows[:14], np.ascontiguousarray(cp_i), np.ascontiguousarray(cp_f),
            np.ascontiguousarray(dof))


def _train_rhs(args, t, y):
    from derail.kernels.train import train_rhs

    n = args[0].shape[0]
    dydt = np.zeros_like(y)
    work = np.zeros((n * L.N_WHEEL, L.N_WORK))
    frames = np.zeros((n * L.N_BODY, L.N_FRAME))
    ext = np.zeros((n, args[12].shape[1]))
    gen = np.zeros(n * L.N_DOF)
    train_rhs(t, y, *args, dydt, work, frames, ext, np.zeros(args[14].shape[0]), gen,
              np.empty(GRID_SCRATCH))
    return dydt, gen


def _car_rhs(model, t, y):
    from derail.run.assembly import evaluate

    return evaluate(model, y, t)[0]


def _state(model):
    rng = np.random.default_rng(5)
    y = model.y_static.copy()
    y[:L.N_DOF] += rng.normal(0.0, 1e-4, L.N_DOF) * (model.minv > 0)
    return y


def test_a_car_is_the_train_of_one_to_the_last_bit(model):
    y = _state(model)
    np.testing.assert_array_equal(_train_rhs(_stacked(model, 1), 0.2, y)[0],
                                  _car_rhs(model, 0.2, y))


def test_cars_joined_by_nothing_are_independent_cars(model):
    """Three cars in three states: each block of the train's rates is that car's alone."""
    ys = [_state(model), model.y_static.copy(), model.y_static.copy()]
    ys[2][L.body_dof_slot(L.CB_Y)] += 0.003
    dydt, _ = _train_rhs(_stacked(model, 3), 0.2, np.concatenate(ys))
    for c, y in enumerate(ys):
        np.testing.assert_array_equal(dydt[c * L.N_STATE:(c + 1) * L.N_STATE],
                                      _car_rhs(model, 0.2, y))


def test_a_coupler_pulls_both_car_bodies_equally_and_oppositely(model):
    """A lateral spring of 2 MN/m from the first car body's rear end (x = -12.5 m) to the
    second's front end (x = +12.5 m), the second body 3 mm to the left: the coupler's force
    is 2e6 x 0.003 = 6 kN, on the first body +6 kN and on the second -6 kN, and its yaw
    moments are those of 6 kN at the two arms."""
    k, arm, dy = 2.0e6, 12.5, 0.003
    cp_i = np.zeros((1, L.N_EI), dtype=model.el_i.dtype)
    cp_i[0, L.EI_A], cp_i[0, L.EI_B] = L.BODY_CAR, L.N_BODY + L.BODY_CAR
    cp_i[0, L.EI_AXIS] = L.AXIS_Y
    cp_f = np.zeros((1, L.N_EF))
    cp_f[0, L.EF_AX], cp_f[0, L.EF_BX], cp_f[0, L.EF_K] = -arm, arm, k
    assert model.body_dof[L.BODY_CAR, L.BQ_Y] == L.body_dof_slot(L.CB_Y)
    y1 = model.y_static.copy()
    for q in (L.CB_ROLL, L.CB_PITCH, L.CB_YAW):  # both bodies unrotated: the arms exact
        y1[L.body_dof_slot(q)] = 0.0
    y2 = y1.copy()
    y2[L.body_dof_slot(L.CB_Y)] += dy
    y = np.concatenate([y1, y2])
    _, free = _train_rhs(_stacked(model, 2), 0.0, y)
    _, coupled = _train_rhs(_stacked(model, 2, (cp_i, cp_f)), 0.0, y)
    cp = coupled - free
    f = k * dy
    ya, yb = L.body_dof_slot(L.CB_Y), L.N_DOF + L.body_dof_slot(L.CB_Y)
    psa, psb = L.body_dof_slot(L.CB_YAW), L.N_DOF + L.body_dof_slot(L.CB_YAW)
    assert cp[ya] == pytest.approx(f, rel=1e-9) and cp[yb] == pytest.approx(-f, rel=1e-9)
    assert cp[ya] + cp[yb] == pytest.approx(0.0, abs=1e-6)
    assert cp[psa] == pytest.approx(-arm * f, rel=1e-9)
    assert cp[psb] == pytest.approx(-arm * f, rel=1e-9)
    others = np.ones(2 * L.N_DOF, dtype=bool)
    others[[ya, yb, psa, psb]] = False
    np.testing.assert_allclose(cp[others], 0.0, atol=1e-6)


def test_two_uncoupled_cars_run_as_the_car_does():
    """The run loop over a train of two copies of the car, nothing between them: each car's
    trajectory is the single car's to the last bit (the loop's per-car records, outcomes
    and steps are the car's)."""
    from derail.kernels.train import run
    from derail.run.assembly import build_model, static_equilibrium

    sc = {"duration": 0.4, "solver": {"output_dt": 1e-3},
          "excitation": {"lateral": {"type": "sine", "amplitude": 0.03, "frequency": 2.0}}}
    m = static_equilibrium(build_model(sc))

    def go(n):
        y = np.concatenate([m.y_static] * n)
        rows = 401
        out_y = np.zeros((rows, y.size))
        info, car_info = np.zeros(L.N_INFO), np.zeros((n, L.N_INFO))
        hold = max(1, int(round(L.QP_HOLD / 1e-3)))
        run(y, 0.0, 0.4, 1e-3, 3, 1, -1.0, _stacked(m, n), np.zeros((n * L.N_WHEEL, L.N_WORK)),
            np.zeros((n * L.N_WHEEL, L.N_HIST)), np.zeros((n * L.N_WHEEL, hold)),
            np.full((n * L.N_WHEEL, L.N_INDEX), -np.inf), np.zeros(rows), out_y,
            np.zeros((rows, n * L.N_WHEEL, L.N_WORK)), info, car_info)
        return out_y, info, car_info

    one, info1, _ = go(1)
    two, info2, cars = go(2)
    np.testing.assert_array_equal(two[:, :L.N_STATE], one)
    np.testing.assert_array_equal(two[:, L.N_STATE:], one)
    np.testing.assert_array_equal(cars[0], cars[1])
    assert info2[L.I_STATUS] == info1[L.I_STATUS] == L.STATUS_DONE
    assert info2[L.I_MARGIN_CLIMB] == info1[L.I_MARGIN_CLIMB] > 0.0
