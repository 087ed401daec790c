"""The public API (docs/api.md): the names of ``derail.__all__``, each documented with its
parameters and an example that runs, loaded without Numba until used; the names of earlier
versions still taken for one release, with a warning."""

import doctest
import re
import subprocess
import sys
import warnings

import pytest

import derail


def test_import_derail_lists_the_api_without_numba():
    code = ("import sys, derail; names = derail.__all__; "
            "from derail import CurveOptions, limit_curve, simulate; "
            "print(len(names), 'numba' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == [str(len(derail.__all__)), "False"]
    assert len(set(derail.__all__)) == len(derail.__all__)


def test_the_api_is_the_table_of_docs_api():
    """Every name of ``__all__`` has its row in docs/api.md's table of the API, and every name
    of the table is in ``__all__``: the documented API is the API."""
    import re
    from pathlib import Path

    text = (Path(derail.__file__).parents[1] / "docs" / "api.md").read_text()
    start = text.index("| name | what it is |")
    table = text[start:text.index("\n\n", start)].splitlines()[2:]
    named = {m for row in table for m in re.findall(r"`([A-Za-z_]+)[(`]", row.split("|")[1])}
    assert named == set(derail.__all__)


@pytest.mark.parametrize("name", derail.__all__)
def test_every_name_has_parameters_and_an_example_that_runs(name):
    obj = getattr(derail, name)
    doc = obj.__doc__ or ""
    assert "Parameters\n" in doc and "Examples\n" in doc, name
    tests = [t for t in doctest.DocTestFinder(recurse=False).find(obj, name) if t.examples]
    assert tests, f"{name}: no example"
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    for t in tests:
        runner.run(t)
    assert runner.failures == 0, f"{name}: an example failed (run its doctest)"


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'limit_curves'"):
        derail.limit_curves  # noqa: B018


def test_the_names_of_earlier_versions_warn_and_still_work():
    from derail import CurveOptions, RecordOptions

    with pytest.warns(DeprecationWarning, match="use tol_m"):
        o = CurveOptions(frequencies=[1.5], tol=0.002, amp_max=0.5)
    assert (o.tol_m, o.amp_max_m) == (0.002, 0.5)
    with pytest.warns(DeprecationWarning, match="use amp_max_m"):
        assert o.amp_max == 0.5
    with pytest.warns(DeprecationWarning, match="use duration_s"):
        assert RecordOptions("kobe-ns", duration=9.0).duration_s == 9.0
    with pytest.raises(TypeError, match="both tol and tol_m"):
        CurveOptions(frequencies=[1.5], tol=0.002, tol_m=0.002)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the new names: no warning
        CurveOptions(frequencies=[1.5], tol_m=0.002, amp_max_m=0.5).validated()


def test_library_errors_name_parameters_and_the_cli_says_flags():
    from derail.cli.flags import as_flags
    from derail.errors import InputError

    with pytest.raises(InputError, match="`tol_m` must be at least"):
        derail.CurveOptions(frequencies=[1.5], tol_m=1e-9).validated()
    assert as_flags("`tol_m` must be at least 1e-05 m") == "--tol must be at least 1e-05 m"
    assert as_flags("rerun with `fresh=True`, or give another `out`") == (
        "rerun with --overwrite, or give another --out")
    assert as_flags("`speed_kmh` must be > 0") == "--speed-kmh must be > 0"


#: a parameter's unit (as its docstring gives it in brackets) -> the suffix its name carries
UNIT_SUFFIX = {"m": "_m", "s": "_s", "Hz": "_hz", "km/h": "_kmh", "m/s": "_m_s", "rad": "_rad",
               "N": "_n", "mm": "_mm"}
#: records the library returns, not inputs (their fields keep the names of the files)
OUTPUTS = {"Result"}


def _parameters(doc: str) -> list:
    """(names, type, description) of a numpydoc Parameters section."""
    import re

    m = re.search(r"Parameters\n\s*-+\n(.*?)(\n\s*\n\s*[A-Z][a-z]+\n\s*-+|\Z)", doc, re.S)
    if not m:
        return []
    lines = m.group(1).splitlines()
    base = min(len(x) - len(x.lstrip()) for x in lines if x.strip())
    out = []
    for line in lines:
        if line.strip() and len(line) - len(line.lstrip()) == base and " : " in line:
            names, typ = line.strip().split(" : ", 1)
            out.append([[n.strip() for n in names.split(",")], typ, ""])
        elif out:
            out[-1][2] += " " + line.strip()
    return out


@pytest.mark.parametrize("name", sorted(set(derail.__all__) - OUTPUTS))
def test_every_quantity_parameter_says_its_unit(name):
    """A number with a unit is named with it (``duration_s``, ``frequency_hz``, ``tol_m``):
    a user who reads a call reads its units."""
    import re

    bad = []
    for names, typ, desc in _parameters(getattr(derail, name).__doc__ or ""):
        units = [u for u in re.findall(r"\[([^\]]+)\]", desc) if u in UNIT_SUFFIX]
        if typ.startswith("float") and units:
            bad += [n for n in names if not n.endswith(UNIT_SUFFIX[units[0]])]
    assert not bad, f"{name}: {bad} have units but no unit in their names"


def test_the_renamed_quantities_warn_and_still_work():
    from derail import CurveOptions, RecordOptions, sensitivity, simulate

    with pytest.warns(DeprecationWarning, match="use t_start_s"):
        assert CurveOptions(frequencies=[1.5], t_start=0.2).t_start_s == 0.2
    with pytest.warns(DeprecationWarning, match="use structure_period_s"):
        assert RecordOptions("kobe-ns", structure_period=0.5).structure_period_s == 0.5
    with pytest.warns(DeprecationWarning, match="use duration_s"):
        assert simulate("artificial_wave", duration=0.05).time[-1] == pytest.approx(0.05)
    with pytest.warns(DeprecationWarning, match="use frequency_hz"), \
            pytest.raises(derail.InputError, match="at least one"):
        sensitivity(frequency=1.5, parameters=[], factors=[1.0])


@pytest.mark.parametrize("call, says", [
    (lambda d: d.read_curve(None), "`path` must be a file path"),
    (lambda d: d.limit_curve(d.Result), "`opts` must be a CurveOptions"),
    (lambda d: d.CalibrationOptions(vehicle=123).validated(), "`vehicle` must be a name"),
    (lambda d: d.RecordOptions("kobe-ns", duration_s="5").validated(),
     "`duration_s` must be a number"),
    (lambda d: d.record_limit(d.RecordOptions("kobe-ns"), polarities=(2,)),
     "`polarities` must be 1, -1 or both"),
    (lambda d: d.record_limit(d.RecordOptions("kobe-ns"), polarities=()),
     "`polarities` must be 1, -1 or both"),
    (lambda d: d.uncertainty(d.UncertaintyOptions(curve={"frequencies": [1.5]})),
     "`curve` must be a CurveOptions"),
    (lambda d: d.simulate(123), "`scenario` must be a bundled scenario's name"),
    (lambda d: d.simulate(None), "`scenario` must be a bundled scenario's name"),
    (lambda d: d.simulate("artificial_wave", duration_s="1"), "`duration_s` must be a number"),
])
def test_a_wrong_argument_is_an_input_error_naming_it(call, says):
    """Issue 49: each of these was a TypeError, AttributeError or ValueError from deep
    inside, or (no polarity) a study of no point."""
    with pytest.raises(derail.InputError, match=re.escape(says)):
        call(derail)
