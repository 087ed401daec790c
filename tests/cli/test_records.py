"""The record studies' commands: bad input is one line naming the flag (the library's
parameter said as the command line's), nothing written."""

import pytest
from typer.testing import CliRunner

from derail.cli import app


@pytest.mark.parametrize("args, says", [
    (["record-limit", "kobe-ns", "--tol", "0"], "need 0 < --tol < --scale-max <= 100"),
    (["record-limit", "kobe-ns", "--duration", "-1"], "--duration must be > 0 s"),
    (["safety-diagram", "kobe-ns", "--periods", "30"], "--periods"),
    (["record-limit", "kobe-ns", "--vehicle", "no_such_car"], "no_such_car"),
    (["safety-diagram", "kobe-ns", "--periods", "0.5", "--vehicle", "no_such_car"],
     "no_such_car"),
])
def test_bad_input_names_the_flag(tmp_path, args, says):
    out = tmp_path / "o"
    res = CliRunner().invoke(app, [*args, "-o", str(out)])
    assert res.exit_code == 2 and says in res.output, res.output
    assert "`" not in res.output and not list(out.glob("*.h5"))
