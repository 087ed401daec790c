"""Light commands: ``derail creep`` runs the kernels' Python source without importing Numba
(the same numbers as the compiled kernel), and a command says so on a terminal when its
runs will compile the kernels first. How long they take is measured in benchmarks/, not
here."""

import json
import os
import subprocess
import sys
from pathlib import Path

from derail.cli import util
from derail.contact.creep import creep_force
from derail.kernels import _cache as _numba_cache

ARGS = ["--a", "0.006", "--b", "0.004", "--normal-force", "1e5", "--eta", "1e-3",
        "--phi", "0.5", "--json"]


def test_creep_runs_the_plain_kernels_with_the_compiled_numbers():
    code = ("import sys; sys.argv = ['derail', 'creep', *sys.argv[1:]];\n"
            "from derail.cli import main\n"
            "try:\n    main()\nfinally:\n"
            "    print('numba' in sys.modules, file=sys.stderr)\n")
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_DISABLE_JIT"}
    p = subprocess.run([sys.executable, "-c", code, *ARGS], capture_output=True, text=True,
                       env=env, check=True)
    assert p.stderr.strip().splitlines()[-1] == "False", "creep imported Numba"
    got = json.loads(p.stdout)
    ref = creep_force(0.006, 0.004, 1e5, 0.3, eta=1e-3, phi=0.5)  # compiled here
    for k, v in ref.as_json().items():
        assert abs(got[k] - v) <= 1e-12 * max(1.0, abs(v)), k


def test_a_cold_cache_is_announced_on_a_terminal(tmp_path, monkeypatch, capsys):
    import numba

    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path))
    assert not _numba_cache.has_compiled("train")
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    util.note_first_compile()
    assert "compiling" in capsys.readouterr().err
    util.note_first_compile(quiet=True)
    assert capsys.readouterr().err == ""
    mine = Path(_numba_cache.folder()) / "kernels_x"
    assert mine.is_relative_to(tmp_path)
    mine.mkdir(parents=True)
    (mine / "train.run-501.py311.nbi").write_bytes(b"")
    assert _numba_cache.has_compiled("train")
    util.note_first_compile()
    assert capsys.readouterr().err == ""


def test_no_note_in_a_log(tmp_path, monkeypatch, capsys):
    import numba

    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(sys.stderr, "isatty", lambda: False, raising=False)
    util.note_first_compile()
    assert capsys.readouterr().err == ""
    assert "\n" not in util.FIRST_COMPILE_NOTE  # the note is one line
