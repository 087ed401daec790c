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

from derail.studies import limit_curve as lc

pytestmark = pytest.mark.slow  # whole commands, reports and clusters

pytest.importorskip("distributed")
DASK = Path(sys.executable).with_name("dask")


def _opts():
    return lc.CurveOptions(frequencies=[2.0, 2.5, 3.0], amp_max=0.4, tol=0.05,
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
    from dask.distributed import Client

    t0 = time.time()
    with Client(addr, timeout=60) as c:
        while len(c.scheduler_info()["workers"]) < 2:
            if time.time() - t0 > 90:
                pytest.fail("the local Dask cluster did not start two workers in 90 s")
            time.sleep(0.2)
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
    assert _strip(lc.read_curve(tmp_path / "k.h5")["points"]) == _strip(threaded)
