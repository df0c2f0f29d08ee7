"""A user's script of sweeps: no warm-up, the defaults (every core), side by side with another commit.

Run:  python bench/script_sweeps.py [--baseline DIR] [-n 3]      (about a minute)

Each tree runs in ``n`` fresh interpreters (its ``src`` first on PYTHONPATH), alternately, so the
machine's drift falls on both alike. Each interpreter imports hoistdyn and runs the paper-on-ground
sweep (1,000 cases, 3 modes) three times, as a script that sweeps in a loop would, with no sweep or
run before them; the kernels are in Numba's cache (a warm-up interpreter per tree loads them first).
Reported: the first sweep (it loads the kernels) and the best of the second and third, in cases/s,
the best over the interpreters. ``bench/sweep_targets.py`` times warm sweeps instead: a sweep of two
cases runs in the process before its timed ones.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, os.path.dirname(__file__))
import _timing  # noqa: E402

_CHILD = """
import json, time, warnings
import numpy as np
import hoistdyn as hd
warnings.simplefilter("ignore")
case = hd.builtin_case("paper-on-ground").replace(analysis={"modes": 3})
vary = {"hoist.speed": np.linspace(0.05, 0.5, 40), "hoist.acceleration": np.linspace(0.2, 1.0, 25)}
times = []
for _ in range(3):
    t = time.perf_counter()
    df = hd.sweep(case, vary)
    times.append(time.perf_counter() - t)
assert df["error"].isna().all()
print(json.dumps({"cases": len(df), "times": times}))
"""


def _run(src: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": str(src)}
    out = subprocess.run(
        [sys.executable, "-c", _CHILD], env=env, check=True, capture_output=True, text=True
    ).stdout
    return json.loads(out.splitlines()[-1])


def main() -> None:
    opt, trees = _timing.trees(3, "interpreters")
    print(_timing.machine("paper-on-ground, 1,000 cases x 3 sweeps per fresh interpreter, defaults"))
    for src in trees.values():  # the kernels into each tree's cache
        _run(src)
    first = {t: [] for t in trees}
    later = {t: [] for t in trees}
    for _ in range(opt.n):
        for t, src in trees.items():
            got = _run(src)
            first[t].append(got["cases"] / got["times"][0])
            later[t].append(got["cases"] / min(got["times"][1:]))
    print(f"{'tree':<12} {'first sweep (cases/s)':>22} {'later sweeps (cases/s)':>23}")
    for t in trees:
        print(f"{t:<12} {max(first[t]):>22.0f} {max(later[t]):>23.0f}")
    if opt.baseline:
        a, b = trees
        print(f"ratio        {max(first[b]) / max(first[a]):>21.2f}x {max(later[b]) / max(later[a]):>22.2f}x")


if __name__ == "__main__":
    main()
