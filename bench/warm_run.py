"""A warm ``hoistdyn run`` on the built-in case: the whole program, as a user starts it.

Run:  python bench/warm_run.py [--baseline DIR]      (about a minute)

Each run is a fresh interpreter with the kernels already compiled (the first run of each tree is a
warm-up and not counted). ``--baseline DIR``: a checkout of another commit (e.g. ``git worktree add
/tmp/base main``); its ``src`` is put first on PYTHONPATH and the two trees run alternately, so
the machine's drift falls on both alike. Reported: the least and the median wall time of N runs, and
the import alone (``python -c "import hoistdyn.cli"``).
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, os.path.dirname(__file__))
import _timing  # noqa: E402


def _time(src: Path, args: list[str]) -> float:
    env = {**os.environ, "PYTHONPATH": str(src)}
    t = time.perf_counter()
    subprocess.run([sys.executable, *args], env=env, check=True, capture_output=True)
    return time.perf_counter() - t


def main() -> None:
    opt, trees = _timing.trees(7, "runs")
    jobs = {
        "hoistdyn run": ["-m", "hoistdyn.cli", "run"],
        "import hoistdyn.cli": ["-c", "import hoistdyn.cli"],
    }
    times = {(t, j): [] for t in trees for j in jobs}
    for src in trees.values():  # warm-up: compile or load each tree's kernels once
        _time(src, jobs["hoistdyn run"])
    for _ in range(opt.n):
        for t, src in trees.items():
            for j, args in jobs.items():
                times[t, j].append(_time(src, args))
    print(f"{'tree':<12} {'job':<20} {'least (s)':>10} {'median (s)':>11}")
    for (t, j), v in times.items():
        print(f"{t:<12} {j:<20} {min(v):>10.3f} {statistics.median(v):>11.3f}")
    if opt.baseline:
        for j in jobs:
            r = statistics.median(times["baseline", j]) / statistics.median(times["this tree", j])
            print(f"{j}: this tree is {r:.2f}x the baseline's speed (medians)")


if __name__ == "__main__":
    main()
