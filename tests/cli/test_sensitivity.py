"""The sensitivity command: bad input is one line naming the flag, nothing written."""

import pytest
from typer.testing import CliRunner

from derail.cli import app


@pytest.mark.parametrize("args, says", [
    (["--parameter", "car_body.mass", "--factors", "0"], "--factors must be positive numbers"),
    (["--parameter", "car_body.mass", "--factors", "a,b"], "--factors takes numbers"),
    (["--parameter", "car_body.mas", "--factors", "2"], "car_body.mas"),
])
def test_bad_input_names_the_flag(tmp_path, args, says):
    out = tmp_path / "o"
    res = CliRunner().invoke(app, ["sensitivity", *args, "-o", str(out)])
    assert res.exit_code == 2 and says in res.output, res.output
    assert not list(out.glob("*.h5"))
