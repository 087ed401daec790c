"""The options' shared checks (derail.studies.engine.fields): a flag is a bool, a renamed field is
taken and read under its old name with a warning for one release, and a stored file's old
names are read silently."""

import dataclasses
import warnings

import pytest

from derail.errors import InputError
from derail.studies.engine.fields import check_types, from_stored, renamed


@renamed({"length": "length_m"})
@dataclasses.dataclass
class Toy:
    length_m: float = 1.0
    flag: bool = False


def test_a_flag_is_a_bool():
    check_types(Toy(flag=True), {"flag": bool})
    with pytest.raises(InputError, match="flag"):
        check_types(Toy(flag="false"), {"flag": bool})


def test_an_old_name_warns_and_works():
    with pytest.warns(DeprecationWarning, match="Toy.length is deprecated: use length_m"):
        t = Toy(length=2.0)
    assert t.length_m == 2.0
    with pytest.warns(DeprecationWarning):
        t.length = 3.0
    assert t.length_m == 3.0 and [f.name for f in dataclasses.fields(Toy)] == ["length_m",
                                                                               "flag"]


def test_a_stored_old_name_is_read_silently():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert from_stored(Toy, {"length": 4.0}).length_m == 4.0
