"""Whether the peak searches' settings could bring their compiled work within the 5,000x of issue 26.

Run:  python bench/search_settings.py          (a few minutes)

The searches are certain whatever their grids (the bounds prove what they skip); their settings only
set how many points they evaluate: the 1-D scan's and the girder field's time grids
(``search.PEAK_EPS``, ``search.FIELD_EPS``), the finest grid step (``expoly.GRID_PER_PERIOD``, also
the event search's), the field's x lines (``metrics.FIELD_LINES``), the Newton steps before a peak's
box and the level at which boxes are built for the rectangles still alive (``search.NEWTON_STEPS``,
``search.BOX_LEVEL``). Each is moved alone, on either side of its value, on the paper-on-ground
sweep of ``bench/lift_off_throughput.py`` (1,000 cases, 3 modes, 1 worker). For each setting: the
compiled kernels' time (the least of 3 profiled sweeps, ``kernel_share.least_kernel_times``), the
sweep's CPU time (the median of 3) and the largest change of any summary value (peak times apart,
which move by up to ~1e-9 s with the grid: Newton's stopping point on a flat top) against the
default. The bound printed for each is ``bench/kernel_share.py``'s: the kernels alone on 2 cores
that share them perfectly, against ``solve_ivp`` on the same physics.
"""

from __future__ import annotations

import os
import sys
import time
import warnings

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import hoistdyn as hd  # noqa: E402
import hoistdyn.engine.expoly as expoly  # noqa: E402
import hoistdyn.engine.search as search  # noqa: E402
import hoistdyn.results.metrics as metrics  # noqa: E402
import hoistdyn.studies.sweeps as sw  # noqa: E402
from _timing import machine  # noqa: E402
from kernel_share import ivp_time, least_kernel_times  # noqa: E402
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


def _measure(case, ref, by_module=False):
    """(kernel s (or per module), median sweep CPU s, largest change of a summary value against
    ``ref`` relative to its column's largest magnitude, the sweep's rows)."""
    kern = least_kernel_times(case, by_module=by_module)
    kern = kern if by_module else sum(kern.values())
    cpu = []
    for _ in range(3):
        t = time.process_time()
        df = sw.sweep(case, VARY)
        cpu.append(time.process_time() - t)
    if ref is None:
        return kern, float(np.median(cpu)), 0.0, df
    scale = np.maximum(np.nanmax(np.abs(ref), axis=0), 1e-300)
    return kern, float(np.median(cpu)), float(np.nanmax(np.abs(_values(df) - ref) / scale)), df


def main():
    warnings.simplefilter("ignore", hd.AssumptionWarning)
    cases = len(VARY["hoist.speed"]) * len(VARY["hoist.acceleration"])
    print(machine(f"paper-on-ground, {cases} cases, 3 modes, 1 worker"))
    case = hd.builtin_case("paper-on-ground")
    t_ivp = ivp_time(case)
    print(f"solve_ivp DOP853 rtol 1e-8, same engine and read-outs: {1e3 * t_ivp:.1f} ms per case")
    print(
        f"{TARGET}x needs {1e6 * t_ivp / TARGET:.0f} us per case on 2 cores: "
        f"{2e6 * t_ivp / TARGET:.0f} us of each core\n"
    )
    sw.WORKERS = 1
    sw.sweep(case, {"hoist.speed": [0.1]})  # the kernels and the girder modes loaded
    stages, cpu0, _, df0 = _measure(case, None, by_module=True)
    kern0 = sum(stages.values())
    ref = _values(df0)
    print("compiled work per case with the defaults, by module:")
    for name, t in sorted(stages.items(), key=lambda kv: -kv[1]):
        print(f"  {name:<22} {1e6 * t / cases:6.0f} us")
    print()

    def line(label, kern, cpu, change):
        bound = t_ivp / (kern / 2 / cases)
        print(
            f"{label:<26} kernels {1e6 * kern / cases:6.0f} us/case   sweep {1e6 * cpu / cases:6.0f} us/case"
            f"   bound {bound:6.0f}x   change {change:.1e}"
        )

    line("defaults", kern0, cpu0, 0.0)
    best = (kern0, "defaults")
    for module, name, values in SETTINGS:
        default = getattr(module, name)
        try:
            for v in values:
                setattr(module, name, v)
                kern, cpu, change, _ = _measure(case, ref)
                line(f"{name} = {v:g} ({default:g})", kern, cpu, change)
                best = min(best, (kern, f"{name} = {v:g}"))
        finally:
            setattr(module, name, default)
    kern, label = best
    print(
        f"\nleast kernel time: {label}, {1e6 * kern / cases:.0f} us per case: with every line of Python gone "
        f"and both cores shared perfectly, at most {t_ivp / (kern / 2 / cases):.0f}x against solve_ivp "
        f"({TARGET}x asked)"
    )


if __name__ == "__main__":
    main()
