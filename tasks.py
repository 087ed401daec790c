"""Set-up and task runner that needs nothing but Python 3.11 and pip.

    python3 tasks.py run    # create .venv if needed, install derail, run the main job
    python3 tasks.py test   # create .venv if needed, install derail[dev], run ruff and pytest
    python3 tasks.py paper  # every study of the paper -> results/paper/report.md (--quick)

The virtual environment is (re)installed whenever pyproject.toml is newer than it.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"
BIN = VENV / ("Scripts" if os.name == "nt" else "bin")
STAMP = VENV / ".derail-installed"


def _run(cmd: list[str], **kw) -> None:
    print("+", " ".join(str(c) for c in cmd), flush=True)
    subprocess.run([str(c) for c in cmd], check=True, cwd=ROOT, **kw)


def ensure_venv() -> None:
    pyproject = ROOT / "pyproject.toml"
    if STAMP.exists() and STAMP.stat().st_mtime >= pyproject.stat().st_mtime:
        return
    if not (BIN / "python").exists():
        _run([sys.executable, "-m", "venv", VENV])
    _run([BIN / "python", "-m", "pip", "install", "-q", "--upgrade", "pip"])
    _run([BIN / "python", "-m", "pip", "install", "-q", "-e", ".[dev]"])
    STAMP.touch()


def main(argv: list[str]) -> int:
    if len(argv) < 1 or argv[0] not in ("run", "test", "paper"):
        print(__doc__)
        return 2
    ensure_venv()
    try:
        if argv[0] in ("run", "paper"):
            # compiled kernels and contact tables in the project's cache folder: the first
            # command compiles and tabulates once, every later one loads (unless the user
            # points NUMBA_CACHE_DIR / DERAIL_CACHE_DIR elsewhere)
            env = dict(os.environ)
            env.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".cache" / "numba"))
            env.setdefault("DERAIL_CACHE_DIR", str(ROOT / ".cache" / "derail"))
            if argv[0] == "run":
                _run([BIN / "derail", "limit-curve", "--out", "results/limit-curve",
                      *argv[1:]], env=env)
            else:
                _run([BIN / "derail", "paper", "--out", "results/paper", *argv[1:]], env=env)
        else:
            env = dict(os.environ)
            env["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="derail-numba-")
            _run([BIN / "ruff", "check", "."], env=env)
            _run([BIN / "python", "-m", "pytest", "-q", *argv[1:]], env=env)
    except subprocess.CalledProcessError as exc:
        return exc.returncode or 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
