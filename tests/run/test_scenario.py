"""Numerical settings with no physical sense are refused before work, with the key at fault
and what would be valid (issue 40: each of these once changed the answer and reported
success): a wave sampled too coarsely for its frequency, a FASTSIM grid of no elements, a step
longer than the run or than the rail's mode, a speed beyond any railway's, a search tolerance
that only adds runs, a dof_mask that is not 39 booleans."""

import numpy as np
import pytest
from typer.testing import CliRunner

from derail.cli import app
from derail.errors import InputError
from derail.run.scenario import load_scenario

runner = CliRunner()


WAVE = {"type": "artificial", "amplitude": 0.05, "frequency": 1.5}


@pytest.mark.parametrize("overrides, words", [
    ({"excitation.lateral.dt": 0.7}, ["excitation.lateral.dt", "20"]),
    ({"excitation.lateral.dt": 1e-12}, ["excitation.lateral.dt", "samples"]),
    ({"solver.grid": 0}, ["solver.grid", "from 5 to 400"]),
    ({"solver.grid": [10, 2]}, ["solver.grid"]),
    ({"solver.grid": "ten"}, ["solver.grid"]),
    ({"speed_kmh": 1e12}, ["speed_kmh", "600"]),
    ({"solver.fine_step_rule": "adaptive"}, ["solver.fine_step_rule", "stability, fixed"]),
    ({"solver.contact_steps": 0}, ["solver.contact_steps", "from 1 to 100"]),
    ({"solver.fine_steps": 2.5}, ["solver.fine_steps", "integer"]),
])
def test_a_scenario_setting_without_physical_sense_is_refused(overrides, words):
    with pytest.raises(InputError) as err:
        load_scenario({"duration": 3.0, "excitation": {"lateral": WAVE}}, overrides)
    for w in words:
        assert w in str(err.value), (w, str(err.value))


def test_the_default_sampling_is_fine_enough():
    """20 samples a period at the default dt = 1 ms: up to 50 Hz."""
    load_scenario({"excitation": {"lateral": {**WAVE, "frequency": 50.0}}})
    with pytest.raises(InputError, match="dt"):
        load_scenario({"excitation": {"lateral": {**WAVE, "frequency": 51.0}}})


def test_a_step_longer_than_the_rail_mode_or_the_run_is_refused():
    from derail.run.assembly import build_model
    from derail.run.simulate import simulate

    with pytest.raises(InputError, match="rail's lateral mode"):
        build_model({"duration": 3.0, "solver": {"dt_tread": 0.01, "output_dt": 0.01}})
    with pytest.raises(InputError, match="steps"):
        simulate({"duration": 0.3, "solver": {"dt_tread": 1e-3, "output_dt": 1e-3}},
                 duration=0.005)


def test_the_cli_says_the_key_and_exits_2(tmp_path):
    out = tmp_path / "r.h5"
    for sets, word in ((["excitation.lateral.dt=0.7"], "excitation.lateral.dt"),
                       (["solver.grid=0"], "solver.grid"),
                       (["solver.dt_tread=10", "solver.output_dt=10"], "dt_tread"),
                       (["speed_kmh=1e12"], "speed_kmh")):
        args = ["run", "artificial_wave", "-o", str(out), "--duration", "0.3"]
        for s in sets:
            args += ["--set", s]
        res = runner.invoke(app, args)
        assert res.exit_code == 2, (sets, res.output)
        assert word in res.stderr and "unexpected" not in res.stderr
        assert len(res.stderr.strip().splitlines()) == 1
        assert not out.exists()


@pytest.mark.parametrize("mask", ["abc", [True] * 10, np.ones(39)])
def test_dof_mask_is_39_booleans(mask):
    from derail.run.assembly import dof_mask_array

    with pytest.raises(InputError, match="dof_mask"):
        dof_mask_array(mask)
    assert dof_mask_array(np.ones(39, dtype=bool)).all()


def test_an_override_may_switch_off_what_the_vehicle_file_may_leave_at_zero():
    """A value the vehicle file may give as 0 (a damper left out, a model form off) may be
    overridden with 0; one that may not is refused naming the override."""
    base = {"duration": 3.0, "excitation": {"lateral": WAVE}}
    load_scenario({**base, "vehicle": {"overrides": {"yaw_damper.damping": 0.0}}})
    load_scenario({**base, "vehicle": {"name": "shinkansen_arb",
                                       "overrides": {"anti_roll_bar.roll_stiffness": 0.0}}})
    with pytest.raises(InputError, match=r"vehicle\.overrides\.car_body\.mass: value must be > 0"):
        load_scenario({**base, "vehicle": {"overrides": {"car_body.mass": 0.0}}})


def test_the_duration_is_bounded_by_the_library_as_the_command_line_gives_it():
    """A scenario's duration is checked where every scenario value is (the command line's
    --duration was checked by the command alone, then written into the checked scenario)."""
    with pytest.raises(InputError, match="duration must be at most 100000 s"):
        load_scenario("artificial_wave", {"duration": 2e5})
    with pytest.raises(InputError, match="duration must be > 0.0"):
        load_scenario("artificial_wave", {"duration": 0.0})
    res = CliRunner().invoke(app, ["run", "artificial_wave", "--duration", "2e5", "-o",
                                   "/nonexistent/x.h5"])
    assert res.exit_code == 2 and "duration must be at most 100000 s" in res.output
