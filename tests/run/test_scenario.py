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
from derail.studies.options import CurveOptions

runner = CliRunner()

WAVE = {"type": "artificial", "amplitude": 0.05, "frequency": 1.5}


@pytest.mark.parametrize("overrides, words", [
    ({"excitation.lateral.dt": 0.7}, ["excitation.lateral.dt", "20"]),
    ({"excitation.lateral.dt": 1e-12}, ["excitation.lateral.dt", "samples"]),
    ({"solver.grid": 0}, ["solver.grid", "from 5 to 400"]),
    ({"solver.grid": [10, 2]}, ["solver.grid"]),
    ({"solver.grid": "ten"}, ["solver.grid"]),
    ({"speed_kmh": 1e12}, ["speed_kmh", "600"]),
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


def test_a_search_is_bounded():
    with pytest.raises(InputError, match="`tol_m`"):
        CurveOptions(frequencies=[1.5], tol_m=1e-300).validated()
    CurveOptions(frequencies=[1.5], tol_m=1e-5).validated()


@pytest.mark.parametrize("mask", ["abc", [True] * 10, np.ones(39)])
def test_dof_mask_is_39_booleans(mask):
    from derail.run.assembly import dof_mask_array

    with pytest.raises(InputError, match="dof_mask"):
        dof_mask_array(mask)
    assert dof_mask_array(np.ones(39, dtype=bool)).all()


@pytest.mark.parametrize("field, value", [("guard", "false"), ("check_monotonic", 1),
                                          ("frequencies", "1.5"), ("frequencies", 1.5),
                                          ("frequencies", ["1.5"]), ("scenario", "x")])
def test_api_options_are_checked_like_the_cli(field, value):
    """CurveOptions(guard="false") switched the guard on, frequencies="1.5" was read one
    character at a time: the API's types are checked (issue 40)."""
    with pytest.raises(InputError, match=field):
        CurveOptions(**{"frequencies": [1.5], field: value}).validated()


def test_record_options_flags_are_booleans():
    from derail.studies.record_limit import RecordOptions

    with pytest.raises(InputError, match="guard"):
        RecordOptions("kobe-ns", guard="no").validated()


def test_a_curve_frequency_its_wave_cannot_resolve_is_refused():
    """--frequencies 1000 ran, diverged and advised a setting the command lacks; the curve's
    wave is sampled every 1 ms, so 50 Hz is the most it resolves at 20 samples a period."""
    CurveOptions(frequencies=[50.0]).validated()
    with pytest.raises(InputError, match="at most 50 Hz"):
        CurveOptions(frequencies=[1.0, 1000.0]).validated()
    res = runner.invoke(app, ["limit-curve", "--frequencies", "1000", "--quiet"])
    assert res.exit_code == 2 and "50 Hz" in res.stderr and "dt_tread" not in res.stderr
