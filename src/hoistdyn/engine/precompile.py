"""Every compiled kernel compiled ahead, side by side on the machine's cores.

The first run after installing compiles the kernels (Numba keeps them in its on-disk cache for
every later run). Numba compiles one function at a time in one process; so the kernels that Python
calls (:data:`hoistdyn._compiled.KERNELS`, with their declared argument types) are handed out to
forked worker processes, the costliest first, each writing its kernels into the cache; the calling
process then loads them from there as it meets them. On two cores this about halves the compiling
(docs/speed.md).
"""

from __future__ import annotations

import multiprocessing
import os
import sys

from .. import _compiled
from .pools import end_pool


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


def compile_kernels(workers: int | None = None) -> None:
    """Compile (or load from Numba's cache) every kernel a run calls, on ``workers`` processes
    (default: one per core; forked, where the platform forks), so that no run compiles them later.

    The kernels go out the costliest first (their bytecode with their callees': the event search
    and the 1-D peak refinement are half of it), one at a time to whichever worker is free. Without
    a writeable cache, or should a worker be killed, the runs compile what is missing, as before.
    """
    registered = _registered()
    if not all(hasattr(d, "compile") for d, _ in registered):  # NUMBA_DISABLE_JIT: plain Python
        return
    order = sorted(range(len(registered)), key=lambda i: -_size(registered[i][0], set()))
    workers = min(workers or os.cpu_count() or 1, len(order))
    forks = sys.platform == "linux" and "fork" in multiprocessing.get_all_start_methods()
    if workers < 2 or not forks:
        for i in order:
            _compile(i)
        return
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool

    pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork"))
    try:  # (the workers take the kernels in this order as they come free)
        for _ in pool.map(_compile, order):
            pass
    except BrokenProcessPool:  # a worker killed (out of memory): the run compiles what is missing
        pass
    finally:  # the workers ended now: their own exit (Numba's teardown) took 0.5 s
        end_pool(pool)
