"""Sweep throughput with the lift-off physics: paper-on-ground, hoisting speed x acceleration.

Run:  python bench/lift_off_throughput.py          (a few minutes)

Side by side in one run: the 1,000-case grid (40 speeds 0.05-0.5 m/s x 25 accelerations 0.2-1 m/s^2)
through the batched engine in-process with 1 and 2 workers (forked processes on Linux), with 3 and
with 6 girder modes, and the same engine with every regime integrated by scipy's solve_ivp (DOP853,
events located by solve_ivp, rtol 1e-8) on 8 cases drawn from the grid, with that baseline's
accuracy against the closed form. Times are the best of 3 runs (the baseline: the mean over its cases).

The ratio against ``solve_ivp`` is taken in 3 rounds, each the 8 cases by ``solve_ivp``, the
fastest sweep (3 modes, 2 workers) once, and the 8 cases again: this machine's speed drifts by up to
1.5x within minutes, and the interpreter-bound baseline and the engine do not drift alike, so each
round's sweep is compared with the baseline timed on either side of it (the median and the range of
the rounds' ratios are printed).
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
    picked = [
        case.replace(
            hoist={"speed": float(df["hoist.speed"][i]), "acceleration": float(df["hoist.acceleration"][i])}
        )
        for i in picks
    ]
    errs = []
    for i, c in zip(picks, picked):
        s = simulate_ivp(c, 1e-8).summary
        errs.append(max(abs(s[k] / df[k][i] - 1) for k in KEYS))

    def ivp_per_case() -> float:
        t = time.perf_counter()
        for c in picked:
            simulate_ivp(c, 1e-8)
        return (time.perf_counter() - t) / len(picked)

    sw.WORKERS = 2
    fast_case = hd.builtin_case("paper-on-ground").replace(analysis={"modes": 3})
    ivp, ratios = [], []
    for _ in range(3):
        before = ivp_per_case()
        t0 = time.perf_counter()
        sw.sweep(fast_case, VARY)
        per_case = (time.perf_counter() - t0) / cases
        after = ivp_per_case()
        ivp += [before, after]
        ratios.append(0.5 * (before + after) / per_case)
    print(
        f"solve_ivp DOP853 rtol 1e-8 on the same engine and read-outs: {1e3 * np.median(ivp):8.1f} ms "
        f"per case (largest summary error vs closed form {max(errs):.1e}); closed form (3 modes, 2 workers) "
        f"{np.median(ratios):6.0f}x faster per case (rounds {min(ratios):.0f}-{max(ratios):.0f}x)"
    )


if __name__ == "__main__":
    main()
