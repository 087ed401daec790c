"""Faults that must not lose data or crash (issue 28): a write refused by the file system,
two commands on one output, a killed writer's leftovers, SIGTERM."""

import os
import resource
import signal
import subprocess
import sys
import time

import pytest
from typer.testing import CliRunner

from derail.cli import app
from derail.errors import InputError, OutputError
from derail.io import acquire_output, atomic_hdf5, output_lock, release_output
from derail.run.scenario import SCENARIO_DIR

runner = CliRunner()
MIB = 1 << 20
SCENARIO = SCENARIO_DIR / "artificial_wave.toml"


def _fsize_limit():
    resource.setrlimit(resource.RLIMIT_FSIZE, (MIB, MIB))


def _derail(*args):
    return [sys.executable, "-m", "derail.cli", *args]


WRITE_2MIB = """
import sys, numpy as np
from derail.errors import OutputError
from derail.io import atomic_hdf5
try:
    with atomic_hdf5(sys.argv[1]) as h:
        h.create_dataset("x", data=np.arange(2 ** 18, dtype=float))
except OutputError as exc:
    print(exc)
    sys.exit(2)
"""


def test_a_refused_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    """Every writer goes through atomic_hdf5 (trajectory, curve, record limit, safety
    diagram, sensitivity, mounting, paper cache, geometry tables)."""
    out = tmp_path / "x.h5"
    out.write_bytes(b"the previous result")
    p = subprocess.run([sys.executable, "-c", WRITE_2MIB, str(out)], preexec_fn=_fsize_limit,
                       capture_output=True, text=True)
    assert p.returncode == 2, p.stderr
    assert "x.h5: cannot write: File too large" in p.stdout
    assert p.stderr == ""  # no traceback from HDF5
    assert out.read_bytes() == b"the previous result"
    assert sorted(f.name for f in tmp_path.iterdir()) == ["x.h5"]


@pytest.mark.slow
def test_run_under_a_1mib_file_size_limit_exits_2_with_one_line(tmp_path):
    p = subprocess.run(_derail("run", str(SCENARIO), "-o", str(tmp_path / "r.h5"), "--no-plot",
                               "--duration", "3"), preexec_fn=_fsize_limit,
                       capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    assert p.stderr.count("\n") == 1 and "r.h5: cannot write: File too large" in p.stderr
    assert list(tmp_path.iterdir()) == []


HOLD = """
import sys, time
from derail.io import acquire_output
acquire_output(sys.argv[1])
print("held", flush=True)
time.sleep(120)
"""


@pytest.fixture
def holder():
    procs = []

    def hold(path):
        p = subprocess.Popen([sys.executable, "-c", HOLD, str(path)], stdout=subprocess.PIPE,
                             text=True)
        assert p.stdout.readline().strip() == "held"
        procs.append(p)
        return p

    yield hold
    for p in procs:
        p.kill()
        p.wait()


@pytest.mark.parametrize("args, locked", [
    (["run", str(SCENARIO), "-o", "{d}/r.h5"], "{d}/r.h5"),
    (["limit-curve", "--frequencies", "2.0", "-o", "{d}/curve"], "{d}/curve/limit_curve.h5"),
    (["mounting", "--attack-angle", "0", "-o", "{d}/m"], "{d}/m/mounting.h5"),
    (["modes", "-o", "{d}/modes"], "{d}/modes/modes.csv"),
])
def test_a_second_command_on_one_output_stops_at_once(tmp_path, holder, args, locked):
    d = str(tmp_path)
    p = holder(locked.format(d=d))
    t0 = time.perf_counter()
    res = runner.invoke(app, [a.format(d=d) for a in args])
    assert res.exit_code == 2, res.output
    assert f"in use by another derail command (pid {p.pid})" in res.output
    assert time.perf_counter() - t0 < 5.0  # before any run


def test_a_refused_command_leaves_no_folder(tmp_path, holder):
    holder(tmp_path / "a" / "limit_curve.h5")
    with pytest.raises(InputError, match="in use"):
        acquire_output(tmp_path / "b" / "c" / "x.h5")  # free: taken ...
        acquire_output(tmp_path / "a" / "limit_curve.h5")
    release_output(tmp_path / "b" / "c" / "x.h5")
    assert not (tmp_path / "b").exists()  # ... and given back: its folders go with it


def test_the_lock_of_a_dead_command_is_taken_over(tmp_path, holder):
    out = tmp_path / "x.h5"
    p = holder(out)
    with pytest.raises(InputError, match=f"pid {p.pid}"):
        acquire_output(out)
    p.kill()
    p.wait()
    with output_lock(out):  # the kernel dropped the dead process's lock
        assert (tmp_path / "x.h5.lock").read_text() == str(os.getpid())
    assert not (tmp_path / "x.h5.lock").exists()


def test_a_killed_writers_temporary_files_are_removed_at_the_next_start(tmp_path):
    out = tmp_path / "x.h5"
    stale = tmp_path / "x.h5.k2j4l1.tmp"
    stale.write_bytes(b"half")
    other = tmp_path / "y.h5.abcd.tmp"  # another output's: not ours to remove
    other.write_bytes(b"half")
    with output_lock(out), atomic_hdf5(out) as h:
        h.attrs["ok"] = 1
    assert not stale.exists() and other.exists()


def test_the_lock_is_reentrant_in_one_process(tmp_path):
    out = tmp_path / "x.h5"
    with output_lock(out), output_lock(out), atomic_hdf5(out) as h:
        h.attrs["ok"] = 1
    assert sorted(f.name for f in tmp_path.iterdir()) == ["x.h5"]


def test_an_output_error_is_an_oserror_naming_the_file():
    e = OutputError("cannot write: No space left on device", path="c.h5")
    assert isinstance(e, OSError) and str(e).startswith("c.h5: ")


@pytest.mark.slow
def test_sigterm_ends_a_run_like_ctrl_c_and_exits_143(tmp_path):
    out = tmp_path / "k.h5"
    p = subprocess.Popen(_derail("run", str(SCENARIO_DIR / "kobe_200kmh.toml"), "-o", str(out),
                                 "--no-plot", "--duration", "60"), stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    t0 = time.time()
    while not (tmp_path / "k.h5.lock").exists():  # the command has started
        assert p.poll() is None and time.time() - t0 < 60
        time.sleep(0.05)
    time.sleep(2.0)  # in the middle of the run
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 143, err
    assert "interrupted" in err and "Traceback" not in err, err
    if "trajectory was written" in err:  # the signal came during the write: it waited for
        from derail.run.result import read_result  # it, and the message says so

        assert read_result(out).time.size > 0 and [f.name for f in tmp_path.iterdir()] == [
            "k.h5"]
    else:
        assert not out.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_a_signal_during_a_run_of_a_tiny_step_is_answered_at_once(tmp_path):
    """Issue 49: the run loop went back to Python once a simulated second, so at a step of
    1e-6 s a SIGTERM waited 34 s (1e-9: 15 minutes). Chunks are now at most
    steps_per_call(dt) coarse steps: the run says it is costly before it starts, and a
    signal ends it within a chunk (under 1 s here; the bound asserted is loose, for loaded
    machines)."""
    out = tmp_path / "t.h5"
    p = subprocess.Popen(_derail("run", str(SCENARIO), "-o", str(out), "--no-plot",
                                 "--set", "solver.dt_tread=1e-6"),
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         cwd=tmp_path)
    t0 = time.time()
    line = ""
    while "coarse steps" not in line:  # the warning comes right before the run loop
        assert p.poll() is None and time.time() - t0 < 120, line
        line = p.stderr.readline()
    time.sleep(3.0)  # inside the loop, past its compilation
    p.send_signal(signal.SIGTERM)
    t1 = time.time()
    _, err = p.communicate(timeout=60)
    waited = time.time() - t1
    assert p.returncode == 143, err
    assert "minutes or more" in line and "interrupted" in err
    assert waited < 10.0, waited


@pytest.mark.slow
def test_two_sweeps_into_one_folder_the_second_refuses(tmp_path):
    out = tmp_path / "curve"
    first = subprocess.Popen(_derail("limit-curve", "--frequencies", "1.0,2.5", "--tol",
                                     "0.05", "--amp-max", "0.2", "-o", str(out), "--quiet"),
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lock = out / "limit_curve.h5.lock"
    t0 = time.time()
    while not lock.exists():
        assert first.poll() is None and time.time() - t0 < 60
        time.sleep(0.05)
    second = subprocess.run(_derail("limit-curve", "--frequencies", "3.0", "--tol", "0.1",
                                    "-o", str(out)), capture_output=True, text=True)
    assert second.returncode == 2 and "in use by another derail command" in second.stderr
    _, err = first.communicate(timeout=300)
    assert first.returncode == 0, err
    from derail.studies.curves.curve_file import read_curve

    assert [p.frequency_hz for p in read_curve(out / "limit_curve.h5")["points"]] == [1.0, 2.5]


def _edit_points(path, edit, redigest):
    import json

    import h5py

    from derail.provenance import digest

    with h5py.File(path, "r+") as h:
        pts = json.loads(h.attrs["points"])
        edit(pts)
        text = json.dumps(pts)
        h.attrs["points"] = text
        if redigest:
            h.attrs["points_digest"] = digest(text)


@pytest.mark.slow
@pytest.mark.parametrize("redigest, why", [(False, "do not match their stored digest"),
                                           (True, "no derailing run at the stored limit")])
def test_an_altered_stored_limit_is_refused_not_resumed(tmp_path, redigest, why):
    from derail.studies.curves import limit_curve as lc
    from derail.studies.curves.curve_options import CurveOptions

    def opts():
        return CurveOptions(frequencies=[3.0], tol_m=0.1, amp_max_m=0.2, check_monotonic=False)

    path = tmp_path / "c.h5"
    (pt,) = lc.limit_curve(opts(), path, workers=1)

    def halve(pts):
        pts[0]["limit_amplitude_m"] = pt.limit_amplitude_m / 2

    _edit_points(path, halve, redigest)
    with pytest.raises(InputError, match=why + ".*`fresh=True`"):
        lc.limit_curve(opts(), path, workers=1)


#: one wrong value per kind, as a dotted key: a string for a switch, an int for a switch, a
#: string for a number, a NaN vehicle value, a table given as a number
WRONG = [("track.guard.enabled", "false", "true or false"),
         ("solver.stop_on_derailment", 1, "true or false"),
         ("track.friction", "0.3", "must be a number"),
         ("track.gauge", -1.0, "must be > 0"),
         ("vehicle.overrides", {"car_body.mass": float("nan")}, "finite number"),
         ("vehicle.overrides", {"car_body.mass": -5.0}, "must be > 0")]


def _nested(key, value):
    out = node = {}
    parts = key.split(".")
    for p in parts[:-1]:
        node[p] = {}
        node = node[p]
    node[parts[-1]] = value
    return out


def _toml_value(v):
    if isinstance(v, dict):
        return "{ " + ", ".join(f'"{k}" = {_toml_value(x)}' for k, x in v.items()) + " }"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    return "nan" if v != v else repr(v)


@pytest.mark.parametrize("key, value, why", WRONG)
def test_every_path_into_a_model_refuses_the_same_wrong_values(tmp_path, key, value, why):
    from derail.run.scenario import load_scenario
    from derail.vehicle.parameters import load_vehicle

    with pytest.raises(InputError, match=why):  # the API's dict
        load_scenario(_nested(key, value))
    section, _, leaf = key.rpartition(".")
    f = tmp_path / "s.toml"
    f.write_text(f"[{section}]\n{leaf} = {_toml_value(value)}\n")
    with pytest.raises(InputError, match=why):  # a file
        load_scenario(str(f))
    if not isinstance(value, dict):
        with pytest.raises(InputError, match=why):  # --set
            load_scenario({}, {key: value})
    else:
        with pytest.raises(InputError, match=why):  # the vehicle's own overrides
            load_vehicle("shinkansen", value)


def _server(reply: bytes | None):
    """A TCP server on localhost that accepts and then stays silent (``reply`` None) or
    answers ``reply`` to whatever it is sent."""
    import socket
    import threading

    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)
    conns = []

    def serve():
        while True:
            try:
                c, _ = srv.accept()
            except OSError:
                return
            conns.append(c)
            if reply is not None:
                try:
                    c.recv(4096)
                    c.sendall(reply)
                except OSError:
                    pass

    threading.Thread(target=serve, daemon=True).start()
    return srv, conns


@pytest.mark.parametrize("reply, why", [(None, "did not answer within 2 s"),
                                        (b"\xff" * 64, "answered, but not as a Dask")])
def test_a_scheduler_that_does_not_speak_dask_is_refused_on_time(tmp_path, monkeypatch,
                                                                  reply, why):
    from derail.studies.engine import executor

    monkeypatch.setattr(executor, "CONNECT_TIMEOUT", 2.0)
    srv, conns = _server(reply)
    addr = f"tcp://127.0.0.1:{srv.getsockname()[1]}"
    out = tmp_path / "curve"
    t0 = time.perf_counter()
    res = runner.invoke(app, ["limit-curve", "--frequencies", "2.0", "--scheduler", addr,
                              "-o", str(out)])
    wall = time.perf_counter() - t0
    srv.close()
    for c in conns:
        c.close()
    assert res.exit_code == 2, res.output
    assert why in res.output and addr in res.output
    assert wall < 2.0 + 5.0
    assert not out.exists()  # a refused command leaves no folder


def test_a_run_too_long_for_the_memory_is_refused_before_it_starts(tmp_path):
    from derail.run.assembly import available_memory, output_bytes

    n = 99999 * 1000 + 1  # --duration 99999 at the default output step (1 ms)
    assert output_bytes(n) > available_memory()  # this machine cannot hold it
    t0 = time.perf_counter()
    res = runner.invoke(app, ["run", str(SCENARIO), "-o", str(tmp_path / "r.h5"),
                              "--duration", "99999", "--no-plot"])
    assert res.exit_code == 2, res.output
    assert "GiB for its trajectory" in res.output and "raise solver.output_dt" in res.output
    assert time.perf_counter() - t0 < 30.0 and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("make, args, says", [
    (lambda d: (d / "rec").mkdir(), ["excitation", "--record", "{d}/rec", "-o", "{d}/o"],
     "is a folder, not a record file"),
    (lambda d: (d / "afile").write_text("x"),
     ["run", str(SCENARIO), "-o", "{d}/afile/x.h5"], "afile is a file, not a folder"),
    (lambda d: None, ["limit-curve", "--frequencies", "2", "--tol", "5", "-o", "{d}/c"],
     "--tol (5 m) must not exceed the amplitude bracket"),
])
def test_messages_name_the_real_cause(tmp_path, make, args, says):
    make(tmp_path)
    before = sorted(p.name for p in tmp_path.iterdir())
    res = runner.invoke(app, [a.format(d=tmp_path) for a in args])
    assert res.exit_code == 2, res.output
    assert says in res.output and res.output.count("\n") == 1, res.output
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing written


def test_implausible_values_are_said_not_refused():
    from derail.errors import PlausibilityWarning
    from derail.run.scenario import load_scenario
    from derail.studies.curves.curve_options import CurveOptions
    from derail.vehicle.parameters import load_vehicle

    with pytest.warns(PlausibilityWarning, match="track.friction = 1.5"):
        load_scenario({"track": {"friction": 1.5}})
    with pytest.warns(PlausibilityWarning, match="did you mean 0.08 m"):
        load_scenario({"excitation": {"lateral": {"type": "sine", "amplitude": 80.0,
                                                  "frequency": 1.0}}})
    with pytest.warns(PlausibilityWarning, match="car_body.cg_height = 6"):
        load_vehicle("shinkansen", {"car_body.cg_height": 6.0})
    with pytest.warns(PlausibilityWarning, match="did you mean 0.005 m"):
        CurveOptions(frequencies=[1.0], amp_max_m=5.0).validated()  # (over 10 m is refused)


@pytest.mark.slow
def test_a_plausibility_warning_is_one_line_on_the_command_line(tmp_path):
    p = subprocess.run(_derail("run", str(SCENARIO), "-o", str(tmp_path / "r.h5"), "--no-plot",
                               "--duration", "0.2", "--set", "track.friction=1.5"),
                       capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert lines == ["warning: track.friction = 1.5 is far outside what is usual (0.1 to 0.6 "
                     "for steel on steel)"], p.stderr
