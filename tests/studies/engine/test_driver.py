"""The one sweep driver (derail.studies.engine.driver) on stand-in tasks: chains fixed by the
points, a chain seeded point by point (read-back points too), every point saved before it is
counted, a mirror image kept with its original, and the same result on any worker count."""

import pytest

from derail.studies.engine.driver import (
    MIN_CHAINS,
    StudyResult,
    chains,
    open_study,
    runs_made,
    sweep,
    walk_chain,
)
from derail.studies.engine.executor import Executor
from derail.studies.engine.store import Store


def test_chains_are_fixed_by_the_points_alone():
    assert chains([3.0, 1.0, 2.0], 3) == [[1.0], [2.0], [3.0]]  # at least MIN_CHAINS
    ks = [float(k) for k in range(12)]
    assert chains(ks, 3) == [ks[0:3], ks[3:6], ks[6:9], ks[9:12]]
    assert len(chains(ks, 100)) == MIN_CHAINS
    assert chains(list(reversed(ks)), 3) == chains(ks, 3)


def test_a_chain_is_seeded_by_each_point_read_back_or_new():
    seen = []

    def solve(key, seed):
        seen.append((key, seed))
        return {"k": key, "v": key * 10}

    done = []
    new = walk_chain([1, 2, 3], solve, lambda p, s: p["v"], known={2: {"k": 2, "v": 99}},
                     finished=done.append)
    assert seen == [(1, None), (3, 99)]  # the read-back point seeded its successor
    assert [p["k"] for p in new] == [1, 3] == [p["k"] for p in done]


@pytest.mark.parametrize("workers", [1, 2])
def test_every_point_is_saved_before_it_is_counted(tmp_path, workers):
    st = Store(tmp_path / "s.h5", "test study", {"x": "1"}, key=lambda p: p["k"], total=4)
    notes = []

    def solve(task, finished, report):
        out = []
        for k in task:
            report(f"run of {k}")
            p = {"k": k}
            finished(p)
            assert k in st.points  # saved when counted
            out.append(p)
        return out

    def progress(done, total, note):
        notes.append((done, total, note))

    with open_study(st) as store:
        pts = sweep(Executor(workers), [(1, 2), (3, 4)], solve, store=store, total=4,
                    progress=progress, describe=lambda p: f"{p['k']} done")
    assert sorted(pts) == [1, 2, 3, 4]
    assert notes[-1][0] == 4 and all(t == 4 for _, t, _ in notes)
    assert sum(n.endswith("done") for _, _, n in notes) == 4
    with open_study(Store(tmp_path / "s.h5", "test study", {"x": "1"},
                          key=lambda p: p["k"])) as again:
        assert sorted(again.points) == [1, 2, 3, 4]  # read back


def test_a_point_stands_for_its_mirror_image_too():
    def solve(task, finished, report):
        finished({"k": task})
        return [{"k": task}]

    pts = sweep(Executor(1), [1], solve, key=lambda p: p["k"], total=2,
                expand=lambda p: (p, {"k": -p["k"]}))
    assert sorted(pts) == [-1, 1]


def test_a_study_result_is_its_sorted_points():
    class Run:
        runs = [1, 2]

    a, b = Run(), Run()
    r = StudyResult(points=(a, b), runs=runs_made([a, b], [a]), read_back=1)
    assert list(r) == [a, b] and r[1] is b and len(r) == 2 and r == [a, b]
    assert r["runs"] == 2 and r.read_back == 1
    with pytest.raises(KeyError):
        r["nothing"]
