"""The library leaves the process as it found it: ``import derail``, its API and its kernels
change no environment variable, logger level or signal handler (process state is the command
line's to set), nor does a study on a local Dask cluster."""

import json
import subprocess
import sys

import pytest

SNAPSHOT = """
import json, logging, os, signal
def state():
    return {"env": dict(os.environ), "sigint": repr(signal.getsignal(signal.SIGINT)),
            "sigterm": repr(signal.getsignal(signal.SIGTERM)),
            "levels": {n: logging.getLogger(n).level
                       for n in list(logging.root.manager.loggerDict) + ["root"]}}
before = state()
"""

COMPARE = """
after = state()
diff = {"env": sorted(k for k in set(before["env"]) | set(after["env"])
                      if before["env"].get(k) != after["env"].get(k)),
        "sigint": before["sigint"] != after["sigint"],
        "sigterm": before["sigterm"] != after["sigterm"],
        "levels": sorted(n for n, v in before["levels"].items()
                         if after["levels"].get(n, v) != v)}
print(json.dumps(diff))
"""


def _changes(body: str) -> dict:
    out = subprocess.run([sys.executable, "-c", SNAPSHOT + body + COMPARE], check=True,
                         capture_output=True, text=True, timeout=600)
    return json.loads(out.stdout.strip().splitlines()[-1])


NOTHING = {"env": [], "sigint": False, "sigterm": False, "levels": []}


def test_import_and_the_api_change_no_process_state():
    assert _changes("""
import derail
for name in derail.__all__:
    getattr(derail, name)
import derail.kernels.dynamics
r = derail.creep_force(0.006, 0.004, 1e5, 0.3, eta=1e-3)
""") == NOTHING


@pytest.mark.slow
def test_a_study_on_a_local_cluster_changes_no_process_state():
    """The executor starts and closes its own cluster (its workers silenced through the
    cluster's own option, not the environment): of the process's state it changes only
    what distributed changes for any cluster (its nanny's variables), no logger level and
    no signal handler."""
    ours = _changes("""
from derail.studies.engine.executor import Executor
ex = Executor(scheduler="local")
got = sorted(r for _, r in ex.map(abs, [-1, -2], remote=lambda t: (abs, t)))
assert got == [1, 2], got
""")
    plain = _changes("""
from dask.distributed import Client, LocalCluster
cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                       dashboard_address=None)
client = Client(cluster)
assert sorted(client.gather([client.submit(abs, t) for t in (-1, -2)])) == [1, 2]
client.close()
cluster.close()
""")
    assert set(ours["env"]) <= set(plain["env"]), ours["env"]
    assert "DASK_LOGGING__DISTRIBUTED" not in ours["env"]
    assert {k: v for k, v in ours.items() if k != "env"} == {
        k: v for k, v in NOTHING.items() if k != "env"}
