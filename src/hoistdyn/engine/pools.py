"""A pool of worker processes ended at once (the sweeps' workers)."""

from __future__ import annotations


def end_pool(pool) -> None:
    """Drop the tasks not started and end the running workers now, instead of waiting for each to
    finish its task (seconds) or to exit by itself (Numba's teardown, 0.5 s). A thread pool only
    drops its tasks. (Python 3.14's ProcessPoolExecutor has terminate_workers.)"""
    workers = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in workers:
        process.terminate()
