"""Sweep throughput: the 2,000-case hoist.speed x payload.centre sweep on the paper case.

Run:  python bench/sweep_throughput.py      (about two minutes)

Side by side in one run: the batched closed form in-process (1 and 2 workers), on a 2-worker
Dask LocalCluster, and the per-case baseline of the same engine with every regime integrated by
scipy's solve_ivp (DOP853, events located by solve_ivp, the same read-outs) on 10 cases drawn from
the same grid, with the baseline's accuracy against the closed form.
"""

from __future__ import annotations

import os
import platform
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import hoistdyn as hd  # noqa: E402
import hoistdyn.studies.sweeps as sw  # noqa: E402
from _ivp import simulate_ivp  # noqa: E402
from _timing import best_of  # noqa: E402

VARY = {"hoist.speed": np.linspace(0.05, 0.5, 50), "payload.centre": np.linspace(3.0, 5.0, 40)}
KEYS = ["lift_off_time", "max_beam_deflection", "max_rope_force_sum", "phi1", "phi2"]


def main():
    case = hd.paper_case()
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"numpy {np.__version__}; {len(VARY['hoist.speed']) * len(VARY['payload.centre'])} cases"
    )
    sw.sweep(case, {"hoist.speed": [0.1]})  # warm the girder-mode cache, as any second sweep would find it
    rows = []
    for threads in (1, 2):
        sw.WORKERS = threads
        df, t = best_of(lambda: sw.sweep(case, VARY))
        rows.append((f"batched closed form, in-process, {threads} worker(s)", t, len(df)))
    from dask.distributed import Client, LocalCluster

    t0 = time.perf_counter()
    with (
        LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl,
        Client(cl) as client,
    ):
        start = time.perf_counter() - t0
        client.run(lambda: sw.sweep(hd.paper_case(), {"hoist.speed": [0.1]}))  # warm each worker's cache
        dist, t = best_of(lambda: sw.sweep(case, VARY, scheduler=client))
    rows.append(("batched closed form, Dask LocalCluster, 2 workers", t, len(dist)))
    same = dist.equals(df)
    rng = np.random.default_rng(1)
    picks = rng.choice(len(df), 10, replace=False)
    per_case = {}
    for rtol in (1e-8, 1e-11):
        times, errs = [], []
        for i in picks:
            v, x = df["hoist.speed"][i], df["payload.centre"][i]
            c = case.replace(
                hoist={"speed": float(v)}, payload={**case.payload.model_dump(), "centre": float(x)}
            )
            t = time.perf_counter()
            res = simulate_ivp(c, rtol)
            times.append(time.perf_counter() - t)
            s = res.summary
            errs.append(max(abs(s[k] / df[k][i] - 1) for k in KEYS))
        per_case[rtol] = (float(np.mean(times)), float(np.max(errs)))
    print(f"{'method':<52} {'time (s)':>9} {'cases/s':>9} {'per case (ms)':>14}")
    for label, t, n in rows:
        print(f"{label:<52} {t:9.3f} {n / t:9.0f} {1e3 * t / n:14.3f}")
    print(f"(LocalCluster start-up {start:.2f} s, not included; results identical to in-process: {same})")
    best = min(t / n for _, t, n in rows)
    for rtol, (t, e) in per_case.items():
        print(
            f"solve_ivp DOP853 rtol {rtol:g}, same engine and read-outs: {1e3 * t:8.1f} ms per case "
            f"(largest summary error vs closed form {e:.1e}); "
            f"closed-form sweep is {t / best:6.0f}x faster per case"
        )


if __name__ == "__main__":
    main()
