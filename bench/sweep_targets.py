"""The sweeps of issue 26, side by side with another commit: cases/s in-process with the defaults.

Run:  python bench/sweep_targets.py [--baseline DIR] [-n 3]      (a few minutes)

Each sweep runs in a fresh interpreter per tree (its ``src`` first on PYTHONPATH), with the
defaults a user gets (every core), after a warm-up sweep that loads the kernels and the girder
modes; reported is the best of ``n`` timed sweeps. With ``--baseline DIR`` (a checkout of another
commit, e.g. ``git worktree add /tmp/base main``) the two trees run alternately, sweep by sweep, so
the machine's drift falls on both alike, and the first rows of each table are compared: the two must
agree (the change may only move where the work runs).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, os.path.dirname(__file__))
import _timing  # noqa: E402

#: name -> (built-in case, its analysis changes, the grid: path -> (start, stop, count))
SWEEPS = {
    "paper, speed x centre 2.6-5.4 (2,000)": (
        "paper",
        {},
        {"hoist.speed": (0.05, 0.5, 50), "payload.centre": (2.6, 5.4, 40)},
    ),
    "paper-on-ground, 3 modes (1,000)": (
        "paper-on-ground",
        {"modes": 3},
        {"hoist.speed": (0.05, 0.5, 40), "hoist.acceleration": (0.2, 1.0, 25)},
    ),
    "paper-on-ground, 6 modes (1,000)": (
        "paper-on-ground",
        {"modes": 6},
        {"hoist.speed": (0.05, 0.5, 40), "hoist.acceleration": (0.2, 1.0, 25)},
    ),
    "chattering: paper, centre 3-5 (2,000)": (
        "paper",
        {},
        {"hoist.speed": (0.05, 0.5, 50), "payload.centre": (3.0, 5.0, 40)},
    ),
}

_CHILD = """
import json, sys, time, warnings
import numpy as np
import hoistdyn as hd
from hoistdyn.studies.sweeps import sweep
name, analysis, grid, n = json.loads(sys.argv[1])
warnings.simplefilter("ignore")
case = hd.builtin_case(name)
if analysis:
    case = case.replace(analysis=analysis)
vary = {p: np.linspace(*g) for p, g in grid.items()}
sweep(case, {"hoist.speed": [0.1, 0.2]})  # the kernels and the girder modes, as a second sweep finds them
best = float("inf")
for _ in range(n):
    t = time.perf_counter()
    df = sweep(case, vary)
    best = min(best, time.perf_counter() - t)
cols = ["lift_off_time", "max_beam_deflection", "max_rope_force_sum", "phi2"]
print(json.dumps({"cases": len(df), "seconds": best, "errors": int(df["error"].notna().sum()),
                  "rows": df[cols].to_numpy().tolist()}))
"""


def _run(src: Path, spec, n: int) -> dict:
    env = {**os.environ, "PYTHONPATH": str(src)}
    out = subprocess.run(
        [sys.executable, "-c", _CHILD, json.dumps([*spec, n])],
        env=env,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    return json.loads(out.splitlines()[-1])


def main() -> None:
    opt, trees = _timing.trees(3, "timed sweeps")
    print(f"{os.cpu_count()} cores; best of {opt.n} sweeps each, in-process with the defaults")
    print(f"{'sweep':<40} " + " ".join(f"{t + ' (cases/s)':>22}" for t in trees) + "   ratio   rows agree to")
    for label, spec in SWEEPS.items():
        got = {t: _run(src, spec, opt.n) for t, src in trees.items()}
        rates = [g["cases"] / g["seconds"] for g in got.values()]
        line = f"{label:<40} " + " ".join(f"{r:>22.0f}" for r in rates)
        if opt.baseline:
            import numpy as np

            a, b = (np.asarray(g["rows"], float) for g in got.values())
            agree = float(np.nanmax(np.abs(a - b) / np.maximum(np.abs(a), 1e-300)))
            line += f"   {rates[1] / rates[0]:5.2f}x   {agree:.1e}"
        print(line, flush=True)


if __name__ == "__main__":
    main()
