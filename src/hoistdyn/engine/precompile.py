"""Every compiled kernel compiled ahead, side by side on the machine's cores.

The first run after installing compiles the kernels (Numba keeps them in its on-disk cache for
every later run). Numba compiles one function at a time in one process; so the kernels that Python
calls (:data:`hoistdyn._compiled.KERNELS`, with their declared argument types) are handed out to
this process and forked helpers, the costliest first, each writing its kernels into the cache;
this process then loads the helpers' from there as it meets them. On two cores this about halves
the compiling (docs/speed.md).
"""

from __future__ import annotations

import multiprocessing
import os
import sys

from .. import _compiled


def _registered() -> list:
    """The registered kernels, every module that defines one imported."""
    from ..model import beam  # noqa: F401 (each import registers its module's kernels)
    from . import kernels, peaks, rise, taylor  # noqa: F401

    return _compiled.KERNELS


def _size(dispatcher, seen: set) -> int:
    """Bytecode of a kernel and of the kernels it calls (each once): what compiling it costs, roughly."""
    function = dispatcher.py_func
    if function in seen:
        return 0
    seen.add(function)
    size = len(function.__code__.co_code)
    for name in function.__code__.co_names:
        callee = function.__globals__.get(name)
        if hasattr(callee, "py_func"):
            size += _size(callee, seen)
    return size


def _compile(i: int) -> None:
    dispatcher, types = _compiled.KERNELS[i]
    dispatcher.compile(types)


def can_fork() -> bool:
    """The platform forks processes that start with this one's memory (Linux; elsewhere a new
    process starts empty, so helpers or sweep workers there would gain nothing)."""
    return sys.platform == "linux" and "fork" in multiprocessing.get_all_start_methods()


def _loaded(i: int) -> bool:
    """Kernel i is compiled, or loaded from the cache, in this process already."""
    dispatcher, types = _compiled.KERNELS[i]
    return tuple(types) in dispatcher.overloads


def _take(queue: int, parent: int | None = None) -> None:
    """Compile kernels as they come out of ``queue`` (a pipe of one byte per kernel, read one at a
    time: a read that small is atomic, so the processes need no lock that a killed one could
    hold) until it is empty, or, in a helper, until its ``parent`` has gone (interrupted, killed:
    no one would load what it compiles)."""
    while (parent is None or os.getppid() == parent) and (index := os.read(queue, 1)):
        _compile(index[0])


def _helper(queue: int, parent: int) -> None:
    """A forked helper's work; it then ends at once (its own exit, Numba's teardown, took 0.5 s)."""
    try:
        _take(queue, parent)
    finally:
        os._exit(0)


def compile_kernels(workers: int | None = None) -> None:
    """Compile (or load from Numba's cache) every kernel a run calls, on ``workers`` processes
    (default: one per core): this one and ``workers - 1`` forked helpers (where the platform
    forks), so that no run compiles them later.

    The kernels go out the costliest first (their bytecode with their callees': the event search
    and the 1-D peak refinement are a third of it), one at a time to whichever process is free.
    This process keeps what it compiles; the helpers' kernels it loads from the cache when a run
    first calls them. Without a writeable cache, or should a helper be killed, the runs compile
    what is missing, as before. The kernels this process has already are left out: once all are
    here, a call returns at once (no helper forked).
    """
    registered = _registered()
    if not all(hasattr(d, "compile") for d, _ in registered):  # NUMBA_DISABLE_JIT: plain Python
        return
    order = sorted(
        (i for i in range(len(registered)) if not _loaded(i)), key=lambda i: -_size(registered[i][0], set())
    )
    if not order:
        return
    workers = min(workers or os.cpu_count() or 1, len(order))
    if workers < 2 or not can_fork():
        for i in order:
            _compile(i)
        return
    queue, feed = os.pipe()
    try:
        os.write(feed, bytes(order))  # (20 bytes: far below a pipe's buffer, so this never blocks)
    finally:
        os.close(feed)  # once read to the end, the queue reads empty: every process stops
    try:
        context = multiprocessing.get_context("fork")
        me = os.getpid()
        helpers = []
        for _ in range(workers - 1):
            helper = context.Process(target=_helper, args=(queue, me), daemon=True)
            try:
                helper.start()
            except (OSError, AssertionError):  # no fork (out of processes; inside a daemonic
                break  # process): this process compiles what the helpers would have
            helpers.append(helper)
        _take(queue)
        for helper in helpers:  # (each ends with its last kernel, or already has, if killed)
            helper.join()
    finally:
        os.close(queue)
