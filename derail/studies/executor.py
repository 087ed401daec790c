"""Dask for the sweeps (limit curves, the safety diagram): a client on a scheduler or on a
local cluster, results as they finish, and clean endings on Ctrl-C."""

from __future__ import annotations

import os
from contextlib import contextmanager

from derail.errors import InputError


@contextmanager
def dask_client(scheduler):
    """A Dask Client on ``scheduler`` (tcp://HOST:PORT, or "local": a cluster of one process
    per core on this machine, closed afterwards)."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise InputError("the Dask scheduler needs the 'distributed' package "
                         "(pip install distributed)") from None
    check_scheduler(scheduler)
    cluster = None
    if scheduler == "local":
        # our own cluster's worker processes log only what is critical: a task's error reaches
        # the caller as an exception anyway, and the teardown of workers busy with a task
        # (Ctrl-C) would print heartbeat tracebacks that say nothing to the user
        os.environ.setdefault("DASK_LOGGING__DISTRIBUTED", "critical")
        try:
            cluster = LocalCluster(n_workers=os.cpu_count() or 1, threads_per_worker=1,
                                   processes=True, dashboard_address=None)
            client = Client(cluster)
        except BaseException:  # Ctrl-C while the cluster starts
            _abandon_local_clusters()
            raise
    else:
        try:
            client = Client(scheduler, timeout=20)
        except OSError as exc:
            raise InputError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            try:
                cluster.close()
            except BaseException:
                _abandon_local_clusters()
                raise


def _abandon_local_clusters() -> None:
    """Close what an interrupted start or stop of a local cluster left behind, so that
    distributed's exit hook finds nothing to close (it prints a traceback when a worker is
    caught half-started)."""
    try:
        from distributed.deploy.spec import SpecCluster
    except ImportError:
        return
    for c in list(getattr(SpecCluster, "_instances", ())):
        try:
            c.close(timeout=10)
        except BaseException:  # already stopping on Ctrl-C: nothing of the cluster is kept
            pass
        c.shutdown_on_close = False


def dask_results(client, futs):
    """(future, result) as they finish; on Ctrl-C or an error the tasks in flight are
    cancelled (never counted) and the cluster's loggers quieted before it goes on."""
    from dask.distributed import as_completed

    try:
        for fu in as_completed(list(futs)):
            yield fu, fu.result()
    except BaseException:
        import logging

        for name in ("distributed", "tornado", "asyncio"):
            logging.getLogger(name).setLevel(logging.CRITICAL)
        client.cancel(list(futs))
        raise


def check_scheduler(scheduler) -> None:
    """None, 'local' or a Dask address PROTOCOL://HOST:PORT."""
    import re

    if scheduler is None or scheduler == "local":
        return
    if not re.fullmatch(r"(tcp|tls|ucx|inproc)://[^\s:/]+(:\d+)?", str(scheduler)):
        raise InputError(f"--scheduler must be 'local' or a Dask address like "
                         f"tcp://HOST:8786, got {scheduler!r}")
