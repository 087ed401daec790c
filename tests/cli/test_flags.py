"""The library's parameter names said as the command line's flags (derail.cli.flags)."""

from derail.cli.flags import FLAGS, as_flags


def test_parameters_in_backticks_become_flags():
    assert as_flags("`tol_m` must be at least 1e-05 m") == "--tol must be at least 1e-05 m"
    assert as_flags("`speed_kmh` must be > 0") == "--speed-kmh must be > 0"
    assert as_flags("rerun with `fresh=True`, or give another `out`") == (
        "rerun with --overwrite, or give another --out")
    assert as_flags("`overrides` solver.dt: no such key") == "--set solver.dt: no such key"


def test_text_without_a_parameter_is_unchanged():
    text = "no such file (`derail records` lists them)"
    assert as_flags(text) == text
    assert all(flag.startswith("--") for flag in FLAGS.values())
