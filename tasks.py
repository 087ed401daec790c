"""Set-up and task runner that needs nothing but Python 3.11 and pip.

    python3 tasks.py run    # create .venv if needed, install derail, run the main job
    python3 tasks.py test   # create .venv if needed, install derail[dev], run ruff and pytest
                            # (--fast: without the tests marked slow)
    python3 tasks.py paper  # every study of the paper -> results/paper/report.md (--quick)

The virtual environment is (re)installed whenever pyproject.toml is newer than it: ``run``
and ``paper`` install derail and its dependencies, ``test`` adds the ``dev`` extra. What makes
a first command from a clean clone fast (benchmarks/RESULTS.md measures it):

* the packages are installed by uv (Astral's installer, itself installed by pip into the venv
  first, in about 3 s), which downloads them in parallel: pip fetches the 150 MB one file
  after the other. uv is given pip's configured indexes, find-links and constraints
  (``pip config list``); if pip is configured with anything else, or uv cannot be installed
  or fails (no binary for the platform, an index it cannot reach), pip does the install;
  DERAIL_INSTALLER=pip asks for pip from the start;
* the venv is made without its own copy of pip when the pip that runs this script can install
  into it (``pip --python``, pip 22.3 or later): ensurepip costs seconds for nothing;
* no bytecode is compiled for every file of every package (scipy, matplotlib and pandas ship
  thousands the job never imports); the third-party modules the commands load get their
  bytecode written once after the install, as any first import would write it (also where
  PYTHONDONTWRITEBYTECODE is set, which would otherwise make every later command compile them
  again from source: 3.7 s per command here), Numba's lowering modules included (they load
  at a process's first compile or cache load: 0.4 s more per command). This runs beside the
  first command, on the core its imports and Numba compile leave free (5.6 s of set-up less
  in a clean clone), and the command waits for it before it returns.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"
BIN = VENV / ("Scripts" if os.name == "nt" else "bin")


def _run(cmd: list[str], **kw) -> None:
    print("+", " ".join(str(c) for c in cmd), flush=True)
    subprocess.run([str(c) for c in cmd], check=True, cwd=ROOT, **kw)


def _start(cmd: list[str], **kw) -> subprocess.Popen:
    """Start ``cmd`` beside the command that follows (its output is not the command's)."""
    print("+", " ".join(str(c) for c in cmd), "&", flush=True)
    return subprocess.Popen([str(c) for c in cmd], cwd=ROOT, stdout=subprocess.DEVNULL, **kw)


#: third-party modules whose bytecode is written after an install, per extra: what the commands
#: import (derail's own modules are not in it: its source tree gets no __pycache__ where
#: PYTHONDONTWRITEBYTECODE asks for none, and they compile in a fraction of a second)
WARM_IMPORTS = {
    "": ["numpy", "numba", "scipy.integrate", "scipy.interpolate", "scipy.linalg",
         "scipy.optimize", "scipy.signal", "scipy.special", "h5py", "matplotlib.pyplot",
         "typer"],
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


#: pip settings (``pip config list`` keys) that uv takes as the same option, so that uv
#: installs from the same indexes under the same constraints as pip would
UV_FROM_PIP = {"index-url": "--index-url", "extra-index-url": "--extra-index-url",
               "find-links": "--find-links", "constraint": "--constraint"}
#: pip settings that do not change what gets installed (``cert`` is passed to uv as
#: SSL_CERT_FILE)
PIP_HARMLESS = {"default-timeout", "timeout", "retries", "disable-pip-version-check", "cert",
                "progress-bar", "no-warn-script-location", "root-user-action", "quiet",
                "verbose", "no-input", "no-cache-dir", "cache-dir", "no-color"}


def _pip_config() -> dict:
    """pip's own settings for an install, {key: value} (environment over the [install]
    section over [global], as pip reads them); {} when pip cannot say."""
    try:
        out = subprocess.run([sys.executable, "-m", "pip", "config", "list"], check=True,
                             capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return {}
    rank = {"global": 0, "install": 1, ":env:": 2}
    found = {}
    for line in out.splitlines():
        head, sep, value = line.partition("=")
        section, dot, key = head.rpartition(".")
        if not (sep and dot) or section not in rank:
            continue
        if key not in found or rank[section] >= found[key][0]:
            found[key] = (rank[section], value.strip().strip("'\""))
    return {k: v for k, (_, v) in found.items()}


def _uv_options(config: dict) -> tuple[list, dict] | None:
    """uv's options and environment for pip's ``config``; None if a setting has no uv
    counterpart here (then pip installs, as configured). uv takes each package from the
    first index that has it unless told to choose among all of them as pip does (measured
    here: numba 0.68.0 from a local extra index where pip takes 0.68.1 from PyPI)."""
    args, env = ["--index-strategy", "unsafe-best-match"], {}
    for key, value in config.items():
        if key in UV_FROM_PIP:
            for item in value.split():
                args += [UV_FROM_PIP[key], item]
        elif key == "no-index" and value.lower() in ("1", "true", "yes", "on"):
            args.append("--no-index")
        elif key == "cert" and "SSL_CERT_FILE" not in os.environ:
            env["SSL_CERT_FILE"] = value
        elif key not in PIP_HARMLESS:
            print(f"pip is configured with {key!r}, which uv does not follow here; pip "
                  "installs the packages", flush=True)
            return None
    return args, env


def _install_uv() -> Path | None:
    """uv for the install: one on PATH, else installed into the venv by pip; None (pip does
    the install) if uv cannot be had."""
    found = shutil.which("uv")
    if found:
        return Path(found)
    uv = BIN / ("uv.exe" if os.name == "nt" else "uv")
    if not uv.exists():
        try:
            _run([*_pip(), "install", "-q", "--no-compile", "uv>=0.4"])
        except subprocess.CalledProcessError:
            print("uv could not be installed; pip installs the packages", flush=True)
            return None
    return uv


def _install(target: str) -> None:
    """Install ``target`` (editable) into the venv, by uv with pip's indexes and constraints,
    or else by pip; no bytecode."""
    opts = None
    if os.environ.get("DERAIL_INSTALLER", "uv") != "pip":
        opts = _uv_options(_pip_config())
    uv = _install_uv() if opts is not None else None
    if uv is not None:
        args, env = opts
        try:
            _run([uv, "pip", "install", "-q", "--python", BIN / "python", *args, "-e",
                  target], env={**os.environ, **env})
            return
        except subprocess.CalledProcessError:
            print("uv failed (its message is above); pip installs the packages", flush=True)
    _run([*_pip(), "install", "-q", "--no-compile", "-e", target])


def ensure_venv(extra: str = "") -> subprocess.Popen | None:
    """Create .venv if needed and install derail (with ``extra``) unless already done since
    pyproject.toml last changed. After an install, returns the bytecode warm-up it started in
    the background (the caller waits for it once its command is done), else None."""
    pyproject = ROOT / "pyproject.toml"
    stamps = [VENV / f".derail-installed{'-' + x if x else ''}" for x in {"", extra}]
    if all(st.exists() and st.stat().st_mtime >= pyproject.stat().st_mtime for st in stamps):
        return None
    if not (BIN / "python").exists():
        if _outer_pip_can_target():
            _run([sys.executable, "-m", "venv", "--without-pip", VENV])
        else:
            _run([sys.executable, "-m", "venv", VENV])
    _install(f".[{extra}]" if extra else ".")
    mods = WARM_IMPORTS[""] + (WARM_IMPORTS[extra] if extra else [])
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    for st in stamps:  # the dev extra includes the runtime
        st.touch()
    # import what the commands load, so that its bytecode is written; and compile one
    # trivial function: Numba imports its lowering modules only then (at the first compile
    # or cache load of every process), 0.4 s of compiling from source per command otherwise.
    # In the background: the first command compiles what it imports in memory anyway, and
    # its first seconds (imports, then Numba compiling on one core) leave a core free
    return _start([BIN / "python", "-c", "import importlib, sys; "
                   "[importlib.import_module(m) for m in sys.argv[1:]]; "
                   "import numba; numba.njit(lambda x: x + 1.0)(1.0)", *mods], env=env)


def _pytest_args(args: list[str]) -> list[str]:
    """One pytest worker per core (pytest-xdist), each test file on one worker (a file's
    module fixtures are made once); ``--fast`` (a developer's loop) leaves out the tests marked
    slow and keeps the compiled kernels between runs (``.cache/numba-test``); CI and the README
    run everything, compiled afresh."""
    workers = ["-n", "auto", "--dist", "loadfile"]
    if "--fast" in args:
        return [*workers, "-m", "not slow", *(a for a in args if a != "--fast")]
    return [*workers, *args]


def main(argv: list[str]) -> int:
    if len(argv) < 1 or argv[0] not in ("run", "test", "paper"):
        print(__doc__)
        return 2
    warm = None
    try:
        warm = ensure_venv("dev" if argv[0] == "test" else "")
        if argv[0] in ("run", "paper"):
            # compiled kernels and contact tables in derail's own default caches (`derail
            # cache` says where), the ones .venv/bin/derail uses: the first command compiles
            # and tabulates once, every later one, of either, loads
            env = dict(os.environ)
            if argv[0] == "run":
                _run([BIN / "derail", "limit-curve", "--out", "results/limit-curve",
                      *argv[1:]], env=env)
            else:
                _run([BIN / "derail", "paper", *argv[1:]], env=env)  # --quick: its own folder
        else:
            env = dict(os.environ)
            scratch = tempfile.mkdtemp(prefix="derail-numba-")
            env["NUMBA_CACHE_DIR"] = scratch
            if "--fast" in argv[1:]:  # a developer's loop keeps its compiled kernels
                env["DERAIL_TEST_NUMBA_CACHE"] = str(ROOT / ".cache" / "numba-test")
            try:
                _run([BIN / "ruff", "check", "."], env=env)
                _run([BIN / "python", "-m", "pytest", "-q", *_pytest_args(argv[1:])],
                     env=env)
            finally:  # nothing left in the system's temporary folder
                shutil.rmtree(scratch, ignore_errors=True)
    except subprocess.CalledProcessError as exc:
        return exc.returncode or 1
    finally:
        if warm is not None:
            warm.wait()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
