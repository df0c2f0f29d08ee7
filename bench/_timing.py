"""Timing for the benchmarks: the best of a few runs (this machine's speed drifts)."""

from __future__ import annotations

import time


def machine(detail: str) -> str:
    """The first line of a benchmark's output: this machine, Python, NumPy, and what is measured."""
    import os
    import platform

    import numpy as np

    return (
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"numpy {np.__version__}; {detail}"
    )


def best_of(f, n: int = 3):
    """(the last result of ``f()``, the least wall time of ``n`` calls in s)."""
    out, best = None, float("inf")
    for _ in range(n):
        t = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t)
    return out, best


def trees(n: int, what: str):
    """The command line of a benchmark side by side with another commit: (options, tree -> its src).

    ``--baseline DIR``: a checkout of the commit to compare with (``git worktree add /tmp/base
    main``), listed first; ``-n``: ``what`` per tree (default ``n``)."""
    import argparse
    from pathlib import Path

    ap = argparse.ArgumentParser()
    ap.add_argument("--baseline", type=Path, help="a checkout of the commit to compare with")
    ap.add_argument("-n", type=int, default=n, help=f"{what} per tree (default {n})")
    opt = ap.parse_args()
    here = {"this tree": Path(__file__).resolve().parents[1] / "src"}
    if opt.baseline:
        return opt, {"baseline": opt.baseline.resolve() / "src", **here}
    return opt, here
