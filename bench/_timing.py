"""Timing for the benchmarks: the best of a few runs (this machine's speed drifts)."""

from __future__ import annotations

import time


def best_of(f, n: int = 3):
    """(the last result of ``f()``, the least wall time of ``n`` calls in s)."""
    out, best = None, float("inf")
    for _ in range(n):
        t = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t)
    return out, best
