"""A sweep's tasks run side by side: this process takes tasks too, and forked workers (Linux) or
threads take the others, each the next task not yet taken.

The process that asks does its share. A 1,000-case sweep on two cores used to run its two chunks
on a process pool's two forked workers while this process waited; the chunks started 22-30 ms
after the sweep (the pool's threads, two forks, the tasks sent), and the results came back
7-18 ms after the last chunk ended, together a tenth of a 0.3 s sweep. Now this process forks one
worker (3.5-6 ms here) and starts its own chunk 6-11 ms after the sweep (docs/speed.md, the seventh
stop of 2026-12-24).
"""

from __future__ import annotations

import contextlib
import gc
import os
import threading
import types
from collections.abc import Callable
from typing import Any

#: how often the waiting process wakes to report progress and to let Ctrl-C through [s]
POLL = 0.2


class WorkerDied(RuntimeError):
    """A forked worker ended without sending the results of the tasks it took."""


def interrupted(exc: BaseException | None) -> bool:
    """Whether ``exc`` is a Ctrl-C or was caused by one.

    Compiled code calls back into Python (Numba unpickles a kernel's constants so). A Ctrl-C that
    lands in such a callback leaves the compiled call as a SystemError, "returned a result with an
    exception set", whose cause is the KeyboardInterrupt: a clean-clone CI run met one in a
    sweep's `kernels.readouts`."""
    seen: set[int] = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


_frozen_depth = 0


@contextlib.contextmanager
def collector_frozen():
    """Leave the objects that exist now out of the garbage collector's passes while the tasks run
    (``gc.freeze``; ``gc.unfreeze`` after the outermost such block).

    A sweep creates many objects that live for a chunk (regime systems, solutions), so the collector
    runs its full pass over every object of the process during a long sweep: 130-150 ms once in a
    2,000-case paper sweep here, 4 % of it. Frozen, the old objects (modules, compiled kernels, the
    caller's data) are not scanned, and a forked worker's collections no longer write to the
    headers of the objects it shares with this process (each write a copy-on-write page fault); the
    Python documentation of ``gc.freeze`` names both. Nothing is lost: a cycle among the frozen
    objects is collected after the block, as before it."""
    global _frozen_depth
    if _frozen_depth == 0:
        gc.freeze()
    _frozen_depth += 1
    try:
        yield
    finally:
        _frozen_depth -= 1
        if _frozen_depth == 0:
            gc.unfreeze()


def _start_worker(parent: int) -> None:
    """A forked worker leaves Ctrl-C to the parent, which ends the workers at once, and ends with the
    parent should that be killed outright (else it would be left computing for nobody)."""
    import ctypes
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:  # Linux prctl(PR_SET_PDEATHSIG, SIGKILL): the kernel ends the worker when the parent dies
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)
    except (OSError, AttributeError):
        pass
    if os.getppid() != parent:  # the parent died before that took hold
        os._exit(1)


class _Counter:
    """The next task not yet taken, shared by every lane (a lock around an index)."""

    def __init__(self, count: int, value, lock):
        self.count, self._value, self._lock = count, value, lock

    def take(self) -> int | None:
        with self._lock:
            i = self._value.value
            if i >= self.count:
                return None
            self._value.value = i + 1
            return i


def _forked_lane(conn, task, counter: _Counter, parent: int) -> None:
    """A forked worker: takes tasks until none is left, sending (i, ok, result or exception) each."""
    _start_worker(parent)
    try:
        while (i := counter.take()) is not None:
            try:
                out = (i, True, task(i))
            except Exception as exc:  # noqa: BLE001 (passed on to the parent, which raises it)
                out = (i, False, exc)
            try:
                conn.send(out)
            except Exception as exc:  # noqa: BLE001 (a result or an error that does not pickle)
                conn.send((i, False, RuntimeError(f"task {i}: its result could not be sent back: {exc!r}")))
            if not out[1]:
                return
    finally:
        conn.close()


def run_tasks(
    task: Callable[[int], Any],
    count: int,
    workers: int,
    fork: bool,
    done: Callable[[int], None] | None = None,
) -> list:
    """``[task(0), ..., task(count - 1)]``, run on this process and ``workers - 1`` forked workers
    (``fork``; the platform must fork) or threads, each lane taking the next task not yet taken.

    ``done(i)`` is called in this process as each task's result comes in. A task that raises ends
    the run with its exception; a forked worker that dies ends it with :class:`WorkerDied`; either,
    or Ctrl-C, ends the forked workers at once (threads take no new task and are left to finish).
    """
    lanes = max(1, min(workers, count))
    results: dict[int, Any] = {}
    errors: list[BaseException] = []
    reported: set[int] = set()
    if fork:
        import multiprocessing

        ctx = multiprocessing.get_context("fork")
        counter = _Counter(count, ctx.RawValue("q", 0), ctx.Lock())
    else:  # (the threads' index is a plain attribute; a forked worker's is in shared memory)
        counter = _Counter(count, types.SimpleNamespace(value=0), threading.Lock())
    processes, readers = [], []
    stop = threading.Event()  # (threads: take no new task)

    def receive(conn) -> None:
        """This process's reader of one forked worker's results, until the worker ends."""
        try:
            while True:
                i, ok, value = conn.recv()
                if ok:
                    results[i] = value
                else:
                    errors.append(value)
        except (EOFError, OSError):
            pass
        finally:
            conn.close()

    def lane_thread() -> None:
        while not stop.is_set() and (i := counter.take()) is not None:
            try:
                results[i] = task(i)
            except BaseException as exc:  # noqa: BLE001 (raised in this process's main thread)
                errors.append(exc)
                stop.set()

    def report() -> None:
        if errors:
            raise errors[0]
        dead = [p.exitcode for p in processes if p.exitcode not in (None, 0)]
        if dead:
            how = f"was killed by signal {-dead[0]}" if dead[0] < 0 else f"ended with exit code {dead[0]}"
            raise WorkerDied(f"a forked worker {how} before its tasks were done")
        for i in sorted(set(results) - reported):
            reported.add(i)
            if done:
                done(i)

    try:
        for _ in range(1, lanes):
            if fork:
                recv_end, send_end = ctx.Pipe(duplex=False)
                p = ctx.Process(target=_forked_lane, args=(send_end, task, counter, os.getpid()), daemon=True)
                p.start()
                send_end.close()
                processes.append(p)
                readers.append(threading.Thread(target=receive, args=(recv_end,), daemon=True))
            else:
                readers.append(threading.Thread(target=lane_thread, daemon=True))
        for r in readers:
            r.start()
        while (i := counter.take()) is not None:  # this process's lane
            results[i] = task(i)
            report()
        for r in readers:
            while r.is_alive():
                r.join(POLL)
                report()
        report()
        if len(results) < count:  # (a worker that ended without an exit code to tell)
            raise WorkerDied(f"{count - len(results)} of {count} tasks were not done")
        return [results[i] for i in range(count)]
    except BaseException as exc:
        stop.set()
        if not isinstance(exc, KeyboardInterrupt) and interrupted(exc):
            raise KeyboardInterrupt from exc  # (a Ctrl-C inside a compiled call: see interrupted)
        raise
    finally:
        for p in processes:
            if p.exitcode is None:
                p.terminate()
