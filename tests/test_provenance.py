"""Digests of what a number depends on (derail.provenance): deterministic, sensitive to every
part and to a file's content, and the files a scenario names found wherever they are."""

from derail.provenance import code_digest, digest, file_digest, named_files, tree_digest


def test_a_digest_is_fixed_by_its_parts_in_order():
    assert digest("a", b"b", 1) == digest("a", b"b", 1)
    assert digest("a", "b") != digest("b", "a")
    assert digest("ab") != digest("a", "b")  # parts are delimited
    assert len(digest("a")) == 16 and len(digest("a", length=24)) == 24


def test_a_file_digest_follows_its_content(tmp_path):
    f = tmp_path / "x.toml"
    f.write_text("a = 1\n")
    first = file_digest(f)
    f.write_text("a = 2\n")
    assert file_digest(f) != first
    g = tmp_path / "y.toml"
    g.write_text("a = 2\n")
    assert file_digest(g) == file_digest(f)  # the content, not the name


def test_a_tree_digest_sees_a_changed_module(tmp_path):
    (tmp_path / "m.py").write_text("x = 1\n")
    before = tree_digest(tmp_path)
    (tmp_path / "m.py").write_text("x = 2\n")
    assert tree_digest(tmp_path) != before
    assert code_digest() == code_digest()


def test_every_named_file_of_a_scenario_is_found():
    sc = {"excitation": {"lateral": {"type": "record", "file": "ns.at2"}},
          "vehicle": {"file": "car.toml"}, "track": {"wheel": "s1002"}}
    assert sorted(named_files(sc)) == [("scenario.excitation.lateral", "ns.at2"),
                                       ("scenario.vehicle", "car.toml")]
