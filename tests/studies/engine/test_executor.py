"""The one executor (derail.studies.engine.executor) on stand-in tasks: every task once, on one
thread or several; an error stops the runs in flight and goes on; a cache makes its object
once; a bad worker count or scheduler is refused naming the parameter."""

import threading

import pytest

from derail.errors import InputError
from derail.studies.engine.executor import Cache, Executor, check_scheduler


@pytest.mark.parametrize("workers", [1, 2])
def test_every_task_once(workers):
    got = dict(Executor(workers).map(lambda t: t * t, range(7)))
    assert got == {t: t * t for t in range(7)}


def test_an_error_stops_the_study_and_goes_on():
    ex = Executor(2)
    started = threading.Event()

    def task(t):
        if t == 0:
            started.wait(5)
            raise RuntimeError("a run failed")
        started.set()
        ex.stop.wait(5)  # a run in flight: ends when the study stops
        return t

    with pytest.raises(RuntimeError, match="a run failed"):
        list(ex.map(task, [0, 1]))
    assert ex.stop.is_set()


def test_a_cache_makes_its_object_once():
    made = []
    c = Cache()
    for _ in range(3):
        c.get("k", lambda: made.append(1) or object())
    assert len(made) == 1


@pytest.mark.parametrize("workers", [0, 1.5, True])
def test_a_bad_worker_count_names_the_parameter(workers):
    with pytest.raises(InputError, match="`workers` must be 1 or more"):
        Executor(workers)


def test_a_scheduler_is_local_or_an_address():
    check_scheduler("local")
    check_scheduler("tcp://node7:8786")
    with pytest.raises(InputError, match="`scheduler` must be 'local' or a Dask address"):
        check_scheduler("node7")
    with pytest.raises(InputError, match="runs on this machine only"):
        list(Executor(1, "local").map(lambda t: t, [1]))
