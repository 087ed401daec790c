"""A real Dask cluster on localhost (issue 13): ``dask scheduler`` and two ``dask worker``
processes; a sweep through ``--scheduler tcp://127.0.0.1:PORT`` gives the threaded run's curve
exactly, also when a worker is killed in the middle of the sweep (Dask reruns its task
elsewhere; the finished points are kept)."""

import json
import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from derail.studies.curves import curve_file
from derail.studies.curves import limit_curve as lc
from derail.studies.curves.curve_options import CurveOptions

pytestmark = pytest.mark.slow  # whole commands, reports and clusters

pytest.importorskip("distributed")
DASK = Path(sys.executable).with_name("dask")


def _opts():
    return CurveOptions(frequencies=[2.0, 2.5, 3.0], amp_max_m=0.4, tol_m=0.05,
                           check_monotonic=False)


def _strip(points):
    return json.loads(json.dumps([{**{k: v for k, v in p.items() if k != "runs"},
                                   "runs": [{k: v for k, v in r.items() if k != "wall_s"}
                                            for r in p["runs"]]} for p in points],
                                 default=float))


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_for_workers(addr, n):
    """Until the scheduler at ``addr`` has ``n`` workers (90 s at the most)."""
    from dask.distributed import Client

    t0 = time.time()
    with Client(addr, timeout=60) as c:
        while len(c.scheduler_info()["workers"]) < n:
            if time.time() - t0 > 90:
                pytest.fail(f"the Dask cluster at {addr} did not have {n} workers in 90 s")
            time.sleep(0.2)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    if not DASK.exists() and shutil.which("dask") is None:
        pytest.fail("the dask command is missing: install derail's dependencies")
    exe = str(DASK if DASK.exists() else shutil.which("dask"))
    tmp_path = tmp_path_factory.mktemp("cluster")
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ)
    procs = [subprocess.Popen([exe, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, cwd=tmp_path)]
    workers = []
    for k in range(2):
        w = subprocess.Popen([exe, "worker", addr, "--nthreads", "1", "--no-nanny",
                              "--no-dashboard", "--name", f"w{k}"], env=env,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=tmp_path)
        workers.append(w)
    procs += workers
    _wait_for_workers(addr, 2)
    yield addr, workers
    for p in procs:  # nothing of theirs is kept: no need to wait for a graceful stop
        if p.poll() is None:
            p.kill()
    for p in procs:
        p.wait(timeout=20)


@pytest.fixture(scope="module")
def threaded(tmp_path_factory):
    return lc.limit_curve(_opts(), tmp_path_factory.mktemp("t") / "t.h5", workers=2)


def test_real_cluster_gives_the_threaded_curve(cluster, threaded, tmp_path):
    addr, _ = cluster
    pts = lc.limit_curve(_opts(), tmp_path / "c.h5", scheduler=addr)
    assert _strip(pts) == _strip(threaded)


def test_killed_worker_costs_only_its_task(cluster, threaded, tmp_path):
    """(Runs last: it leaves the cluster with one worker.)"""
    addr, workers = cluster
    killed = []

    def progress(done, total, note=""):
        if done >= 1 and not killed:  # a point is in; the other worker is mid-task
            for w in workers:
                if w.poll() is None:
                    w.kill()
                    killed.append(w)
                    break

    pts = lc.limit_curve(_opts(), tmp_path / "k.h5", scheduler=addr, progress=progress)
    assert killed and killed[0].poll() is not None
    assert _strip(pts) == _strip(threaded)
    assert _strip(curve_file.read_curve(tmp_path / "k.h5")["points"]) == _strip(threaded)


def _one_worker_cluster(tmp_path):
    """A scheduler and one worker on localhost: (address, scheduler process, worker)."""
    exe = str(DASK if DASK.exists() else shutil.which("dask"))
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    sched = subprocess.Popen([exe, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                              "--no-dashboard"], stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL, cwd=tmp_path)
    worker = subprocess.Popen([exe, "worker", addr, "--nthreads", "1", "--no-nanny",
                               "--no-dashboard"], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, cwd=tmp_path)
    _wait_for_workers(addr, 1)
    return addr, sched, worker


@pytest.mark.parametrize("kill", ["worker", "scheduler"])
def test_a_lost_node_stops_the_sweep_in_one_line(tmp_path, kill):
    """The only worker killed: the sweep waited forever; the scheduler killed: 37 lines of
    tracebacks, then 'unexpected FutureCancelledError'. Now every wait is bounded: one line
    naming the address and what was not finished, exit 2, the finished points kept
    (issue 40)."""
    addr, sched, worker = _one_worker_cluster(tmp_path)
    out = tmp_path / "curve"
    env = {**os.environ, "DERAIL_DASK_WORKER_WAIT": "5"}
    proc = subprocess.Popen([sys.executable, "-m", "derail.cli", "limit-curve",
                             "--frequencies", "2.0,2.5,3.0", "--amp-max", "0.4", "--tol",
                             "0.05", "--chain", "1", "--scheduler", addr, "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        t0 = time.time()
        while not (out / "limit_curve.h5").exists() and proc.poll() is None:
            assert time.time() - t0 < 180, "no point finished"
            time.sleep(0.05)
        (worker if kill == "worker" else sched).kill()
        _, stderr = proc.communicate(timeout=150)
    finally:
        for p in (proc, worker, sched):
            if p.poll() is None:
                p.kill()
    if proc.returncode == 0:  # the sweep finished before the kill reached it: nothing to see
        pytest.skip("the sweep was done before the node was killed")
    lines = [ln for ln in stderr.strip().splitlines()  # less the warning and progress lines
             if not ln.startswith(("warning:", "limit curve:"))]
    assert proc.returncode == 2, stderr
    assert len(lines) == 1 and addr in lines[0] and "Traceback" not in stderr, stderr
    assert "not finished" in lines[0] and "unexpected" not in lines[0]
    kept = curve_file.read_curve(out / "limit_curve.h5")["points"]
    assert 1 <= len(kept) < 3
