"""The running-safety diagram: at T = 0 the record limit on the ground; resumes; Dask equals
threads; the mirror image kept and read back; a period seeded by its neighbour."""

import json

import pytest

from derail.errors import InputError
from derail.studies.records.record_options import RecordOptions
from derail.studies.records.safety_diagram import safety_diagram

from ..conftest import FAST, NS

pytestmark = pytest.mark.slow  # record and mounting studies: many runs each


def test_diagram_on_the_ground_is_the_record_limit_and_resumes(plus_limit, tmp_path,
                                                              monkeypatch):
    o = RecordOptions(str(NS), **FAST)
    out = tmp_path / "sd.h5"
    pts = safety_diagram(o, [0.0], out, polarities=(1,))
    assert pts[0]["critical_scale"] == plus_limit["critical_scale"]
    assert pts[0]["deck_pga_m_s2"] == pytest.approx(pts[0]["ground_pga_m_s2"])
    from derail.studies.engine.runners import RecordRunner

    def no_run(self, scale, polarity):
        raise AssertionError("a finished point was run again")

    monkeypatch.setattr(RecordRunner, "__call__", no_run)
    again = safety_diagram(o, [0.0], out, polarities=(1,), workers=1)
    assert [p["critical_scale"] for p in again] == [p["critical_scale"] for p in pts]
    with pytest.raises(InputError, match="other inputs"):
        safety_diagram(RecordOptions(str(NS), **{**FAST, "tol": 0.1}), [0.0], out,
                       polarities=(1,))


@pytest.mark.slow
def test_diagram_on_dask_equals_threads(plus_limit, tmp_path):
    o = RecordOptions(str(NS), **FAST)
    pts = safety_diagram(o, [0.0], tmp_path / "d.h5", polarities=(1,), scheduler="local")
    assert pts[0]["critical_scale"] == plus_limit["critical_scale"]
    assert [r["scale"] for r in pts[0]["runs"]] == [r["scale"] for r in plus_limit["runs"]]


def test_the_diagram_keeps_the_mirror_image_and_reads_it_back(plus_limit, tmp_path):
    from derail.studies.records.record_limit import mirrored

    o = RecordOptions(str(NS), **FAST)
    out = tmp_path / "sd.h5"
    pts = safety_diagram(o, [0.0], out)
    assert [p.polarity for p in pts] == [1, -1]
    assert pts[0].critical_scale == plus_limit.critical_scale
    assert pts[1] == dataclasses_replace_period(mirrored(pts[0]), pts[1])
    again = safety_diagram(o, [0.0], out)  # read back, nothing run
    assert json.dumps([p.to_dict() for p in again]) == json.dumps([p.to_dict() for p in pts])


def dataclasses_replace_period(image, point):
    import dataclasses

    return dataclasses.replace(image, period_s=point.period_s)


def test_a_period_starts_from_its_neighbour_and_resumes_to_the_same(plus_limit):
    """Continuation along the periods: in a chain the second period tries its neighbour's
    critical scale first; a chain whose first point is read back (an interrupted diagram)
    seeds its successor from it and ends at the uninterrupted result."""
    from derail.studies.engine.executor import Cache
    from derail.studies.records.safety_diagram import diagram_chain

    o = RecordOptions(str(NS), **FAST).validated()
    first, second = diagram_chain(o, [0.0, 0.2], 1, cache=Cache())
    assert first.critical_scale == plus_limit.critical_scale
    assert second.runs[0].scale == first.critical_scale
    (again,) = diagram_chain(o, [0.0, 0.2], 1, known={0.0: first}, cache=Cache())
    assert json.dumps(again.to_dict()) == json.dumps(second.to_dict())  # NaN-safe
