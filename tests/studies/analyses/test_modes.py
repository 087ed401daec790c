"""The linearised natural modes (``derail.studies.analyses.modes``) against analytic cases: a body
on springs (bounce at sqrt(k/m) / 2 pi, damping c / 2 sqrt(k m)), the free wheelset's kinematic
oscillation (Klingel), and the mirror symmetry every mode of a symmetric car must have."""

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from derail.cli import app
from derail.kernels import layout as L
from derail.studies.analyses.modes import linear_model, natural_modes
from derail.vehicle.parameters import load_vehicle


@pytest.fixture(scope="module")
def car():
    return natural_modes(linear_model())


def test_body_bounce_on_its_air_springs():
    """Only the car body's bounce free (trucks held): one mode at sqrt(k/m) / 2 pi with the
    four air springs' stiffness and damping from the vehicle file."""
    veh = load_vehicle("shinkansen")
    free = np.zeros(L.N_DOF, dtype=bool)
    free[L.CB0 + L.CB_Z] = True
    m = natural_modes(linear_model(dof_mask=free))
    k = 4 * veh["secondary.vertical_stiffness"]
    c = 4 * veh["secondary.vertical_damping"]
    mass = veh["car_body.mass"]
    assert len(m.name) == 1 and m.name[0] == "car-body bounce"
    assert m.frequency_hz[0] == pytest.approx(math.sqrt(k / mass) / (2 * math.pi), rel=1e-4)
    assert m.damping_ratio[0] == pytest.approx(c / (2 * math.sqrt(k * mass)), rel=1e-4)


def test_free_wheelset_runs_at_klingels_frequency():
    """Wheelsets with (nearly) no primary guidance, trucks and body held, at 72 km/h: their
    kinematic mode oscillates at V / (2 pi sqrt(b r0 / gamma_e)) (Klingel, 1/40 cones) within
    3 % (the simulated wavelength of tests/run/test_assembly.py, here from the eigenvalues), and is
    close to neutral."""
    sc = {"vehicle": {"name": "shinkansen",
                      "overrides": {"primary.lateral_stiffness": 1.0,
                                    "primary.longitudinal_stiffness": 1.0}}}
    free = np.ones(L.N_DOF, dtype=bool)
    free[L.TR0:L.RAIL0] = False
    model = linear_model(sc, 72.0, dof_mask=free)
    m = natural_modes(model)
    b, r0 = model.tables.b_contact, model.vehicle["wheelset.wheel_radius"]
    klingel = (72.0 / 3.6) / (2 * math.pi * math.sqrt(b * r0 / 0.025))
    kin = [k for k, n in enumerate(m.name) if n.startswith("wheelset kinematic")]
    assert len(kin) == L.N_WHEELSET
    for k in kin:
        assert m.damped_frequency_hz[k] == pytest.approx(klingel, rel=0.03)
        assert abs(m.damping_ratio[k]) < 0.1


def _two_dof_body(spring_height):
    """A rigid body (mass m, roll inertia I about its CG) on a lateral spring k_y at
    ``spring_height`` above its CG and two vertical springs k_z at +-b: its two sway/roll
    modes, (frequency [Hz], roll centre above the CG [m], shape over (y, roll)), lowest first.
    Point h above the CG moves y - h roll: the spring's stretch is y - s roll."""
    m, inertia, k_y, k_z, b, s = 40e3, 1.0e5, 1.0e6, 4.0e5, 1.2, spring_height
    k = np.array([[k_y, -k_y * s], [-k_y * s, k_y * s * s + 2 * k_z * b * b]])
    w2, vec = np.linalg.eig(np.linalg.solve(np.diag([m, inertia]), k))
    order = np.argsort(w2)
    return [(math.sqrt(w2[i]) / (2 * math.pi), vec[0, i] / vec[1, i], vec[:, i]) for i in order]


@pytest.mark.parametrize("spring_height", [-1.2, 0.8])
def test_sway_modes_are_named_by_their_roll_centre(spring_height):
    """Known answers from a 2-DOF body: whatever the springs' height, one mode rolls about a
    centre below the CG (the lower sway, lower-centre roll) and one about a centre above it
    (the upper sway), and the rule names each by where its centre is."""
    from derail.studies.analyses.mode_names import mode_name

    names = []
    for _, centre, (y, phi) in _two_dof_body(spring_height):
        shape = np.zeros(L.N_DOF, dtype=complex)
        shape[L.CB0 + L.CB_Y], shape[L.CB0 + L.CB_ROLL] = y, phi
        motion = {("body", "y"): 0.5, ("body", "roll"): 0.5}
        names.append((mode_name({"body": 1.0}, motion, shape),
                      "lower sway" if centre < 0 else "upper sway"))
    assert [n for n, _ in names] == [want for _, want in names]
    assert sorted(n for n, _ in names) == ["lower sway", "upper sway"]


def test_the_cars_lowest_sway_mode_is_the_lower_sway(car):
    """The default car's lowest sway mode (0.48 Hz) rolls about a centre below its CG, as
    an air-spring car's lower-centre roll does: it is the lower sway; the next one, with its
    centre above the CG, the upper sway."""
    sway = [k for k, n in enumerate(car.name) if n.endswith(" sway") and "wheelset" not in n
            and "bogie" not in n]
    low = min(sway, key=lambda k: car.frequency_hz[k])
    shape = car.shapes[low]
    centre = (shape[L.CB0 + L.CB_Y] / shape[L.CB0 + L.CB_ROLL]).real
    assert car.name[low] == "lower sway" and centre < 0.0
    assert car.frequency_hz[low] < 0.6
    up = [k for k in sway if car.name[k] == "upper sway"]
    assert up and all((car.shapes[k][L.CB0 + L.CB_Y] / car.shapes[k][L.CB0 + L.CB_ROLL]).real
                      > 0.0 for k in up)


def test_guided_wheelsets_are_not_hunting(car):
    """Klingel's frequency of the default car's wheelset at 200 km/h on its 1:40 cones is
    about 2.5 Hz (V / (2 pi) sqrt(lambda / (b r0)): 55.6 m/s, 0.025, b = 0.75 m, half the
    1500 mm between a standard-gauge wheelset's taping lines, r0 = 0.43 m from the vehicle
    file); the wheelsets' modes at 20 Hz and more in the stiffly guided bogie are their sway
    or yaw, not the kinematic mode."""
    from derail.studies.analyses.modes import klingel_frequency

    model = linear_model()
    assert klingel_frequency(model) == pytest.approx(
        200 / 3.6 / (2 * math.pi) * math.sqrt(0.025 / (0.75 * 0.43)), rel=0.02)
    for n, f in zip(car.name, car.damped_frequency_hz, strict=True):
        if n.startswith("wheelset"):
            assert f > 10.0 and "kinematic" not in n, (n, f)


def _mirror(shape):
    """The mirrored shape: lateral, roll and yaw change sign, bounce and pitch do not, and the
    rail under each wheel swaps with the other side's (each rail's y is outward)."""
    out = shape.copy()
    for dof in range(L.RAIL0):
        name = L.DOF_NAMES[dof].rsplit("_", 1)[-1]
        if name in ("y", "roll", "yaw"):
            out[dof] = -shape[dof]
    for j in range(L.N_WHEELSET):
        out[L.rail_dof(2 * j)] = shape[L.rail_dof(2 * j + 1)]
        out[L.rail_dof(2 * j + 1)] = shape[L.rail_dof(2 * j)]
    return out


def test_every_mode_is_mirror_symmetric_or_antisymmetric(car):
    """The car and the track are mirror-symmetric, so every mode is its own mirror image up
    to a sign: vertical modes (bounce, pitch) keep it, lateral ones (sway, roll, yaw) flip."""
    for k, shape in enumerate(car.shapes):
        mir = _mirror(shape)
        c = abs(np.vdot(shape, mir)) / np.vdot(shape, shape).real
        assert c == pytest.approx(1.0, abs=1e-3), (car.name[k], c)


def test_the_car_has_its_body_modes_in_the_usual_bands(car):
    """Sway/roll, bounce and pitch of the car body below 2 Hz (air springs), bogie modes
    above 5 Hz, and every mode stable at 200 km/h."""
    names = dict(zip(car.name, car.frequency_hz, strict=False))
    for n in ("upper sway", "lower sway", "car-body bounce", "car-body pitch"):
        assert n in names and names[n] < 2.0, n
    assert all(f > 5.0 for n, f in zip(car.name, car.frequency_hz, strict=True)
               if n.startswith("bogie"))
    assert np.all(car.damping_ratio > 0.0)


def test_every_mode_has_a_name_of_its_own(car):
    """Names tell the modes apart: no two alike, the bogies' modes say how the two bogies
    move (no "bogie sway" beside "bogie sway 2"), and the car body's upper sway modes say
    what they move with."""
    assert len(set(car.name)) == len(car.name), car.name
    bogie = [n for n in car.name if n.startswith("bogie ")]
    assert bogie and all("(" in n for n in bogie), bogie
    assert car.name.count("upper sway") == 1


def test_modes_command_json(tmp_path):
    r = CliRunner().invoke(app, ["modes", "--json", "-o", str(tmp_path / "m")])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.output.strip().splitlines()[-1])
    assert set(doc) >= {"frequency_hz", "damping_ratio", "name"}
    assert len(doc["frequency_hz"]) == len(doc["damping_ratio"]) == len(doc["name"]) > 10
    assert doc["frequency_hz"] == sorted(doc["frequency_hz"])
    assert (tmp_path / "m" / "modes.png").stat().st_size > 0
    r = CliRunner().invoke(app, ["modes", "--speeds", "a:b", "-o", str(tmp_path / "n")])
    assert r.exit_code == 2 and "--speeds" in r.output


@pytest.mark.slow
def test_a_higher_cg_lowers_the_quasi_static_limit():
    """At 0.5 Hz the car is near its quasi-static limit: the wave's peak acceleration at the
    default limit (0.37 g) is close to the overturning acceleration g b / h_cg (0.47 g), and
    the car body rolls far before a wheel leaves its rail. Raising the CG lowers that
    acceleration, so a CG a quarter higher must lower the limit (by more than the search's
    tolerance), whatever it does above the car's sway/roll modes (docs/limit-curves.md)."""
    from derail.studies.curves import limit_curve as lc
    from derail.studies.curves.curve_options import CurveOptions

    def limit(factor):
        sc = {"vehicle": {"overrides": {"car_body.cg_height": 1.6 * factor}}}
        opts = CurveOptions(frequencies=[0.5], tol_m=0.01, check_monotonic=False, scenario=sc)
        return lc.limit_curve(opts, workers=1)[0]["limit_amplitude_m"]

    assert limit(1.25) < limit(1.0) - 0.01
