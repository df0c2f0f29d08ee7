"""How much of a sweep is compiled work, and the most a sweep could gain by losing all its Python.

Run:  python bench/kernel_share.py          (about a minute)

paper-on-ground over hoisting speed x acceleration, 1,000 cases, 3 and 6 girder modes (the sweeps
of ``bench/lift_off_throughput.py``). Each sweep is timed in this process with 1 and with 2 workers
(best of 3), then run three times on 1 worker under cProfile, which gives each compiled kernel's own
time (a Numba dispatcher's call is one profiled call: its time is the machine code's, not Python's);
the least of the three is kept.

The bound printed is optimistic: a sweep whose every line of Python and NumPy were gone would still
run the compiled kernels' work, at best as fast as now, on 2 workers that share it perfectly (2x;
today's speed-up is printed beside it). Its cases/s, and its ratio against ``solve_ivp`` (the same
engine and read-outs, DOP853 rtol 1e-8; the mean over 4 cases drawn from the grid of the best of 2
runs each), are what a compiled regime loop alone could reach. Beyond them the searches themselves
must do less work.
"""

from __future__ import annotations

import cProfile
import importlib
import os
import pstats
import sys
import warnings

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from numba.core.registry import CPUDispatcher  # noqa: E402

import hoistdyn as hd  # noqa: E402
import hoistdyn.studies.sweeps as sw  # noqa: E402
from _ivp import simulate_ivp  # noqa: E402
from _timing import best_of, machine  # noqa: E402
from lift_off_throughput import VARY  # noqa: E402


def kernel_times(stats: pstats.Stats, by_module: bool = False) -> dict[str, float]:
    """Own time [s] of each compiled kernel in a profile (the functions that are Numba dispatchers),
    or of each module's kernels together (``by_module``: keys as ``engine.rise``)."""
    out: dict[str, float] = {}
    for (path, _, name), (_, _, own, _, _) in stats.stats.items():
        if "/hoistdyn/" not in path or not path.endswith(".py"):
            continue
        module = "hoistdyn." + path.split("/hoistdyn/")[-1][:-3].replace("/", ".")
        if isinstance(getattr(importlib.import_module(module), name, None), CPUDispatcher):
            key = module.removeprefix("hoistdyn.") if by_module else name
            out[key] = out.get(key, 0.0) + own
    return out


def ivp_time(base: hd.Case, runs: int = 2) -> float:
    """solve_ivp's time per case [s] on the grid's physics: the mean over 4 cases drawn from the grid,
    each the best of ``runs`` runs."""
    grid = len(VARY["hoist.speed"]) * len(VARY["hoist.acceleration"])
    picks = np.random.default_rng(1).choice(grid, 4, replace=False)
    ivp = []
    for i in picks:
        c = base.replace(
            hoist={
                "speed": float(np.repeat(VARY["hoist.speed"], 25)[i]),
                "acceleration": float(np.tile(VARY["hoist.acceleration"], 40)[i]),
            }
        )
        ivp.append(best_of(lambda c=c: simulate_ivp(c, 1e-8), runs)[1])
    return float(np.mean(ivp))


def profiled_sweep(case: hd.Case, by_module: bool = False):
    """(each compiled kernel's own time [s] in one profiled 1-worker sweep of the grid, or each
    module's (:func:`kernel_times`); the sweep's rows)."""
    workers, sw.WORKERS = sw.WORKERS, 1
    try:
        prof = cProfile.Profile()
        prof.enable()
        df = sw.sweep(case, VARY)
        prof.disable()
    finally:
        sw.WORKERS = workers
    return kernel_times(pstats.Stats(prof), by_module), df


def least_kernel_times(case: hd.Case, rounds: int = 3) -> dict[str, float]:
    """Each compiled kernel's own time [s] in a 1-worker sweep of the grid, from the profiled sweep of
    ``rounds`` whose kernels took least in all (the machine drifts)."""
    own: dict[str, float] = {}
    for _ in range(rounds):
        run, _ = profiled_sweep(case)
        if not own or sum(run.values()) < sum(own.values()):
            own = run
    return own


def main():
    warnings.simplefilter("ignore", hd.AssumptionWarning)
    cases = len(VARY["hoist.speed"]) * len(VARY["hoist.acceleration"])
    print(machine(f"paper-on-ground, {cases} cases (hoist.speed x hoist.acceleration)"))
    base = hd.builtin_case("paper-on-ground")
    t_ivp = ivp_time(base)
    print(f"solve_ivp DOP853 rtol 1e-8, same engine and read-outs: {1e3 * t_ivp:.1f} ms per case")
    for modes in (3, 6):
        case = base.replace(analysis={"modes": modes})
        sw.sweep(case, {"hoist.speed": [0.1]})  # the kernels and the girder modes loaded
        times = {}
        for workers in (1, 2):
            sw.WORKERS = workers
            _, times[workers] = best_of(lambda case=case: sw.sweep(case, VARY))
        own = least_kernel_times(case)
        kern = sum(own.values())
        gain = times[1] / times[2]
        floor = kern / 2  # s per sweep with only the kernels left, both cores fully used
        print(
            f"\n{modes} modes: 1 worker {times[1]:.3f} s ({cases / times[1]:.0f} cases/s), "
            f"2 workers {times[2]:.3f} s ({cases / times[2]:.0f} cases/s, {gain:.2f}x)"
        )
        print(
            f"  compiled kernels: {kern:.3f} s of the 1-worker sweep ({100 * kern / times[1]:.0f} %); "
            "the largest:"
        )
        for name, t in sorted(own.items(), key=lambda kv: -kv[1])[:8]:
            print(f"    {name:<20} {1e3 * t:7.1f} ms")
        print(
            f"  with every line of Python gone: at most {cases / floor:.0f} cases/s on 2 workers, "
            f"{t_ivp / (floor / cases):.0f}x against solve_ivp (today {t_ivp / (times[2] / cases):.0f}x)"
        )


if __name__ == "__main__":
    main()
