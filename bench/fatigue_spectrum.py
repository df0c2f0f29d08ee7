"""A 100-lift fatigue spectrum (10 masses x 10 payload positions) on the paper-fatigue crane.

Run:  python bench/fatigue_spectrum.py          (about half a minute)

Side by side, on the same lifts: ``hoistdyn.fatigue`` (turning points of the closed form: samples at
1/24 of the shortest period, the brackets refined by Newton steps; the lifts counted on the cores'
threads), and the straightforward way, a rainflow count of the moment sampled every 0.5 ms (the
step ``hoistdyn run --out`` stores) from the same runs. The damages agree to the sampled count's
error (its samples cut the peaks); the issue asks for the spectrum in under 5 s here.
"""

from __future__ import annotations

import os
import platform
import sys
import warnings

import numpy as np
import rainflow

sys.path.insert(0, os.path.dirname(__file__))
import hoistdyn as hd  # noqa: E402
from _timing import best_of  # noqa: E402
from hoistdyn.engine.exact import ExactSolver  # noqa: E402
from hoistdyn.results.batch import solve_group  # noqa: E402
from hoistdyn.results.trajectory import Trajectory  # noqa: E402
from hoistdyn.studies.fatigue import lift_cases  # noqa: E402


def sampled_count(case: hd.Case, step: float = 5e-4) -> list[float]:
    """Σ n Δσ^m per lift at the first detail, from the moment sampled every ``step`` s."""
    d = case.fatigue.detail[0]
    cases = [c for c, _ in lift_cases(case)]
    run, modes = solve_group(cases, ExactSolver())
    out = []
    for j, c in enumerate(cases):
        tr = Trajectory(c, modes, run, j)
        t = np.arange(0.0, tr.end_time, step)
        s = tr.bending_moment([d.position], t)[:, 0] / d.section_modulus
        out.append(sum(n * r**d.slope for r, n in rainflow.count_cycles(np.r_[0.0, s, 0.0])))
    return out


def main():
    warnings.simplefilter("ignore")
    base = hd.builtin_case("paper-fatigue")
    spec = [
        {"mass": float(m), "share": 0.01, "centre": float(x)}
        for m in np.linspace(1.0e3, 1.0e4, 10)
        for x in np.linspace(2.5, 5.2, 10)
    ]
    case = base.replace(fatigue={"spectrum": spec})
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"numpy {np.__version__}; paper-fatigue, {len(spec)} lift types x {len(case.fatigue.detail)} details"
    )
    hd.fatigue(base)  # compile and warm the caches
    result, t_study = best_of(lambda: hd.fatigue(case), 3)
    sampled, t_sampled = best_of(lambda: sampled_count(case), 2)
    ours = [float(np.sum(lr.cycles[0][:, 2] * lr.cycles[0][:, 0] ** 3)) for lr in result.lifts]
    dev = np.abs(np.array(sampled) / np.array(ours) - 1)
    print(f"{'method':<44} {'time (s)':>9} {'lifts/s':>8}")
    print(f"{'hoistdyn.fatigue (turning points, 2 details)':<44} {t_study:9.2f} {len(spec) / t_study:8.0f}")
    print(f"{'rainflow of 0.5 ms samples (1 detail)':<44} {t_sampled:9.2f} {len(spec) / t_sampled:8.0f}")
    print(
        f"damage per lift at '{case.fatigue.detail[0].name}': the 0.5 ms count below the study's by "
        f"{100 * np.median(dev):.3g} % (median), {100 * dev.max():.3g} % (largest)"
    )
    print(f"lifts followed longer than analysis.duration: {sum(lr.followed > 3.0 for lr in result.lifts)}")


if __name__ == "__main__":
    main()
