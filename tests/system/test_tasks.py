"""tasks.py's set-up: which installer runs, the fallback to pip, and when nothing is redone.

The commands are recorded, not run (a real install is what .ci/run itself does)."""

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def tasks(tmp_path, monkeypatch):
    spec = importlib.util.spec_from_file_location("derail_tasks", ROOT / "tasks.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    venv = tmp_path / ".venv"
    monkeypatch.setattr(mod, "VENV", venv)
    monkeypatch.setattr(mod, "BIN", venv / "bin")
    monkeypatch.setattr(mod.shutil, "which", lambda name: None)  # no uv on PATH
    monkeypatch.delenv("DERAIL_INSTALLER", raising=False)
    monkeypatch.setattr(mod, "_pip_config", lambda: {})  # pip as it comes
    mod.calls = []

    def fake_run(cmd, **kw):
        cmd = [str(c) for c in cmd]
        mod.calls.append((cmd, kw.get("env")))
        if mod.fail_uv and Path(cmd[0]).name == "uv":
            raise subprocess.CalledProcessError(2, cmd)
        if cmd[1:3] == ["-m", "venv"]:
            (venv / "bin").mkdir(parents=True)
            (venv / "bin" / "python").touch()

    def fake_start(cmd, **kw):
        fake_run(cmd, **kw)
        mod.started.append([str(c) for c in cmd])

    mod.fail_uv = False
    mod.started = []
    monkeypatch.setattr(mod, "_run", fake_run)
    monkeypatch.setattr(mod, "_start", fake_start)
    return mod


def _installs(tasks):
    return [c for c, _ in tasks.calls if "install" in c]


def test_uv_installs_without_bytecode_and_the_loaded_modules_get_theirs(tasks):
    tasks.ensure_venv("dev")
    cmds = [c for c, _ in tasks.calls]
    assert cmds[0][1:3] == ["-m", "venv"]
    inst = _installs(tasks)
    assert "uv>=0.4" in inst[0] and "--no-compile" in inst[0]  # pip installs uv
    assert Path(inst[1][0]).name == "uv" and inst[1][-2:] == ["-e", ".[dev]"]
    warm, env = tasks.calls[-1]
    assert tasks.started == [warm]  # in the background, beside the command
    assert "pytest" in warm and "numba" in warm
    assert not any(m.startswith("derail") for m in warm[3:])  # the source tree is left alone
    assert "PYTHONDONTWRITEBYTECODE" not in env
    # the dev install covers the runtime: neither command installs again
    n = len(tasks.calls)
    tasks.ensure_venv("dev")
    tasks.ensure_venv("")
    assert len(tasks.calls) == n


def test_a_failing_uv_falls_back_to_pip(tasks):
    tasks.fail_uv = True
    tasks.ensure_venv("")
    inst = _installs(tasks)
    assert Path(inst[1][0]).name == "uv"
    pip = inst[2]
    assert pip[1:3] == ["-m", "pip"] and "--no-compile" in pip and pip[-2:] == ["-e", "."]
    assert (tasks.VENV / ".derail-installed").exists()


def test_derail_installer_pip_never_calls_uv(tasks, monkeypatch):
    monkeypatch.setenv("DERAIL_INSTALLER", "pip")
    tasks.ensure_venv("")
    assert all("uv" not in Path(c[0]).name and "uv>=0.4" not in c for c in _installs(tasks))
    assert len(_installs(tasks)) == 1


def test_a_changed_pyproject_reinstalls(tasks):
    tasks.ensure_venv("")
    n = len(tasks.calls)
    stamp = tasks.VENV / ".derail-installed"
    old = (ROOT / "pyproject.toml").stat().st_mtime - 10
    os.utime(stamp, (old, old))
    tasks.ensure_venv("")
    assert len(tasks.calls) > n


def test_without_a_capable_outer_pip_the_venv_gets_its_own(tasks, monkeypatch):
    monkeypatch.setattr(tasks, "_outer_pip_can_target", lambda: False)
    tasks.ensure_venv("")
    assert tasks.calls[0][0] == [sys.executable, "-m", "venv", str(tasks.VENV)]


def test_uv_gets_pip_indexes_and_constraints(tasks, monkeypatch):
    """This machine's pip configuration, as ``pip config list`` gives it."""
    monkeypatch.setattr(tasks, "_pip_config", lambda: {
        "extra-index-url": "file:///opt/a/simple file:///opt/b/simple",
        "find-links": "/opt/wheels", "constraint": "/etc/pip/c.txt", "default-timeout": "180",
        "cert": "/etc/ssl/ca.crt"})
    tasks.ensure_venv("")
    uv, env = next((c, e) for c, e in tasks.calls if Path(c[0]).name == "uv")
    line = " ".join(uv)
    assert "--index-strategy unsafe-best-match" in line  # choose among indexes as pip does
    assert ("--extra-index-url file:///opt/a/simple --extra-index-url file:///opt/b/simple"
            in line)
    assert "--find-links /opt/wheels" in line and "--constraint /etc/pip/c.txt" in line
    if "SSL_CERT_FILE" not in os.environ:
        assert env["SSL_CERT_FILE"] == "/etc/ssl/ca.crt"


def test_a_pip_setting_uv_cannot_follow_leaves_the_install_to_pip(tasks, monkeypatch):
    monkeypatch.setattr(tasks, "_pip_config", lambda: {"trusted-host": "mirror.local"})
    tasks.ensure_venv("")
    assert not any(Path(c[0]).name == "uv" or "uv>=0.4" in c for c in _installs(tasks))
    assert _installs(tasks)[0][1:3] == ["-m", "pip"]


def test_pip_config_precedence(monkeypatch):
    """Environment over [install] over [global], as pip reads its settings."""
    out = ("global.index-url='https://a/simple'\ninstall.index-url='https://b/simple'\n"
           ":env:.find-links='/w'\nglobal.find-links='/v'\nnonsense\n")
    spec = importlib.util.spec_from_file_location("derail_tasks2", ROOT / "tasks.py")
    fresh = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(fresh)
    monkeypatch.setattr(subprocess, "run",
                        lambda *a, **k: subprocess.CompletedProcess(a, 0, stdout=out))
    assert fresh._pip_config() == {"index-url": "https://b/simple", "find-links": "/w"}


def test_the_warm_up_runs_beside_the_command_and_is_waited_for(tasks, monkeypatch):
    """The command starts at once; tasks.py returns only once the warm-up has ended, also
    when the command fails (with the command's exit code)."""
    events = []

    class Warm:
        def wait(self):
            events.append("warm-up waited for")

    monkeypatch.setattr(tasks, "ensure_venv", lambda extra="": Warm())
    fail = []

    def run(cmd, **kw):
        events.append(Path(str(cmd[0])).name)
        if fail:
            raise subprocess.CalledProcessError(3, cmd)

    monkeypatch.setattr(tasks, "_run", run)
    assert tasks.main(["run"]) == 0
    assert events == ["derail", "warm-up waited for"]
    events.clear()
    fail.append(True)
    assert tasks.main(["run"]) == 3
    assert events == ["derail", "warm-up waited for"]
