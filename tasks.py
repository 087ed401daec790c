"""Set-up and task runner that needs nothing but Python 3.11 and pip.

    python3 tasks.py run    # create .venv if needed, install derail, run the main job
    python3 tasks.py test   # create .venv if needed, install derail[dev], run ruff and pytest
    python3 tasks.py paper  # every study of the paper -> results/paper/report.md (--quick)

The virtual environment is (re)installed whenever pyproject.toml is newer than it: ``run``
and ``paper`` install derail and its dependencies, ``test`` adds the ``dev`` extra. What makes
a first command from a clean clone fast (benchmarks/RESULTS.md measures it):

* the venv is made without its own copy of pip when the pip that runs this script can install
  into it (``pip --python``, pip 22.3 or later): ensurepip costs seconds for nothing;
* pip installs without compiling bytecode for every file of every package (scipy, matplotlib
  and pandas ship thousands the job never imports; pip compiles them one by one), and the
  modules the command loads then get their bytecode written once, as any first import would
  write it (also where PYTHONDONTWRITEBYTECODE is set, which would otherwise make every later
  command compile them again from source).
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


#: modules whose bytecode is written after an install, per extra: what the commands import
WARM_IMPORTS = {
    "": ["derail.cli", "derail.limit", "derail.simulate", "derail.model", "derail.plot",
         "derail.paper", "scipy.optimize", "scipy.linalg", "h5py", "matplotlib.pyplot",
         "numba"],
    "dev": ["pytest", "xarray", "h5netcdf", "distributed"],
}


def _outer_pip_can_target() -> bool:
    """True when the pip of the Python running this script can install into another
    environment (``pip --python``, pip 22.3 or later)."""
    try:
        import pip
    except ImportError:
        return False
    try:
        major, minor = (int(x) for x in pip.__version__.split(".")[:2])
    except ValueError:
        return False
    return (major, minor) >= (22, 3)


def _pip() -> list:
    """The command that runs pip for the venv: its own pip if it has one, else ours."""
    if (BIN / "pip").exists():
        return [BIN / "python", "-m", "pip"]
    return [sys.executable, "-m", "pip", "--python", BIN / "python"]


def ensure_venv(extra: str = "") -> None:
    """Create .venv if needed and install derail (with ``extra``) unless already done since
    pyproject.toml last changed."""
    pyproject = ROOT / "pyproject.toml"
    stamp = VENV / f".derail-installed{'-' + extra if extra else ''}"
    if stamp.exists() and stamp.stat().st_mtime >= pyproject.stat().st_mtime:
        return
    if not (BIN / "python").exists():
        if _outer_pip_can_target():
            _run([sys.executable, "-m", "venv", "--without-pip", VENV])
        else:
            _run([sys.executable, "-m", "venv", VENV])
    target = f".[{extra}]" if extra else "."
    _run([*_pip(), "install", "-q", "--no-compile", "-e", target])
    mods = WARM_IMPORTS[""] + (WARM_IMPORTS[extra] if extra else [])
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    # import what the commands load, so that its bytecode is written
    _run([BIN / "python", "-c", "import importlib, sys\nfor m in sys.argv[1:]: "
          "importlib.import_module(m)", *mods], env=env)
    stamp.touch()


def main(argv: list[str]) -> int:
    if len(argv) < 1 or argv[0] not in ("run", "test", "paper"):
        print(__doc__)
        return 2
    ensure_venv("dev" if argv[0] == "test" else "")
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
