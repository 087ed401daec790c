"""The seismic studies (issue 15): the record limit is proven by its runs, the safety diagram
at T = 0 is the record limit on the ground and resumes, a sensitivity factor of 1 is the base
limit, the scenario's structure drives the track with the deck's motion."""

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from derail.cli import app
from derail.kernels import layout as L
from derail.run.scenario import SCENARIO_DIR, load_scenario
from derail.studies.records.record_limit import record_limit
from derail.studies.records.record_options import RecordOptions
from derail.track import excitation as ex

from ..conftest import FAST, NS

pytestmark = pytest.mark.slow  # record and mounting studies: many runs each


def test_record_limit_is_bracketed_by_its_runs(plus_limit):
    p = plus_limit
    s = p["critical_scale"]
    assert 0.0 < s < FAST["scale_max"] and p["mode"]
    at = [r for r in p["runs"] if r["scale"] == s]
    below = [r for r in p["runs"] if s - FAST["tol"] <= r["scale"] < s]
    assert at and at[0]["derailed"]
    assert below and not any(r["derailed"] for r in below)


def test_scenario_structure_moves_the_track_with_the_deck():
    from derail.run.assembly import build_model
    from derail.track.structure import deck_motion

    sc = load_scenario(SCENARIO_DIR / "kobe_200kmh.toml",
                       {"structure.period": 0.8, "duration": 2.0})
    m = build_model(sc)
    ground = ex.process_record(ex.read_record(NS))
    deck = deck_motion(ground, 0.8, 0.05)
    t = m.par[L.P_T_T0] + m.par[L.P_T_DT] * np.arange(m.ttab.shape[1])
    expected = -np.interp(t, deck.time, deck.disp)  # the scenario's polarity is -1
    assert np.allclose(m.ttab[L.TT_LAT], expected, atol=1e-9)
    assert not np.allclose(m.ttab[L.TT_LAT], -np.interp(t, ground.time, ground.disp))


def test_record_limit_command_prints_one_json_line(tmp_path):
    r = CliRunner().invoke(app, ["record-limit", str(NS), "--polarity", "+", "--duration",
                                 "9", "--tol", "0.2", "--scale-max", "2", "--json", "-o",
                                 str(tmp_path)])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.output.strip().splitlines()[-1])
    assert set(doc) == {"polarity", "critical_scale", "mode", "rocking", "wheel", "time_s"}
    assert all(isinstance(r, bool) for r in doc["rocking"])
    assert doc["polarity"] == [1] and math.isfinite(doc["critical_scale"][0])
    for f in ("record_limit.h5", "record_limit.csv", "record_limit.png"):
        assert (tmp_path / f).stat().st_size > 0
    import h5py

    with h5py.File(tmp_path / "record_limit.h5") as h:  # the derailment as datasets too
        for name in ("critical_scale", "mode", "wheel", "time_s", "rocking",
                     "ground_pga_m_s2"):
            assert name in h and h[name].attrs["long_name"], name
        assert h["wheel"][0].decode() == doc["wheel"][0]
        assert h["ground_pga_m_s2"][0] == pytest.approx(8.18 * doc["critical_scale"][0],
                                                        rel=0.01)  # the record's 0.834 g


def test_the_other_polarity_is_the_mirror_image_exactly(plus_limit):
    """Issue 30: on the symmetric car and ideal track the polarity -1 study, run in full,
    equals the mirror image of +1 (same scales and outcomes, wheels on the other side, the
    same derailment time to round-off); so record_limit uses the image, and runs both as soon
    as something breaks the symmetry."""
    from derail.studies.records.record_limit import asymmetry, mirrored

    o = RecordOptions(str(NS), **FAST)
    assert asymmetry(o) == ""
    both = record_limit(o, mirror=False)
    plus, minus = both["points"]
    assert plus.critical_scale == plus_limit.critical_scale
    image = mirrored(plus)
    assert minus.critical_scale == image.critical_scale
    assert (minus.mode, minus.wheel, minus.rocking) == (image.mode, image.wheel, image.rocking)
    assert minus.time_s == pytest.approx(image.time_s, abs=1e-9)
    assert [(r.scale, r.derailed, r.mode, r.wheel) for r in minus.runs] == [
        (r.scale, r.derailed, r.mode, r.wheel) for r in image.runs]
    used = record_limit(o)
    assert used["runs"] == len(plus.runs) == both["runs"] // 2
    assert used["points"][1].critical_scale == minus.critical_scale
    assert "mirror image of polarity +1" in used["points"][1].note
    from derail.studies.records.record_limit import critical_runs

    runs = critical_runs(o, used["points"])
    res, wheel = runs[-1]
    assert runs[-1] == runs[1] and wheel == plus.wheel == used["points"][1].wheel ^ 1
    assert res.derailed and res.derail_wheel == plus.wheel  # the response that derailed
    rough = RecordOptions(str(NS), **FAST, scenario={"irregularity": {"lateral": "paper-lateral",
                                                                      "seed": 2}})
    assert asymmetry(rough) == "a track irregularity"


def test_an_interrupted_record_limit_resumes_to_the_same(plus_limit, tmp_path, monkeypatch):
    """Ctrl-C while the second polarity runs: the first is kept in the study's file, and the
    same call again reads it back and runs only the second."""
    import derail.studies.records.record_limit as rl

    o = RecordOptions(str(NS), **FAST)
    out = tmp_path / "rl.h5"
    real = rl.critical_scale

    def interrupted(ev, polarity, *args, **kw):
        if polarity == -1:
            raise KeyboardInterrupt
        return real(ev, polarity, *args, **kw)

    monkeypatch.setattr(rl, "critical_scale", interrupted)
    with pytest.raises(KeyboardInterrupt):
        record_limit(o, out=out, mirror=False, workers=1)
    monkeypatch.setattr(rl, "critical_scale", real)
    again = record_limit(o, out=out, mirror=False, workers=1)
    plus, minus = again.points
    assert again.read_back == 1 and again.runs == len(minus.runs) > 0
    assert json.dumps(plus.to_dict()) == json.dumps(plus_limit.to_dict())  # NaN-safe
    assert minus.critical_scale == plus_limit.critical_scale  # the mirror-symmetric car
