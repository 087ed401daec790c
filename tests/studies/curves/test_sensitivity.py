"""The sensitivity study: a factor of 1 is the base limit, an unknown value names its
neighbours, an interrupted study resumes."""

import pytest

from derail.errors import InputError
from derail.studies.curves.sensitivity import base_value, sensitivity

pytestmark = pytest.mark.slow  # record and mounting studies: many runs each


def test_sensitivity_factor_one_is_the_base_limit():
    res = sensitivity(3.0, ["lateral_damper.damping"], [1.0], tol_m=0.02, amp_max_m=0.2)
    assert res["parameters"]["lateral_damper.damping"]["1"] == res["base_limit_m"]
    # the base limit is the limit curve's own at 3 Hz with the same search
    from derail.studies.curves.curve_options import CurveOptions
    from derail.studies.curves.limit_curve import limit_curve

    (p,) = limit_curve(CurveOptions(frequencies=[3.0], tol_m=0.02, amp_max_m=0.2), workers=1)
    assert res["base_limit_m"] == p.limit_amplitude_m


def test_unknown_parameter_names_its_neighbours():
    assert base_value("lateral_damper.damping") > 0
    with pytest.raises(InputError, match="did you mean"):
        base_value("lateral_stoper.stiffness")


def test_an_interrupted_sensitivity_study_resumes_to_the_same(tmp_path, monkeypatch):
    """Ctrl-C during the scaled case: the base case is kept, and the same call again reads it
    back, runs only the scaled case, and gives the uninterrupted study's limits."""
    from derail.studies.curves import limit_curve
    from derail.studies.curves import sensitivity as sn

    real = limit_curve.solve_point
    solved = []

    def interrupted(ev, f, o, *args, **kw):
        if o.scenario:  # the scaled case
            raise KeyboardInterrupt
        solved.append(f)
        return real(ev, f, o, *args, **kw)

    kw = dict(tol_m=0.02, amp_max_m=0.2, workers=1)
    monkeypatch.setattr(sn, "solve_point", interrupted)
    with pytest.raises(KeyboardInterrupt):
        sensitivity(3.0, ["lateral_damper.damping"], [2.0], out=tmp_path / "s.h5", **kw)
    monkeypatch.setattr(sn, "solve_point", real)
    again = sensitivity(3.0, ["lateral_damper.damping"], [2.0], out=tmp_path / "s.h5", **kw)
    assert solved == [3.0] and again.read_back == 1
    whole = sensitivity(3.0, ["lateral_damper.damping"], [2.0], **kw)
    assert again.parameters == whole.parameters and again.base_limit_m == whole.base_limit_m
    assert again.runs == len(again.points[1].runs)


def test_a_case_as_a_dask_task_is_the_case_on_this_machine():
    """The function a Dask worker runs gives the point the local solve gives (the same
    search from the same base limit)."""
    import pickle

    from derail.studies.curves import sensitivity as sn

    case, bases, kw = ("lateral_damper.damping", 2.0), {"lateral_damper.damping":
                                                        sn.base_value("lateral_damper.damping")}, \
        {"amp_max_m": 0.2}
    args = pickle.loads(pickle.dumps((3.0, 0.02, case, bases, kw, 0.1)))  # what Dask ships
    (remote,) = sn._case_task(*args)
    local = sn._solve_case(3.0, 0.02, case, bases, kw, 0.1)
    def search(c):
        p = c.point
        return (p.limit_amplitude_m, p.mode, p.wheel, [(r.amplitude_m, r.derailed)
                                                       for r in p.runs])

    assert remote.case == case and search(remote) == search(local)
