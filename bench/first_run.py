"""The first ``hoistdyn run`` after installing: the kernels compiled into an empty Numba cache.

Run:  python bench/first_run.py [--baseline DIR] [-n 3]      (about a minute per run and tree)

Each run is a fresh interpreter with ``NUMBA_CACHE_DIR`` set to a new empty directory, so every
kernel is compiled as on a fresh install; ``--baseline DIR``: a checkout of another commit (e.g.
``git worktree add /tmp/base main``), its ``src`` first on PYTHONPATH, the two trees alternately
so that the machine's drift falls on both alike. Reported: the least and the median wall time of
the whole first run, and of a warm run after it (the cache then full); and the compiling alone,
the first run less the warm run.
"""

from __future__ import annotations

import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, os.path.dirname(__file__))
import _timing  # noqa: E402


def _time(src: Path, cache: str) -> float:
    env = {**os.environ, "PYTHONPATH": str(src), "NUMBA_CACHE_DIR": cache}
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "hoistdyn.cli", "run"], env=env, check=True, capture_output=True)
    return time.perf_counter() - t


def main() -> None:
    opt, trees = _timing.trees(3, "first runs")
    times = {(t, j): [] for t in trees for j in ("first run", "warm run")}
    for _ in range(opt.n):
        for t, src in trees.items():
            cache = tempfile.mkdtemp(prefix="numba-cache-")
            try:
                times[t, "first run"].append(_time(src, cache))
                times[t, "warm run"].append(_time(src, cache))
            finally:
                shutil.rmtree(cache, ignore_errors=True)
    print(f"{os.cpu_count()} cores; {opt.n} runs each, each into an empty Numba cache")
    print(f"{'tree':<12} {'job':<12} {'least (s)':>10} {'median (s)':>11}")
    for (t, j), v in times.items():
        print(f"{t:<12} {j:<12} {min(v):>10.3f} {statistics.median(v):>11.3f}")
    if opt.baseline:
        for j in ("first run", "warm run"):
            r = statistics.median(times["baseline", j]) / statistics.median(times["this tree", j])
            print(f"{j}: this tree is {r:.2f}x the baseline's speed (medians)")
        # the compiling alone: the first run less the warm run's own work (imports, the run)
        base, this = (
            statistics.median(times[t, "first run"]) - statistics.median(times[t, "warm run"])
            for t in ("baseline", "this tree")
        )
        print(f"compiling (first run less warm run): {base:.2f} -> {this:.2f} s, {base / this:.2f}x faster")


if __name__ == "__main__":
    main()
