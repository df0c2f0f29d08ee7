"""Sweep throughput with the lift-off physics: paper-on-ground, hoisting speed x acceleration.

Run:  python bench/lift_off_throughput.py          (a few minutes)

Side by side in one run: the 1,000-case grid (40 speeds 0.05-0.5 m/s x 25 accelerations 0.2-1 m/s^2)
through the batched engine in-process with 1 and 2 workers (forked processes on Linux), with 3 and
with 6 girder modes, and the same engine with every regime integrated by scipy's solve_ivp (DOP853,
events located by solve_ivp, rtol 1e-8) on 8 cases drawn from the grid, with that baseline's
accuracy against the closed form. Times are the best of 3 runs (the baseline: the mean over its cases).
"""

from __future__ import annotations

import os
import sys
import time
import warnings

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import hoistdyn as hd  # noqa: E402
import hoistdyn.studies.sweeps as sw  # noqa: E402
from _ivp import simulate_ivp  # noqa: E402
from _timing import best_of, machine  # noqa: E402

VARY = {"hoist.speed": np.linspace(0.05, 0.5, 40), "hoist.acceleration": np.linspace(0.2, 1.0, 25)}
KEYS = ["lift_off_time", "max_beam_deflection", "max_rope_force_sum", "phi1", "phi2"]


def main():
    warnings.simplefilter("ignore", hd.AssumptionWarning)
    cases = len(VARY["hoist.speed"]) * len(VARY["hoist.acceleration"])
    print(machine(f"paper-on-ground, {cases} cases (hoist.speed x hoist.acceleration)"))
    rows = []
    frames = {}
    for modes in (3, 6):
        case = hd.builtin_case("paper-on-ground").replace(analysis={"modes": modes})
        sw.sweep(case, {"hoist.speed": [0.1]})  # warm the girder-mode cache, as any second sweep would
        for threads in (1, 2):
            sw.WORKERS = threads
            df, t = best_of(lambda case=case: sw.sweep(case, VARY))
            assert df["error"].isna().all()
            rows.append((f"engine, closed form, {modes} modes, {threads} worker(s)", t, len(df)))
            frames[modes] = df
    print(f"{'method':<48} {'time (s)':>9} {'cases/s':>9} {'per case (ms)':>14}")
    for label, t, n in rows:
        print(f"{label:<48} {t:9.3f} {n / t:9.0f} {1e3 * t / n:14.3f}")
    df = frames[3]
    case = hd.builtin_case("paper-on-ground")
    picks = np.random.default_rng(1).choice(len(df), 8, replace=False)
    times, errs = [], []
    for i in picks:
        c = case.replace(
            hoist={"speed": float(df["hoist.speed"][i]), "acceleration": float(df["hoist.acceleration"][i])}
        )
        t = time.perf_counter()
        s = simulate_ivp(c, 1e-8).summary
        times.append(time.perf_counter() - t)
        errs.append(max(abs(s[k] / df[k][i] - 1) for k in KEYS))
    t_ivp = float(np.mean(times))
    fast = min(t / n for label, t, n in rows if " 3 modes" in label)
    print(
        f"solve_ivp DOP853 rtol 1e-8 on the same engine and read-outs: {1e3 * t_ivp:8.1f} ms per case "
        f"(largest summary error vs closed form {max(errs):.1e}); "
        f"closed form {t_ivp / fast:6.0f}x faster per case"
    )


if __name__ == "__main__":
    main()
