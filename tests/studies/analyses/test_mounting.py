"""Single-wheelset flange mounting (paper section 6(1)): Nadal, attack angle, friction."""

import json
import math

import pytest
from typer.testing import CliRunner

from derail.cli import app
from derail.errors import InputError
from derail.studies.analyses.mounting import MountingCase, preset_forces, run_case

pytestmark = pytest.mark.slow  # record and mounting studies: many runs each


@pytest.fixture(scope="module")
def cases():
    want = [(0.05, 0.25), (0.03, 0.25), (0.03, 0.1), (-0.03, 0.25)]
    return {k: run_case(MountingCase(attack_angle=k[0], mu=k[1])) for k in want}


def test_positive_angle_approaches_nadal(cases):
    """At +0.05 rad and mu = 0.25 the mounting-limit Q/P is within 10 % of Nadal's
    (tan g - mu) / (1 + mu tan g) at the flange angle g of the geometry tables."""
    r = cases[(0.05, 0.25)]
    g = r["flange_angle_rad"]
    nadal = (math.tan(g) - 0.25) / (1 + 0.25 * math.tan(g))
    assert r["nadal_q_over_p"] == pytest.approx(nadal)
    assert math.degrees(g) == pytest.approx(70.0, abs=0.1)
    assert r["mounted"]
    assert r["limit_q_over_p"] == pytest.approx(nadal, rel=0.10)


def test_negative_angles_give_higher_limits(cases):
    assert cases[(-0.03, 0.25)]["limit_q_over_p"] > 2 * cases[(0.03, 0.25)]["limit_q_over_p"]


def test_larger_friction_gives_a_lower_limit(cases):
    """For positive attack angles (flange leading), as Nadal's formula says."""
    assert cases[(0.03, 0.25)]["limit_q_over_p"] < cases[(0.03, 0.1)]["limit_q_over_p"]


def test_paper_creep_method_reproduces_the_papers_zero_angle_limit():
    """The paper's Fig. 10 (mu = 0.25): a mounting-limit Q/P of "about 2.0" at zero attack
    angle, read from its figure. With its direct creep variant (Eq. 4-8, ``creep_method =
    "paper"``) the limit at exactly 0 rad lies within 15 % of 2.0 (2.24: the limit falls
    steeply with the angle there) and the curve passes 2.0 within 0.005 rad of zero; FASTSIM,
    closer to exact theory, stays well above (docs/mounting.md)."""
    r = run_case(MountingCase(attack_angle=0.0, mu=0.25, creep_method="paper"))
    assert r["mounted"] and r["creep_method"] == "paper"
    assert r["limit_q_over_p"] == pytest.approx(2.0, rel=0.15)
    near = run_case(MountingCase(attack_angle=0.005, mu=0.25, creep_method="paper"))
    assert near["limit_q_over_p"] < 2.0 < r["limit_q_over_p"]
    fastsim = run_case(MountingCase(attack_angle=0.0, mu=0.25))
    assert fastsim["limit_q_over_p"] > 1.15 * r["limit_q_over_p"]


def test_presets_and_bad_input():
    assert preset_forces(0.0) == (60e3, 60e3)
    assert preset_forces(-0.01) == (120e3, 240e3)
    with pytest.raises(InputError, match="attack angle is in rad"):
        MountingCase(attack_angle=3.0).validated()
    with pytest.raises(InputError, match="mu"):
        MountingCase(mu=-0.1).validated()


def test_cli_json(tmp_path):
    res = CliRunner().invoke(app, ["mounting", "--attack-angle", "0.03", "--mu", "0.25",
                                   "--json", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert {"limit_q_over_p", "mounted", "flange_angle_rad", "nadal_q_over_p"} <= set(doc)
    assert doc["mounted"] is True
    assert (tmp_path / "mounting.h5").exists()


def test_an_interrupted_mounting_study_resumes_to_the_same(tmp_path, monkeypatch):
    """Ctrl-C during the second case: the first is kept with its time series, and the same
    call again reads it back and runs only the second; the records are the uninterrupted
    study's."""
    import numpy as np

    from derail.studies.analyses import mounting as mt

    real = mt.run_case

    def interrupted(case):
        if case.attack_angle > 0.0:
            raise KeyboardInterrupt
        return real(case)

    args = ([0.0, 0.01], [0.25])
    kw = dict(workers=1, duration=6.0)
    monkeypatch.setattr(mt, "run_case", interrupted)
    with pytest.raises(KeyboardInterrupt):
        mt.sweep(*args, out=tmp_path / "m.h5", **kw)
    monkeypatch.setattr(mt, "run_case", real)
    again = mt.sweep(*args, out=tmp_path / "m.h5", **kw)
    assert again.read_back == 1 and again.runs == 1
    whole = mt.sweep(*args, **kw)
    for a, b in zip(again, whole, strict=True):
        assert json.dumps(mt.summary(a), default=float) == json.dumps(mt.summary(b),
                                                                     default=float)
        for k in mt.SERIES:
            np.testing.assert_array_equal(a[k], b[k])
