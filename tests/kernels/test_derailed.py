"""The contact laws a wheel meets after its derailment (``derail.kernels.derailed``, issue 41):
Coulomb friction as regularised, and the bed's spring and damper checked against a drop's
energy."""

import math

import numpy as np
import pytest

from derail.constants import GRAVITY
from derail.kernels import derailed as kd
from derail.kernels import layout as L
from derail.track.off_rail import Bed


def test_friction_opposes_sliding_and_saturates():
    """Coulomb's law as regularised: odd in the speed, mu N once the speed is a few slip
    speeds, none at rest."""
    assert kd.sliding(0.0, 0.02) == 0.0
    assert kd.sliding(0.2, 0.02) == pytest.approx(1.0, abs=1e-8)
    assert kd.sliding(-0.2, 0.02) == pytest.approx(-1.0, abs=1e-8)


def _drop_peak(k, c, m, h, dt=1e-6):
    """A mass m dropped from h onto the bed's law (``derailed.on_bed``, its stiffness k and
    damping c), RK4 in z: the largest bed force and the highest rebound after the impact."""
    par = np.zeros(L.N_PAR)
    par[L.P_BED_K], par[L.P_BED_C], par[L.P_BED_MU], par[L.P_SLIP_V] = k, c, 0.5, 0.02
    par[L.P_BED_HEIGHT] = 0.0

    def acc(z, v):
        return kd.on_bed(par, 0.0, z, v, 0.0)[1] / m - GRAVITY

    z, v, peak, touched, rebound = h, 0.0, 0.0, False, 0.0
    for _ in range(int(3.0 * math.sqrt(2 * h / GRAVITY) / dt) + 200000):
        k1 = (v, acc(z, v))
        k2 = (v + 0.5 * dt * k1[1], acc(z + 0.5 * dt * k1[0], v + 0.5 * dt * k1[1]))
        k3 = (v + 0.5 * dt * k2[1], acc(z + 0.5 * dt * k2[0], v + 0.5 * dt * k2[1]))
        k4 = (v + dt * k3[1], acc(z + dt * k3[0], v + dt * k3[1]))
        z += dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        v += dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        f = kd.on_bed(par, 0.0, z, v, 0.0)[1]
        peak = max(peak, f)
        touched = touched or z < 0.0
        if touched and z > 0.0:
            rebound = max(rebound, z)
    return peak, rebound


def test_a_drop_onto_the_bed_meets_the_energy_bound():
    """Undamped, the largest force of a mass m dropped from h onto a spring k is, from energy,
    m g + sqrt((m g)^2 + 2 m g h k) (the spring stores m g (h + x)); with the bed's damping the
    mass rebounds to less than the drop."""
    bed = Bed()
    m, h = 900.0, 0.17  # half a wheelset, from the rail top onto the bed on its flange tip
    w = m * GRAVITY
    peak, rebound = _drop_peak(bed.stiffness, 0.0, m, h)
    assert peak == pytest.approx(w + math.sqrt(w * w + 2 * w * h * bed.stiffness), rel=0.005)
    assert rebound == pytest.approx(h, rel=0.005)  # no loss without damping
    peak_c, rebound_c = _drop_peak(bed.stiffness, bed.damping, m, h)
    assert rebound_c < 0.8 * h


def test_a_face_pushes_back_only_while_pressed():
    """A face's force grows with its depth and its rate of pressing, never pulls, and its
    friction opposes the wheel's vertical motion."""
    f, fz = kd.face_force(5e8, 2.7e5, 1e-3, 0.0, 0.25, -0.5, 0.02)
    assert f == pytest.approx(5e5) and fz == pytest.approx(0.25 * 5e5, rel=1e-6)  # up
    assert kd.face_force(5e8, 2.7e5, 1e-4, -1.0, 0.25, 0.0, 0.02) == (0.0, 0.0)  # leaving


def _par():
    par = np.zeros(L.N_PAR)
    par[L.P_KV], par[L.P_CV], par[L.P_MU], par[L.P_SLIP_V] = 1e9, 2e5, 0.25, 0.02
    par[L.P_Y_TABLE_END], par[L.P_Y_TABLE_START] = 0.07, -0.03
    par[L.P_EDGE_OUT], par[L.P_EDGE_IN], par[L.P_HEAD_W] = 0.09, -0.09, 0.067
    par[L.P_H_END], par[L.P_H_START], par[L.P_BED_HEIGHT] = 0.03, 0.0, -0.17
    par[L.P_BED_K], par[L.P_BED_C], par[L.P_BED_MU] = 3e8, 0.0, 0.5
    par[L.P_FACE_K], par[L.P_FACE_C] = 5e8, 0.0
    par[L.P_GUIDE_GAP], par[L.P_GUIDE_CLEAR], par[L.P_GUIDE_K] = 0.2, 0.05, 2e8
    return par


def test_where_a_wheel_past_the_tables_rests():
    """The point-in-a-box rule at the rail head: the flange tip over the head and above its
    top is in the air; a little below the top it stands on it (the tread's spring); deep
    below, having come from the field side, it presses the field face; past the edge it is
    on the bed. Inward, the tread on the head is the tables' contact (not handled)."""
    par = _par()
    ps = 6e4
    eps0 = ps / par[L.P_KV]
    air = kd.off_rail(par, ps, 0.08, 0.0, 0.04 + eps0, 0.0, 0.0)
    assert air.handled and air.code == L.CONTACT_AIR and air.lift == pytest.approx(0.01)
    top = kd.off_rail(par, ps, 0.08, 0.0, 0.03 + eps0 - 1e-4, 0.0, 0.0)
    assert top.code == L.CONTACT_HEAD and top.load == pytest.approx(1e9 * 1e-4)
    face = kd.off_rail(par, ps, 0.085, 0.0, -0.1, 0.0, 0.0)  # 5 mm inside the field edge
    assert face.code == L.CONTACT_FACE and face.q_rail == pytest.approx(-5e8 * 0.005)
    bed = kd.off_rail(par, ps, 0.2, 0.0, -0.17 + eps0 - 1e-3, 0.0, 1.0)
    assert bed.code == L.CONTACT_BED and bed.load == pytest.approx(3e5)
    assert bed.q_wheel == pytest.approx(0.5 * 3e5, rel=1e-6)
    assert bed.q_rail == 0.0  # not on the rail
    assert not kd.off_rail(par, ps, -0.05, 0.0, 0.0, 0.0, 0.0).handled
    gauge = kd.off_rail(par, ps, -0.085, 0.0, -0.1, 0.0, 0.0)
    assert gauge.code == L.CONTACT_FACE and gauge.q_rail == pytest.approx(5e8 * 0.005)


def test_a_guide_stops_or_rides_over():
    """The guide clears the rail in running; once the wheelset has moved inward past its gap
    with the guide below the rail top it presses the field face; shallower than it is over
    the head it rides on the top; past the head's width it has crossed the rail."""
    par = _par()
    assert kd.guide(par, -0.1, 0.0, 0.0, 0.0) == (0.0, 0.0, 0.0)  # not past the gap
    assert kd.guide(par, -0.25, 0.0, 0.0, 0.0) == (0.0, 0.0, 0.0)  # guide above the top
    q, fz, size = kd.guide(par, -0.21, 0.0, -0.17, 0.0)
    assert q == pytest.approx(-2e8 * 0.01) and size == pytest.approx(2e8 * 0.01)
    q, fz, size = kd.guide(par, -0.25, 0.0, -0.06, 0.0)  # 10 mm deep, 50 mm over the head
    assert fz == pytest.approx(2e8 * 0.01) and q == 0.0
    assert kd.guide(par, -0.28, 0.0, -0.17, 0.0) == (0.0, 0.0, 0.0)  # crossed the rail


def test_a_guard_with_a_top_is_climbed_over_or_ridden_on():
    """The paper's guard given a top 50 mm above the rail: pressed by its flange back with the
    tip well below the top, it pushes as the paper's does; with the tip lifted above its top
    it holds nothing (climbed over); less deep below the top than past the face, the flange
    rides on it (its stiffness, upward); past its width it has been crossed."""
    from derail.kernels import wheel_rail as wr

    par = _par()
    par[L.P_GUARD_ON], par[L.P_GUARD_GAP], par[L.P_GUARD_K] = 1.0, 0.03, 15e6
    par[L.P_GUARD_H], par[L.P_GUARD_W], par[L.P_GUARD_ARM] = 0.05, 0.05, 0.68
    s, y = -1.0, 0.04  # the right wheel moved inward 40 mm: 10 mm into the guard
    qg, fy, mx = wr.guard_on_wheelset(par, s, y, 0.0, 0.0)
    assert qg == pytest.approx(15e6 * 0.01)
    assert wr.guard_with_top(par, s, y, 0.0, 0.0, 0.0, qg, fy, mx) == (qg, fy, 0.0, mx)
    assert wr.guard_with_top(par, s, y, 0.0, 0.09, 0.0, qg, fy, mx) == (0.0, 0.0, 0.0, 0.0)
    q, f_y, f_z, m_x = wr.guard_with_top(par, s, y, 0.0, 0.075, 0.0, qg, fy, mx)  # 5 mm deep
    assert q == 0.0 and f_y == 0.0 and f_z == pytest.approx(15e6 * 0.005)
    assert wr.guard_with_top(par, s, 0.09, 0.0, 0.0, 0.0, qg, fy, mx) == (0.0, 0.0, 0.0, 0.0)


def _slots(**slots):
    par = np.zeros(L.N_PAR)
    for k, v in slots.items():
        par[getattr(L, "P_" + k.upper())] = v
    return par


#: a wheel past the tables' end, its flange tip 1 mm into the head's top (1 MN on 1e9 N/m)
OFF_HEAD = dict(y_table_end=0.01, y_table_start=-0.03, edge_out=0.05, edge_in=-0.08, h_end=0.0,
            h_start=0.0, kv=1e9, mu=0.3, slip_v=0.1, bw=0.7, tip_y=0.01, rim_y=0.13,
            r0=0.43, tip_r=0.46, face_k=5e8, bed_k=3e8, bed_height=-0.2, bed_mu=0.5)


@pytest.mark.parametrize("speed", [1.0, -1.0])
def test_friction_on_the_heads_top_opposes_the_wheels_sliding(speed):
    """Issue 54: a flange tip sliding on the head's top drags the rail along its sliding
    (the force on the rail has the sign of the wheel's outward speed), so that the friction
    on the wheel, its opposite, opposes the sliding: mu P at a speed of ten slip speeds."""
    out = kd.off_rail(_slots(**OFF_HEAD), 0.0, 0.02, speed, -0.001, 0.0, 0.0)
    handled, code, f_rail, p, q = out[:5]
    assert handled and code == L.CONTACT_HEAD and p == pytest.approx(1e6)
    assert f_rail == pytest.approx(math.copysign(0.3e6, speed), rel=1e-6)
    assert q == pytest.approx(f_rail)


@pytest.mark.parametrize("speed", [1.0, -1.0])
def test_a_guide_riding_on_the_head_is_held_back_by_friction(speed):
    """The guide on the head's top (20 mm of the head under it, 10 mm pressed in): the
    force on the rail follows the guide's sliding, the friction on the guide opposes it."""
    par = _slots(guide_gap=0.2, guide_clear=0.05, head_w=0.065, guide_k=2e8, guide_mu=0.25,
               slip_v=0.1)
    f_rail, p, size = kd.guide(par, -0.22, speed, -0.06, 0.0)
    assert p == pytest.approx(2e6)
    assert f_rail == pytest.approx(math.copysign(0.25 * 2e6, speed), rel=1e-6)
    assert size == pytest.approx(math.hypot(p, f_rail))


def test_a_wheel_sunk_beside_the_head_is_past_the_tables_a_pressed_one_is_not():
    """Within the tables' range, a contact spring is pressed a fraction of a millimetre (the
    static 0.06 mm, a few in an impact): 10 mm below the rail top is still the tables' own
    contact, 30 mm below has come from beside the head and presses a face."""
    par = _slots(**OFF_HEAD)
    assert not kd.past_tables(par, 0.0, -0.01)
    assert kd.past_tables(par, 0.0, -0.03)
    handled, code = kd.off_rail(par, 0.0, -0.02, 0.0, -0.03, 0.0, 0.0)[:2]
    assert handled and code == L.CONTACT_FACE


def test_the_gauge_face_presses_the_wheels_rim_not_its_flange():
    """A wheel sunk inward beside the head presses the head's gauge face with its field-side
    rim: in the car's own geometry the force's arm from the wheelset centre is the rim's,
    more than 0.1 m outboard of the flange tip's (a 135 mm wheel), and its radius the
    tread's; the field face presses the flange tip, at the tip's arm."""
    from derail.run.assembly import build_model

    par = build_model("artificial_wave").par
    tip_arm = par[L.P_BW] + par[L.P_TIP_Y]
    y_in = 0.5 * (par[L.P_EDGE_IN] + par[L.P_Y_TABLE_START])  # inward, the head outside it
    got = kd.off_rail(par, 0.0, y_in, 0.0, par[L.P_H_START] - 0.05, 0.0, 0.0)
    assert got.code == L.CONTACT_FACE and got.q_rail > 0.0  # the head pushed outward
    assert got.arm > tip_arm + 0.1 and got.radius == pytest.approx(par[L.P_R0])
    y_sunk = par[L.P_Y_TABLE_START] + 1e-4  # within the tables, sunk, the gauge face nearer
    assert y_sunk - par[L.P_EDGE_IN] < par[L.P_EDGE_OUT] - y_sunk
    got = kd.off_rail(par, 0.0, y_sunk, 0.0, par[L.P_H_START] - 0.05, 0.0, 0.0)
    assert got.code == L.CONTACT_FACE and got.q_rail > 0.0
    assert got.arm > tip_arm + 0.1 and got.radius == pytest.approx(par[L.P_R0])
    y_out = 0.5 * (par[L.P_Y_TABLE_END] + par[L.P_EDGE_OUT])
    field = kd.off_rail(par, 0.0, y_out, 0.0, par[L.P_H_END] - 0.05, 0.0, 0.0)
    assert field[1] == L.CONTACT_FACE and field[2] < 0.0 and field[5] == pytest.approx(tip_arm)
