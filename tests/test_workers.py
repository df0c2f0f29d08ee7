"""A sweep's tasks side by side: this process takes tasks too, every task runs once, results in order."""

import os
import sys
import time

import numpy as np
import pandas as pd
import pytest

from conftest import no_workers_left
from hoistdyn.studies import sweeps
from hoistdyn.studies.workers import WorkerDied, interrupted, run_tasks

linux = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="forked workers: Linux only")
ways = [pytest.param(True, marks=linux, id="forked"), pytest.param(False, id="threads")]


def _slow_square(i: int) -> tuple[int, int, int]:
    time.sleep(0.02)  # (long enough that every lane takes some)
    return i * i, os.getpid(), i


@pytest.mark.parametrize("fork", ways)
def test_every_task_runs_once_and_the_results_come_in_order(fork):
    done: list[int] = []
    out = run_tasks(_slow_square, 12, 2, fork, done.append)
    assert [r[0] for r in out] == [i * i for i in range(12)]
    assert [r[2] for r in out] == list(range(12))
    assert sorted(done) == list(range(12))  # (reported in this process, each once)
    pids = {r[1] for r in out}
    assert os.getpid() in pids  # this process took tasks too
    assert len(pids) == (2 if fork else 1)  # (threads share the process)
    assert no_workers_left()


@pytest.mark.parametrize("fork", ways)
@pytest.mark.parametrize("count, workers", [(0, 2), (1, 2), (3, 1), (2, 8)])
def test_few_tasks_or_one_worker(fork, count, workers):
    assert [r[0] for r in run_tasks(_slow_square, count, workers, fork)] == [i * i for i in range(count)]
    assert no_workers_left()


def _fails_in_worker(i: int):
    if os.getpid() != _PARENT:
        raise ZeroDivisionError(f"task {i} failed")
    time.sleep(0.3)  # (this process waits, so that the worker takes a task)
    return i


_PARENT = os.getpid()


@linux
def test_a_workers_exception_is_raised_here_and_the_workers_are_ended():
    with pytest.raises(ZeroDivisionError, match="failed"):
        run_tasks(_fails_in_worker, 6, 2, True)
    assert no_workers_left()


def _dies_in_worker(i: int):
    if os.getpid() != _PARENT:
        os._exit(9)
    time.sleep(0.3)
    return i


@linux
def test_a_worker_that_dies_is_reported_not_waited_for():
    t = time.monotonic()
    with pytest.raises(WorkerDied, match="ended with exit code 9"):
        run_tasks(_dies_in_worker, 6, 2, True)
    assert time.monotonic() - t < 5  # (not the 6 tasks' 1.8 s in this process, nor a hang)


def _killed_in_worker(i: int):
    import signal

    if os.getpid() != _PARENT:
        os.kill(os.getpid(), signal.SIGKILL)  # (as the out-of-memory killer does)
    time.sleep(0.3)
    return i


@linux
def test_a_worker_killed_outright_is_reported_as_killed():
    with pytest.raises(WorkerDied, match="killed by signal 9"):
        run_tasks(_killed_in_worker, 6, 2, True)


def _unpicklable(i: int):
    return lambda: i


@linux
def test_a_result_that_cannot_be_sent_back_is_an_error_that_says_so():
    with pytest.raises(RuntimeError, match="could not be sent back"):
        run_tasks(lambda i: time.sleep(0.2) if os.getpid() == _PARENT else _unpicklable(i), 4, 2, True)
    assert no_workers_left()


_STARTED: list[int] = []


def _thread_fails(i: int):
    _STARTED.append(i)
    if i == 1:
        raise ValueError("task 1")
    time.sleep(0.05)
    return i


def test_a_threads_exception_is_raised_here_and_no_new_task_starts():
    _STARTED.clear()
    with pytest.raises(ValueError, match="task 1"):
        run_tasks(_thread_fails, 40, 2, False)
    time.sleep(0.3)  # (a thread left running would have taken several more by now)
    assert len(_STARTED) <= 4, _STARTED


_run_combinations = sweeps.run_combinations


def _tagged(*args):
    """run_combinations, its rows tagged with the process that ran them (at module level: the pool
    of the commit before sent it to its workers by name)."""
    df = _run_combinations(*args)
    df["pid"] = os.getpid()
    return df


@linux
def test_a_sweep_runs_chunks_in_this_process_and_on_a_forked_worker(monkeypatch):
    """The process that asks for a sweep takes chunks too (before, it waited while two forked workers
    ran them, the first starting 22-30 ms after the sweep); the rows are those of one process."""
    import hoistdyn as hd

    monkeypatch.setattr(sweeps, "run_combinations", _tagged)
    monkeypatch.setattr(sweeps, "CHUNK", 30)
    monkeypatch.setattr(sweeps, "POOL", "processes")
    vary = {"hoist.speed": [0.1, 0.3], "payload.centre": np.linspace(2.6, 5.4, 60)}
    monkeypatch.setattr(sweeps, "WORKERS", 2)
    two = sweeps.sweep(hd.paper_case(), vary)
    assert os.getpid() in set(two["pid"]) and two["pid"].nunique() == 2
    monkeypatch.setattr(sweeps, "WORKERS", 1)
    one = sweeps.sweep(hd.paper_case(), vary)
    assert set(one["pid"]) == {os.getpid()}
    pd.testing.assert_frame_equal(two.drop(columns="pid"), one.drop(columns="pid"), check_exact=True)


def _frozen_count(*args):
    """run_combinations, its rows tagged with how many objects the collector had frozen meanwhile."""
    import gc

    df = _run_combinations(*args)
    df["frozen"] = gc.get_freeze_count()
    return df


@pytest.mark.parametrize("workers", [1, 2])
def test_a_sweep_leaves_the_older_objects_out_of_the_collector_while_it_runs(monkeypatch, workers):
    """While a sweep's chunks run (here and in forked workers), the objects that existed before it
    are frozen out of the garbage collector's passes; after it, none is (gc.unfreeze), also after an
    error, and a sweep inside another leaves them frozen until the outer one ends."""
    import gc

    import hoistdyn as hd
    from hoistdyn.studies.workers import collector_frozen

    monkeypatch.setattr(sweeps, "run_combinations", _frozen_count)
    monkeypatch.setattr(sweeps, "CHUNK", 30)
    monkeypatch.setattr(sweeps, "WORKERS", workers)
    assert gc.get_freeze_count() == 0
    rows = sweeps.sweep(hd.paper_case(), {"payload.centre": np.linspace(2.6, 5.4, 60)})
    assert (rows["frozen"] > 1000).all()  # (the modules' objects, at least)
    assert gc.get_freeze_count() == 0
    with collector_frozen():
        sweeps.sweep(hd.paper_case(), {"payload.centre": [3.0]})
        assert gc.get_freeze_count() > 1000
    assert gc.get_freeze_count() == 0
    with pytest.raises(RuntimeError, match="a task's error"), collector_frozen():
        raise RuntimeError("a task's error")
    assert gc.get_freeze_count() == 0


def _ctrl_c_in_compiled_code() -> SystemError:
    """The exception a Ctrl-C inside a compiled call leaves (as a clean-clone CI run met it in a
    sweep's kernels.readouts): a SystemError, caused by Numba's callback's SystemError, caused by
    the KeyboardInterrupt."""
    try:
        try:
            try:
                raise KeyboardInterrupt
            except KeyboardInterrupt as ki:
                raise SystemError(
                    "<function _numba_unpickle> returned a result with an exception set"
                ) from ki
        except SystemError as inner:
            raise SystemError(
                "CPUDispatcher(<function _readouts>) returned a result with an exception set"
            ) from inner
    except SystemError as outer:
        return outer


def _interrupted_task(i: int):
    raise _ctrl_c_in_compiled_code()


@pytest.mark.parametrize("fork", ways)
def test_a_ctrl_c_inside_compiled_code_stops_the_tasks_as_a_ctrl_c(fork):
    with pytest.raises(KeyboardInterrupt) as caught:
        run_tasks(_interrupted_task, 4, 2, fork)
    assert isinstance(caught.value.__cause__, SystemError)  # (what happened is kept)
    assert no_workers_left()


def test_only_an_error_a_ctrl_c_caused_counts_as_an_interruption():
    assert interrupted(KeyboardInterrupt()) and interrupted(_ctrl_c_in_compiled_code())
    assert not interrupted(None) and not interrupted(SystemError("a kernel's own fault"))
    loop = ValueError("one")
    loop.__context__ = ValueError("two")
    loop.__context__.__context__ = loop  # (a cycle of contexts ends the walk)
    assert not interrupted(loop)
