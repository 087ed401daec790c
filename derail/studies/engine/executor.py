"""The one executor of every study: its tasks on one thread, on the local cores (threads:
the compiled run loop releases the GIL), or as Dask tasks (a scheduler, or "local": a cluster
of one process per core), results as they finish. On Ctrl-C or an error every run in flight
is stopped (``stop``; the runs end at their next chunk with RunInterrupted and are never
counted), the tasks not started are cancelled, and the exception goes on."""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import os
import threading
from contextlib import contextmanager

from derail.errors import InputError, SchedulerError


class Cache:
    """Objects a study builds once and its tasks share (the models of the evaluators), made
    under a lock the first time a key is asked for."""

    def __init__(self):
        self._items: dict = {}
        self._lock = threading.Lock()

    def get(self, key, make):
        """The object at ``key``, made by ``make()`` under the lock the first time it is asked
        for."""
        with self._lock:
            if key not in self._items:
                self._items[key] = make()
            return self._items[key]


#: the cache of a Dask worker process: what its tasks of one study share
WORKER_CACHE = Cache()


class Executor:
    """Runs ``fn(task)`` for every task and yields ``(task, result)`` as they finish.

    ``workers``: threads on this machine (default: one per core; 1 runs the tasks in order on
    the calling thread). ``scheduler``: None, "local" or tcp://HOST:PORT for Dask; a Dask task
    calls ``remote(task)`` = (function, *args), a module-level function the workers can
    import. ``stop`` is the event the study's runs watch; it is set on Ctrl-C or an error.
    """

    def __init__(self, workers: int | None = None, scheduler: str | None = None):
        if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                    or workers < 1):
            raise InputError(f"`workers` must be 1 or more (a whole number), got {workers!r}")
        check_scheduler(scheduler)
        self.workers = workers or os.cpu_count() or 1
        self.scheduler = scheduler
        self.stop = threading.Event()

    @property
    def remote(self) -> bool:
        """True when the tasks run as Dask tasks (in other processes)."""
        return bool(self.scheduler)

    def map(self, fn, tasks, remote=None):
        """``(task, fn(task))`` for every task as it finishes (``remote(task)`` = (function,
        *args) as a Dask task where the executor has a scheduler); on Ctrl-C or an error the
        runs in flight are stopped and the error goes on."""
        tasks = list(tasks)
        if not tasks:
            return
        if self.remote:
            if remote is None:
                raise InputError("this study runs on this machine only; drop `scheduler`")
            yield from self._dask(tasks, remote)
        elif self.workers <= 1 or len(tasks) == 1:
            for t in tasks:
                if self.stop.is_set():
                    return
                yield t, fn(t)
        else:
            yield from self._threads(tasks, fn)

    def _threads(self, tasks, fn):
        from concurrent.futures import ThreadPoolExecutor, as_completed, wait

        with ThreadPoolExecutor(max_workers=min(self.workers, len(tasks))) as pool:
            futs = {pool.submit(fn, t): k for k, t in enumerate(tasks)}
            try:
                for fu in as_completed(futs):
                    yield tasks[futs[fu]], fu.result()
            except BaseException:
                self.stop.set()
                for fu in futs:
                    fu.cancel()
                wait(list(futs))  # the runs in flight end at their next chunk
                raise

    def _dask(self, tasks, remote):
        with dask_client(self.scheduler) as client:
            futs = {}
            for k, t in enumerate(tasks):
                fn, *args = remote(t)
                futs[client.submit(fn, *args, pure=False)] = k
            for fu, res in dask_results(client, futs, self.scheduler):
                yield tasks[futs[fu]], res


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
        cluster, client = _local_cluster(LocalCluster, Client)
    else:
        client = _connect(Client, scheduler)
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            _close(cluster)


#: the context a local cluster starts in: none in the library; the command line sets one that
#: holds Ctrl-C until the cluster has started (its signal handler is the command line's to
#: set), which yields a list that holds the signal if one came
cluster_start_guard = contextlib.nullcontext


def _local_cluster(cluster_class, client_class):
    """A cluster of one process per core and its client. The cluster starts in a thread of
    its own, so that Ctrl-C (the main thread's) waits for it to start whole, then closes it
    and goes on: a worker process interrupted while its nanny spawns it would print the
    spawn's traceback from a process of its own. Its workers log only what is critical: a
    task's error reaches the caller as an exception anyway, and the teardown of workers busy
    with a task would print heartbeat tracebacks that say nothing to the user."""
    import logging

    made = {}

    def start():
        try:
            made["cluster"] = cluster_class(n_workers=os.cpu_count() or 1,
                                            threads_per_worker=1, processes=True,
                                            dashboard_address=None,
                                            silence_logs=logging.CRITICAL)
            made["client"] = client_class(made["cluster"])
        except BaseException as exc:  # noqa: BLE001  (raised below, in the caller's thread)
            made["error"] = exc

    interrupted = False
    with cluster_start_guard() as held:
        th = threading.Thread(target=start, daemon=True, name="derail-dask-start")
        th.start()
        while th.is_alive():
            try:
                th.join(0.05)
            except KeyboardInterrupt:
                interrupted = True
    interrupted = interrupted or bool(held)
    if interrupted or "error" in made:
        if "client" in made:
            made["client"].close()
        if "cluster" in made:
            _close(made["cluster"])
        if interrupted:
            raise KeyboardInterrupt
        raise made["error"]
    return made["cluster"], made["client"]


def _close(cluster) -> None:
    """Close a local cluster; on a second Ctrl-C while it closes, leave it to the exit hook
    without a traceback (nothing of it is kept)."""
    try:
        cluster.close(timeout=10)
    except BaseException:
        cluster.shutdown_on_close = False
        raise


#: how long a scheduler may take to answer [s]; the wait holds whatever the peer does
CONNECT_TIMEOUT = 20.0


def _connect(client_class, scheduler):
    """A Client on ``scheduler``, or a SchedulerError within CONNECT_TIMEOUT (+ a second):
    a peer that accepts and stays silent, or answers another protocol, cannot hang the
    command (the connection is made in a daemon thread that is abandoned on time out)."""
    result = {}

    def connect():
        try:
            result["client"] = client_class(scheduler, timeout=CONNECT_TIMEOUT)
        except BaseException as exc:  # noqa: BLE001  (reported below, whatever it was)
            result["error"] = exc

    th = threading.Thread(target=connect, daemon=True, name="derail-dask-connect")
    th.start()
    th.join(CONNECT_TIMEOUT + 1.0)
    if "client" in result:
        return result["client"]
    if th.is_alive():
        raise SchedulerError(f"the Dask scheduler at {scheduler} did not answer within "
                         f"{CONNECT_TIMEOUT:g} s (expected a Dask scheduler there: "
                         "dask scheduler, or `scheduler` local)")
    exc = result.get("error")
    if isinstance(exc, OSError | TimeoutError):
        raise SchedulerError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
    raise SchedulerError(f"{scheduler} answered, but not as a Dask scheduler "
                     f"({type(exc).__name__}); expected one there (dask scheduler, or "
                     "`scheduler` local)") from None


#: how often a sweep on Dask looks at its scheduler while no task finishes [s]
DASK_POLL_S = 2.0


def worker_wait_s() -> float:
    """How long a sweep waits for a worker while its scheduler has none [s]: 60, or the
    DERAIL_DASK_WORKER_WAIT environment variable (a cluster whose workers take longer to
    come back)."""
    try:
        return max(1.0, float(os.environ.get("DERAIL_DASK_WORKER_WAIT", "60")))
    except ValueError:
        raise InputError("DERAIL_DASK_WORKER_WAIT must be a number of seconds, got "
                         f"{os.environ['DERAIL_DASK_WORKER_WAIT']!r}") from None


def dask_results(client, futs, address="local"):
    """(future, result) as they finish. Every wait is bounded: a task lost with its worker is
    rerun by Dask where another worker exists; with no worker for ``worker_wait_s`` seconds,
    or the scheduler lost, the sweep stops with a SchedulerError naming ``address`` and what
    was not finished (the finished points are already kept). On Ctrl-C or an error the tasks
    in flight are cancelled (never counted)."""
    import time

    from dask.distributed import wait

    pending = set(futs)
    alone_since = None
    try:
        while pending:
            try:
                done, pending = wait(list(pending), timeout=DASK_POLL_S,
                                     return_when="FIRST_COMPLETED")
            except TimeoutError:  # dask's TimeoutError is the builtin one
                done = set()
            except CANCELLED:  # the client lost its scheduler: every future cancelled
                raise _lost(address, len(pending)) from None
            for fu in done:
                yield fu, _task_result(fu, address, len(pending) + 1)
            if done:
                alone_since = None
                continue
            if _workers(client, address, len(pending)) > 0:
                alone_since = None
            elif alone_since is None:
                alone_since = time.monotonic()
            elif time.monotonic() - alone_since > worker_wait_s():
                raise SchedulerError(f"the Dask scheduler at {address} has had no worker for "
                                 f"{worker_wait_s():g} s; {len(pending)} task(s) not finished "
                                 "(the finished points are kept: the same command resumes)")
    except BaseException:
        try:
            client.cancel(list(futs))
        except Exception:  # noqa: BLE001  (a lost scheduler cannot cancel; nothing to keep)
            pass
        raise


#: what a future raises once cancelled from outside (distributed's cancellations derive
#: from asyncio's, a BaseException, or from concurrent.futures')
CANCELLED = (asyncio.CancelledError, concurrent.futures.CancelledError)


def _lost(address, n) -> SchedulerError:
    return SchedulerError(f"lost the Dask scheduler at {address}; {n} task(s) not finished (the "
                      "finished points are kept: the same command resumes once it is back)")


def _task_result(fu, address, n):
    """A finished task's result; a task cancelled from outside (its scheduler gone) as one
    line. A task's own error goes on as it is."""
    if fu.status == "cancelled":
        raise _lost(address, n)
    try:
        return fu.result()
    except CANCELLED:
        raise _lost(address, n) from None


def _workers(client, address, n) -> int:
    """The scheduler's number of workers (a SchedulerError if it no longer answers)."""
    try:
        return len(client.scheduler_info().get("workers", {}))
    except (OSError, TimeoutError, RuntimeError) as exc:
        raise _lost(address, n) from exc


def check_scheduler(scheduler) -> None:
    """None, 'local' or a Dask address PROTOCOL://HOST:PORT."""
    import re

    if scheduler is None or scheduler == "local":
        return
    if not re.fullmatch(r"(tcp|tls|ucx|inproc)://[^\s:/]+(:\d+)?", str(scheduler)):
        raise InputError(f"`scheduler` must be 'local' or a Dask address like "
                         f"tcp://HOST:8786, got {scheduler!r}")
