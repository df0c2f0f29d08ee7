"""Whether the peak searches' settings could bring their compiled work within the 5,000x of issue 26.

Run:  python bench/search_settings.py          (a few minutes)

The searches are certain whatever their grids (the bounds prove what they skip); their settings only
set how many points they evaluate: the 1-D scan's and the girder field's time grids
(``search.PEAK_EPS``, ``search.FIELD_EPS``), the finest grid step (``expoly.GRID_PER_PERIOD``, also
the event search's), the field's x lines (``metrics.FIELD_LINES``), the Newton steps before a peak's
box and the level at which boxes are built for the rectangles still alive (``search.NEWTON_STEPS``,
``search.BOX_LEVEL``). Each is moved alone, on either side of its value, on the paper-on-ground
sweep of ``bench/lift_off_throughput.py`` (1,000 cases, 3 modes, 1 worker).

This machine's speed drifts by up to 1.5x within minutes, and the interpreter-bound ``solve_ivp``
and the compiled kernels do not drift alike, so everything is measured next to what it is compared
with, in each of ``-n`` rounds:

* the bound: ``solve_ivp`` on 4 cases of the grid (``kernel_share.ivp_time``'s, one run each), a
  profiled sweep with the defaults, ``solve_ivp`` again; the bound is ``bench/kernel_share.py``'s,
  the kernels alone on 2 cores that share them perfectly, against the mean of the two
  ``solve_ivp`` times (the median and the range over the rounds);
* each setting: a profiled sweep with the defaults, then one with the setting: the ratio of their
  kernels' own time (``kernel_share.profiled_sweep``; the median over the rounds), and the largest
  change of any summary value against the defaults' (relative to the column's largest; peak times
  apart, which move by up to ~1e-9 s with the grid: Newton's stopping point on a flat top).

A setting's bound is the defaults' divided by its ratio.
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import hoistdyn as hd  # noqa: E402
import hoistdyn.engine.expoly as expoly  # noqa: E402
import hoistdyn.engine.search as search  # noqa: E402
import hoistdyn.results.metrics as metrics  # noqa: E402
import hoistdyn.studies.sweeps as sw  # noqa: E402
from _timing import machine  # noqa: E402
from kernel_share import ivp_time, profiled_sweep  # noqa: E402
from lift_off_throughput import VARY  # noqa: E402

#: (module, name, values tried); the module's own value is the default
SETTINGS = [
    (search, "PEAK_EPS", (5e-3, 1e-2, 5e-2, 1e-1)),
    (search, "FIELD_EPS", (2.5e-3, 5e-3, 2e-2, 5e-2)),
    (expoly, "GRID_PER_PERIOD", (4, 6, 12)),
    (metrics, "FIELD_LINES", (9, 13, 25, 33)),
    (search, "NEWTON_STEPS", (2, 3, 6)),
    (search, "BOX_LEVEL", (2, 3, 6, 8)),
]
TARGET = 5000


def _values(df) -> np.ndarray:
    cols = [c for c in df.select_dtypes("number").columns if "time" not in c]
    return df[cols].to_numpy(float)


def _change(df, ref) -> float:
    """The largest change of a summary value against ``ref``, relative to its column's largest."""
    scale = np.maximum(np.where(np.isnan(ref), 0.0, np.abs(ref)).max(axis=0), 1e-300)
    return float(np.nanmax(np.abs(_values(df) - ref) / scale))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("-n", type=int, default=3, help="rounds (default 3)")
    rounds = ap.parse_args().n
    warnings.simplefilter("ignore", hd.AssumptionWarning)
    cases = len(VARY["hoist.speed"]) * len(VARY["hoist.acceleration"])
    print(machine(f"paper-on-ground, {cases} cases, 3 modes, 1 worker, {rounds} rounds"))
    case = hd.builtin_case("paper-on-ground")
    sw.WORKERS = 1
    sw.sweep(case, {"hoist.speed": [0.1]})  # the kernels and the girder modes loaded
    stages, df0 = profiled_sweep(case, by_module=True)
    ref = _values(df0)
    print("compiled work per case with the defaults, by module (one sweep):")
    for name, t in sorted(stages.items(), key=lambda kv: -kv[1]):
        print(f"  {name:<22} {1e6 * t / cases:6.0f} us")
    trials = [(f"{name} = {v:g} ({getattr(m, name):g})", m, name, v) for m, name, vs in SETTINGS for v in vs]
    ivp, base, bound = [], [], []
    kern = {label: [] for label, *_ in trials}
    ratio = {label: [] for label, *_ in trials}
    change = {}
    for r in range(rounds):
        before = ivp_time(case, runs=1)
        k = sum(profiled_sweep(case)[0].values())
        after = ivp_time(case, runs=1)
        ivp += [before, after]
        base.append(k)
        bound.append(0.5 * (before + after) / (k / 2 / cases))
        for label, module, name, value in trials if r % 2 == 0 else trials[::-1]:
            k0 = sum(profiled_sweep(case)[0].values())
            default = getattr(module, name)
            try:
                setattr(module, name, value)
                own, df = profiled_sweep(case)
                k = sum(own.values())
            finally:
                setattr(module, name, default)
            kern[label].append(k)
            ratio[label].append(k / k0)
            change[label] = max(change.get(label, 0.0), _change(df, ref))
    ivp, bound = np.array(ivp), np.array(bound)
    print(
        f"\nsolve_ivp DOP853 rtol 1e-8, same engine and read-outs: {1e3 * np.median(ivp):.1f} ms per case "
        f"({1e3 * ivp.min():.1f}-{1e3 * ivp.max():.1f}); {TARGET}x needs "
        f"{2e6 * np.median(ivp) / TARGET:.0f} us of each core per case"
    )
    print(
        f"the defaults' kernels: {1e6 * min(base) / cases:.0f} us per case (least); with every line of "
        f"Python gone, on 2 cores shared perfectly: {np.median(bound):.0f}x against solve_ivp "
        f"(rounds {bound.min():.0f}-{bound.max():.0f}x)"
    )
    print(
        f"\n{'setting (default)':<28} {'kernels (us/case)':>17} {'vs defaults':>12} "
        f"{'bound':>7} {'change':>8}"
    )
    best = 1.0
    for label, *_ in trials:
        q = float(np.median(ratio[label]))
        best = min(best, q)
        print(
            f"{label:<28} {1e6 * min(kern[label]) / cases:17.0f} {q:11.2f}x "
            f"{np.median(bound) / q:6.0f}x {change[label]:8.1e}"
        )
    print(
        f"\nthe best setting's kernels {best:.2f}x the defaults': at most {np.median(bound) / best:.0f}x "
        f"against solve_ivp (the median round; {bound.max() / best:.0f}x in the most favourable), "
        f"{TARGET}x asked"
    )


if __name__ == "__main__":
    main()
