"""The curve's options: bounded searches, the API checked like the CLI, frequencies the wave
resolves."""

import pytest
from typer.testing import CliRunner

from derail.cli import app
from derail.errors import InputError
from derail.studies.curves.curve_options import CurveOptions


def test_a_search_is_bounded():
    with pytest.raises(InputError, match="`tol_m`"):
        CurveOptions(frequencies=[1.5], tol_m=1e-300).validated()
    CurveOptions(frequencies=[1.5], tol_m=1e-5).validated()


@pytest.mark.parametrize("field, value", [("guard", "false"), ("check_monotonic", 1),
                                          ("frequencies", "1.5"), ("frequencies", 1.5),
                                          ("frequencies", ["1.5"]), ("scenario", "x")])
def test_api_options_are_checked_like_the_cli(field, value):
    """CurveOptions(guard="false") switched the guard on, frequencies="1.5" was read one
    character at a time: the API's types are checked (issue 40)."""
    with pytest.raises(InputError, match=field):
        CurveOptions(**{"frequencies": [1.5], field: value}).validated()


def test_a_curve_frequency_its_wave_cannot_resolve_is_refused():
    """--frequencies 1000 ran, diverged and advised a setting the command lacks; the curve's
    wave is sampled every 1 ms, so 50 Hz is the most it resolves at 20 samples a period."""
    CurveOptions(frequencies=[50.0]).validated()
    with pytest.raises(InputError, match="at most 50 Hz"):
        CurveOptions(frequencies=[1.0, 1000.0]).validated()
    res = runner.invoke(app, ["limit-curve", "--frequencies", "1000", "--quiet"])
    assert res.exit_code == 2 and "50 Hz" in res.stderr and "dt_tread" not in res.stderr


runner = CliRunner()


def test_validated_gives_new_options_and_leaves_these():
    """``validated()`` returns the checked options and changes nothing of the ones it was
    called on (it set their lists in place and returned them)."""
    from derail.studies.calibration.calibration_runs import CalibrationOptions
    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.uncertainty.uncertainty_options import UncertaintyOptions

    o = CurveOptions(frequencies=(1, 2), grid_amplitudes=(0, 1))
    v = o.validated()
    assert v is not o and v.frequencies == [1.0, 2.0] and v.grid_amplitudes == [0.0, 1.0]
    assert o.frequencies == (1, 2) and o.grid_amplitudes == (0, 1)
    u = UncertaintyOptions(CurveOptions(frequencies=(1.5,)), samples=4)
    uv = u.validated()
    assert uv.curve.frequencies == [1.5] and u.curve.frequencies == (1.5,)
    c = CalibrationOptions(targets="paper")
    cv = c.validated()
    assert c.targets == "paper" and cv.targets.endswith("paper.toml")


def test_held_dofs_are_names_of_the_car_and_key_a_curve_of_their_own():
    base = CurveOptions(frequencies=[1.0]).validated()
    held = CurveOptions(frequencies=[1.0], frozen_dofs=["body_yaw", "truck1_pitch"]).validated()
    assert held.frozen_dofs == ("body_yaw", "truck1_pitch")
    assert held.key() != base.key()
    assert "frozen_dofs" not in base.options_dict()  # a whole car keys as before
    for bad, match in ((["body_twist"], "body_twist"), (["body_yaw", "body_yaw"], "twice"),
                       ("body_yaw", "a list of DOF names")):
        with pytest.raises(InputError, match=match):
            CurveOptions(frequencies=[1.0], frozen_dofs=bad).validated()
    with pytest.raises(InputError, match="39dof model's car alone"):
        CurveOptions(frequencies=[1.0], model="9dof", frozen_dofs=["body_yaw"]).validated()


def test_a_held_dof_has_no_inverse_mass_in_the_runners_model():
    from derail.kernels.layout import DOF_NAMES
    from derail.studies.engine.runners import WaveRunner

    opts = CurveOptions(frequencies=[1.0], frozen_dofs=["body_yaw", "truck1_yaw"]).validated()
    runner = WaveRunner(opts)
    for name in ("body_yaw", "truck1_yaw"):
        assert runner.model.minv[DOF_NAMES.index(name)] == 0.0
    assert runner.model.minv[DOF_NAMES.index("truck2_yaw")] > 0.0
