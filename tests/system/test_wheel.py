"""``pip install derail`` works outside the checkout: the wheel carries the data (profiles,
vehicles, materials, scenarios, records) and reads it through importlib.resources. The test
builds the wheel, installs it into a fresh virtual environment (its dependencies are this
environment's, made visible by a path file, so nothing is downloaded but the build backend)
and, from a folder outside the repository, runs ``derail geometry --json``, ``derail run`` on a
scenario file given by path, the README's Python block and ``derail paper --quick``; every
module of the checkout is in the wheel (setuptools finds the packages: a list by hand had
left one out)."""

import json
import os
import re
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow


def _pip():
    """A pip that can install into another environment: this one's, or the system's."""
    for cmd in ([sys.executable, "-m", "pip"], ["python3", "-m", "pip"]):
        if subprocess.run([*cmd, "--version"], capture_output=True).returncode == 0:
            return cmd
    pytest.fail("no pip to build and install the wheel with")


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("wheel")
    pip = _pip()
    subprocess.run([*pip, "wheel", "--no-deps", "-q", "-w", str(tmp / "dist"), str(ROOT)],
                   check=True, cwd=tmp)
    wheel = next((tmp / "dist").glob("derail-*.whl"))
    with zipfile.ZipFile(wheel) as z:
        (tmp / "names.txt").write_text("\n".join(z.namelist()))
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    py = venv / "bin" / "python"
    site = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()"
                           "['purelib'])"], check=True, capture_output=True,
                          text=True).stdout.strip()
    subprocess.run([*pip, "--python", str(py), "install", "--no-deps", "--no-index", "-q",
                    str(wheel)], check=True, env=_clean_env())
    # then this environment's packages (numpy, numba, ...) behind the venv's own; a path file
    # adds the folder only, so this environment's editable derail is not seen
    Path(site, "derail-test-deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    away = tmp / "elsewhere"
    away.mkdir()
    return venv, away


def test_every_module_of_the_checkout_is_in_the_wheel(installed):
    venv, away = installed
    names = set((away.parent / "names.txt").read_text().splitlines())
    expect = {"derail/" + p.relative_to(ROOT / "derail").as_posix()
              for p in (ROOT / "derail").rglob("*.py")}
    expect |= {"derail/data/__init__.py", "derail/docs/__init__.py"}
    assert expect - names == set()


def _clean_env():
    return {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}


def _run(venv, away, args, **kw):
    return subprocess.run(args, cwd=away, env=_clean_env(), capture_output=True, text=True,
                          timeout=600, **kw)


def test_the_wheel_holds_the_data_and_imports_from_itself(installed):
    venv, away = installed
    r = _run(venv, away, [str(venv / "bin" / "python"), "-c",
                          "import derail, derail._data as d; print(derail.__file__); "
                          "print(d.DATA); print(sorted(p.name for p in d.DATA.iterdir()))"])
    assert r.returncode == 0, r.stderr
    where, data, names = r.stdout.splitlines()
    assert str(venv) in where and str(ROOT) not in where
    assert str(venv) in data
    for folder in ("materials", "profiles", "records", "scenarios", "vehicles"):
        assert folder in names


def test_geometry_json_from_another_folder(installed):
    venv, away = installed
    r = _run(venv, away, [str(venv / "bin" / "derail"), "geometry", "--json"])
    assert r.returncode == 0, r.stderr[-2000:]
    doc = json.loads(r.stdout.strip().splitlines()[-1])
    assert doc


def test_run_a_scenario_file_given_by_path(installed):
    venv, away = installed
    scenario = ROOT / "data" / "scenarios" / "artificial_wave.toml"
    out = away / "wave.h5"
    r = _run(venv, away, [str(venv / "bin" / "derail"), "run", str(scenario), "-o", str(out),
                          "--duration", "0.5", "--no-plot", "--json"])
    assert r.returncode == 0, r.stderr[-2000:]
    assert out.exists() and json.loads(r.stdout.strip().splitlines()[-1])["status"] == 0


def test_the_readme_python_block(installed):
    venv, away = installed
    readme = (ROOT / "README.md").read_text()
    code = re.search(r"```python\n(.*?)```", readme.split("## Using it", 1)[1], re.S).group(1)
    code = code.replace("frequencies=[1.0, 1.5, 2.0]",
                        "frequencies=[3.0], tol_m=0.1, amp_max_m=0.2")
    r = _run(venv, away, [str(venv / "bin" / "python"), "-c", code])
    assert r.returncode == 0, r.stderr[-2000:]
    assert (away / "wave.h5").exists() and (away / "curve.h5").exists()


def test_the_paper_report_from_the_wheel(installed):
    venv, away = installed
    r = _run(venv, away, [str(venv / "bin" / "derail"), "paper", "--quick", "-o",
                          str(away / "paper")])
    assert r.returncode == 0, r.stderr[-2000:]
    assert (away / "paper" / "report.md").exists()
