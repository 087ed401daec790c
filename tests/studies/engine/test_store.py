"""The one store of every study (derail.studies.engine.store), built directly: what it keeps,
what it reads back, what it refuses, and its lock."""

import h5py
import numpy as np
import pytest

from derail.errors import InputError
from derail.studies.engine.store import Store, complete, read

PROV = {"options": "abc", "package code": "123"}


def _store(path, prov=PROV, **kw):
    return Store(path, "test study", prov, key=lambda p: p["k"], options={"tol": 1, "n": 2},
                 **kw)


def test_points_are_kept_after_every_add_and_read_back(tmp_path):
    path = tmp_path / "s.h5"
    with _store(path, total=2) as st:
        assert st.load() == 0
        st.add({"k": 2, "v": 0.5})
        assert not complete(path, "test study")
        st.add({"k": 1, "v": 0.25})
        assert complete(path, "test study")
    assert [p["k"] for p in read(path, "test study")["points"]] == [1, 2]  # sorted by key
    with _store(path) as again:
        assert again.load() == 2
        assert again.points == {1: {"k": 1, "v": 0.25}, 2: {"k": 2, "v": 0.5}}
    with _store(path) as fresh:
        assert fresh.load(fresh=True) == 0 and fresh.points == {}


def test_a_store_of_other_inputs_is_refused_with_what_changed(tmp_path):
    path = tmp_path / "s.h5"
    with _store(path) as st:
        st.load()
        st.add({"k": 1})
    other = Store(path, "test study", {**PROV, "options": "xyz"}, key=lambda p: p["k"],
                  options={"tol": 2, "n": 2})
    with pytest.raises(InputError, match=r"other inputs \(options changed \(`tol`\)\).*"
                                         r"`fresh=True`"):
        other.load()
    assert not other._held  # a refused load gives the file back
    with pytest.raises(InputError, match="package code changed"):
        _store(path, {**PROV, "package code": "456"}).load()
    with pytest.raises(InputError, match="not a derail other file"):
        read(path, "other")


def test_edited_points_fail_their_digest(tmp_path):
    path = tmp_path / "s.h5"
    with _store(path) as st:
        st.load()
        st.add({"k": 1, "v": 1.0})
    with h5py.File(path, "a") as h:
        h.attrs["points"] = h.attrs["points"].replace("1.0", "2.0")
    with pytest.raises(InputError, match="do not match their stored digest"):
        _store(path).load()


def test_a_point_its_runs_do_not_prove_is_refused(tmp_path):
    path = tmp_path / "s.h5"
    with _store(path) as st:
        st.load()
        st.add({"k": 1, "v": -1.0})
    with pytest.raises(InputError, match="their own runs do not prove.*negative"):
        _store(path, verify=lambda p: "negative" if p["v"] < 0 else None).load()


def test_a_second_study_on_the_file_stops_at_once(tmp_path):
    import threading

    path = tmp_path / "s.h5"
    with _store(path) as st:
        st.load()
        seen = []

        def other():
            try:
                _store(path).load()
            except InputError as exc:
                seen.append(str(exc))

        th = threading.Thread(target=other)
        th.start()
        th.join(10)
        assert seen and "in use" in seen[0]
    with _store(path) as st:  # given back at the end
        st.load()


def test_arrays_are_kept_beside_the_json_and_put_back(tmp_path):
    path = tmp_path / "s.h5"

    def layout(h, pts):
        for p in pts:
            h.create_dataset(f"p{p['k']}", data=p["series"])

    def reread(file, pts):
        with h5py.File(file, "r") as h:
            return [{**p, "series": h[f"p{p['k']}"][()]} for p in pts]

    with _store(path, layout=layout, arrays=("series",), reread=reread) as st:
        st.load()
        st.add({"k": 1, "series": np.arange(3.0)})
    assert "series" not in read(path, "test study")["points"][0]
    with _store(path, layout=layout, arrays=("series",), reread=reread) as st:
        st.load()
        np.testing.assert_array_equal(st.points[1]["series"], [0.0, 1.0, 2.0])
