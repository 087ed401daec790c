"""The package's exceptions (derail.errors): where an input error is, what an output error
is, and the checks every module uses."""

import math
import warnings

import pytest

from derail.errors import (
    DerailError,
    InputError,
    OutputError,
    PlausibilityWarning,
    implausible,
    require_positive,
)


def test_an_input_error_says_where():
    assert str(InputError("bad", path="a.toml", line=3)) == "a.toml:3: bad"
    assert str(InputError("bad", path="a.toml")) == "a.toml: bad"
    e = InputError("bad")
    assert isinstance(e, ValueError) and isinstance(e, DerailError) and str(e) == "bad"


def test_an_output_error_is_an_os_error_naming_the_file():
    e = OutputError("disk full", path="out.h5")
    assert isinstance(e, OSError) and str(e) == "out.h5: disk full"


@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, math.inf])
def test_require_positive_refuses_naming_the_value(value):
    with pytest.raises(InputError, match="semi-axis a must be a finite number > 0 m"):
        require_positive("semi-axis a", value, "m")
    assert require_positive("semi-axis a", 0.006, "m") == 0.006


def test_an_implausible_value_warns_once_and_is_kept():
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        implausible("`mu`", 1.5, "0.1 to 0.6")
    assert len(seen) == 1 and issubclass(seen[0].category, PlausibilityWarning)
    assert "`mu` = 1.5 is far outside what is usual (0.1 to 0.6)" in str(seen[0].message)


def test_the_one_rule_of_a_number():
    """An input's number is an int or a float (numpy's too), never a bool, text, NaN or an
    infinity: the rule every file, option and argument is checked by."""
    import math

    import numpy as np

    from derail.errors import finite_number

    for good in (0, 1, -2.5, 1e300, np.float64(0.3), np.int64(3), np.float32(1.5)):
        assert finite_number(good), good
    for bad in (True, False, "1", None, math.nan, math.inf, -math.inf, np.nan, [1.0], 1j):
        assert not finite_number(bad), bad


def test_a_table_of_known_keys_names_what_it_lacks_and_takes():
    from derail.errors import known_keys

    assert known_keys({"a": 1}, ("a", "b"), "t") == {"a": 1}
    with pytest.raises(InputError, match=r"t has no key 'c' \(it takes a, b\)"):
        known_keys({"c": 1}, ("a", "b"), "t")
    with pytest.raises(InputError, match="t must be a table of a, b, got 3"):
        known_keys(3, ("a", "b"), "t")
