"""The paper case solved three ways, side by side: closed form, the paper's RK4, scipy's DOP853.

Run:  python bench/paper_solvers.py        (about a minute)

Times are the best of 5 runs of the solve alone (phases and lift-off, no peak search), and of
the whole `simulate(case).summary`; errors are against the closed form: the largest state error
over the lifting phase (relative to the state's range) and the largest relative error of the
summary's scalars (t1, D1, D2, D3, F, phi1, phi2).
"""

from __future__ import annotations

import os
import platform
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import hoistdyn as hd  # noqa: E402
from _ivp import simulate_ivp  # noqa: E402

KEYS = ["lift_off_time", "max_beam_deflection", "max_rope_force_sum", "phi1", "phi2"]


def best(f, n=5):
    out, times = None, []
    for _ in range(n):
        t = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t)
    return out, min(times)


def errors(res, ref):
    t = np.linspace(ref.lift_off_time, ref.trajectory.end_time - 1e-9, 4000)
    z, _ = ref.trajectory.generalized(t)
    zr, _ = res.trajectory.generalized(t)
    state = float(np.max(np.abs(zr - z).max(axis=0) / np.ptp(z, axis=0)))
    s, r = res.summary, ref.summary
    summ = max(abs(s[k] / r[k] - 1) for k in KEYS)
    summ = max(
        summ,
        max(abs(a / b - 1) for a, b in zip(s["max_carriage_displacement"], r["max_carriage_displacement"])),
    )
    return state, summ


def main():
    case = hd.paper_case()
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}, numpy {np.__version__}"
    )
    ref, t_exact = best(lambda: hd.simulate(case))
    _, t_exact_all = best(lambda: hd.simulate(case).summary, 3)
    rows = [("exact (closed form)", t_exact, t_exact_all, 0.0, 0.0)]
    for label, run in (
        ("rk4, dt = 5e-4 s (paper)", lambda: hd.simulate(case, solver=hd.RK4(5e-4))),
        ("rk4, dt = 1e-4 s", lambda: hd.simulate(case, solver=hd.RK4(1e-4))),
        ("solve_ivp DOP853, rtol 1e-8", lambda: simulate_ivp(case, 1e-8)),
        ("solve_ivp DOP853, rtol 1e-11", lambda: simulate_ivp(case, 1e-11)),
    ):
        res, t_solve = best(run)
        _, t_all = best(lambda run=run: run().summary, 3)
        rows.append((label, t_solve, t_all, *errors(res, ref)))
    print(
        f"{'method':<30} {'solve (s)':>10} {'ratio':>7} {'+summary (s)':>13} {'state error':>12} "
        f"{'summary error':>14}"
    )
    for label, ts, ta, es, em in rows:
        print(f"{label:<30} {ts:10.4f} {ts / t_exact:7.1f} {ta:13.3f} {es:12.2e} {em:14.2e}")


if __name__ == "__main__":
    main()
