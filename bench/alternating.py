"""Side by side with another commit in one process, call by call: the CPU time of single runs, a
tie's settling, a calibration fit and one-worker sweeps.

Run:  python bench/alternating.py --baseline DIR [-n ROUNDS] [JOB ...]      (about 15 minutes)

This machine's speed drifts by up to 2.7x, within minutes: two interpreters run one after the other
can meet different speeds, and so can two rounds of fresh interpreters. Here the baseline's package
(``DIR/src/hoistdyn``, e.g. ``git worktree add /tmp/base main``) is copied under the name
``hoistdyn_baseline`` and imported beside this tree's ``hoistdyn`` (the package imports itself only
relatively, so the copy is a whole second package, with its own compiled kernels). Each job is then
called alternately on the two packages, the order swapped every round, and timed by the process's
CPU time (``time.process_time``: the job's own work, one worker). Reported: the median of each
package's times and the median over the rounds of the per-round ratio baseline / this tree (above
1: this tree is faster), with its range. JOB: any of the names below (all by default).
"""

from __future__ import annotations

import argparse
import importlib
import os
import shutil
import statistics
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import _timing  # noqa: E402


def _run(name):
    def job(hd):
        case = hd.builtin_case(name)
        return lambda: hd.simulate(case)

    return job


def _settle(hd):
    """The first settle of a paper-on-ground run (t = 0: four tied elements, 16 candidates)."""
    loop = importlib.import_module(hd.__name__ + ".engine.loop")
    batch = importlib.import_module(hd.__name__ + ".results.batch")
    seen = {}
    settle = loop._settle

    def keep(model, rows, reg, z, zd, D, lifted, tied, at_root=None):
        state = (reg.copy(), z.copy(), zd.copy(), D.copy(), lifted.copy(), tied.copy())
        seen.setdefault("args", (model, rows, *state))
        return settle(model, rows, reg, z, zd, D, lifted, tied, at_root)

    loop._settle = keep
    try:
        batch.summaries([hd.builtin_case("paper-on-ground")])
    finally:
        loop._settle = settle
    args = seen["args"]
    return lambda: [settle(*args) for _ in range(10)]


def _calibration(hd):
    """bench/calibration_fit.py's fit: EI, both ropes' stiffness and the damping ratio, 30 % off."""
    import pandas as pd

    from calibration_fit import NAMES, PATHS, channels, crane

    truth = np.array([9.0e-3, 2.5e6, 2.5e6, 0.03])
    t = np.arange(0.0, 3.0, 1e-3)
    clean = channels(crane(*truth), t)  # (the record: this tree's, the same data for both)
    noise = 0.01 * np.ptp(clean, axis=0)
    values = clean + np.random.default_rng(0).normal(0.0, 1.0, clean.shape) * noise
    record = pd.DataFrame({"time": t, **{n: values[:, k] for k, n in enumerate(NAMES)}})
    start = crane(*(truth * np.array([1.3, 1 / 1.3, 1 / 1.3, 1.3])), package=hd)
    return lambda: hd.calibrate(start, record, PATHS)


def _sweep(name, changes, grid):
    def job(hd):
        sweeps = importlib.import_module(hd.__name__ + ".studies.sweeps")
        sweeps.WORKERS = 1
        case = hd.builtin_case(name).replace(analysis=changes)
        vary = {p: list(np.linspace(*g)) for p, g in grid.items()}
        return lambda: sweeps.sweep(case, vary)

    return job


_POG = {"hoist.speed": (0.05, 0.5, 40), "hoist.acceleration": (0.2, 1.0, 25)}

#: name -> (job(package) -> the call to time, calls per round)
JOBS = {
    "run paper-on-ground": (_run("paper-on-ground"), 5),
    "run paper": (_run("paper"), 5),
    "run paper-fatigue": (_run("paper-fatigue"), 5),
    "settle at t = 0, paper-on-ground (x10)": (_settle, 3),
    "calibration fit (bench/calibration_fit.py)": (_calibration, 1),
    "sweep paper-on-ground, 3 modes (1,000)": (_sweep("paper-on-ground", {"modes": 3}, _POG), 1),
    "sweep paper-on-ground, 6 modes (1,000)": (_sweep("paper-on-ground", {"modes": 6}, _POG), 1),
    "sweep paper, centre 2.6-5.4 (2,000)": (
        _sweep("paper", {}, {"hoist.speed": (0.05, 0.5, 50), "payload.centre": (2.6, 5.4, 40)}),
        1,
    ),
    "sweep chattering, centre 3-5 (2,000)": (
        _sweep("paper", {}, {"hoist.speed": (0.05, 0.5, 50), "payload.centre": (3.0, 5.0, 40)}),
        1,
    ),
}


def _baseline_package(tree: Path):
    """The baseline's ``hoistdyn`` imported as ``hoistdyn_baseline`` (a copy in a temporary folder)."""
    where = Path(tempfile.mkdtemp(prefix="hoistdyn-baseline-"))
    shutil.copytree(
        tree / "src" / "hoistdyn", where / "hoistdyn_baseline", ignore=shutil.ignore_patterns("__pycache__")
    )
    sys.path.insert(0, str(where))
    return importlib.import_module("hoistdyn_baseline")


def _commit(tree: Path) -> str:
    """The checkout's commit (short), or its path where it is none."""
    import subprocess

    out = subprocess.run(
        ["git", "-C", str(tree), "rev-parse", "--short", "HEAD"], capture_output=True, text=True
    )
    return out.stdout.strip() if out.returncode == 0 else str(tree)


def _cpu(call) -> float:
    t = time.process_time()
    call()
    return time.process_time() - t


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--baseline", type=Path, required=True, help="a checkout of the commit to compare with")
    ap.add_argument("-n", type=int, default=10, help="rounds (default 10)")
    ap.add_argument("jobs", nargs="*", help="the jobs to run (default: all)")
    opt = ap.parse_args()
    if not (opt.baseline / "src" / "hoistdyn").is_dir():
        ap.error(f"--baseline {opt.baseline}: no src/hoistdyn there (a checkout of hoistdyn is wanted)")
    unknown = [j for j in opt.jobs if j not in JOBS]
    if unknown:
        ap.error(f"no job {unknown[0]!r}; the jobs are: " + "; ".join(JOBS))
    warnings.simplefilter("ignore")
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
    packages = {
        "baseline": _baseline_package(opt.baseline.resolve()),
        "this tree": importlib.import_module("hoistdyn"),
    }
    print(_timing.machine(f"{opt.n} rounds in one process, the two packages alternately, CPU time per call"))
    print(f"baseline: {_commit(opt.baseline)}; this tree: {_commit(Path(__file__).resolve().parents[1])}")
    print(f"{'job':44} {'baseline (s)':>13} {'this tree (s)':>14} {'ratio (median, range)':>24}")
    for job in opt.jobs or JOBS:
        make, calls = JOBS[job]
        run = {tag: make(hd) for tag, hd in packages.items()}
        for call in run.values():  # warm: kernels compiled or loaded, girder modes computed
            call()
        times = {tag: [] for tag in run}
        for r in range(opt.n):
            for tag in list(run) if r % 2 == 0 else list(run)[::-1]:
                times[tag].append(min(_cpu(run[tag]) for _ in range(calls)))
        ratios = [a / b for a, b in zip(times["baseline"], times["this tree"])]
        base, this = statistics.median(times["baseline"]), statistics.median(times["this tree"])
        print(
            f"{job:44} {base:13.4g} {this:14.4g}    {statistics.median(ratios):5.2f}x "
            f"({min(ratios):.2f}-{max(ratios):.2f})",
            flush=True,
        )


if __name__ == "__main__":
    main()
