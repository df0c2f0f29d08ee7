"""A four-parameter calibration to a 3-s rope-force record at 1 kHz (paper-on-ground, damped).

Run:  python bench/calibration_fit.py          (about a minute)

Side by side, from the same start 30 % off in each of EI, both ropes' stiffness and the girder's
damping ratio, on the same noisy record (1 % Gaussian noise, seed 0): ``hoistdyn.calibrate`` (the
Jacobian's central differences one engine batch, the window grown from the start of the record),
and the hand-written way, ``scipy.optimize.least_squares`` with its own 2-point differences, one
``hoistdyn.simulate`` per evaluation, on the whole record at once. The issue asks for the fit in
under 10 s here.
"""

from __future__ import annotations

import os
import platform
import sys
import time
import warnings

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

sys.path.insert(0, os.path.dirname(__file__))
import hoistdyn as hd  # noqa: E402
from _timing import best_of  # noqa: E402
from hoistdyn.model.channels import parse_channel  # noqa: E402
from hoistdyn.results.channels import channel_values  # noqa: E402

PATHS = [
    "beam.second_moment",
    "carriage[0].rope.stiffness",
    "carriage[1].rope.stiffness",
    "beam.damping_ratio",
]
NAMES = ["rope_force_1", "rope_force_2"]


def crane(ei: float, k1: float, k2: float, zeta: float, package=hd) -> hd.Case:
    """The paper-on-ground crane with these values, damped ropes, 3 s (``package``: the hoistdyn
    to build it with, for bench/alternating.py's baseline)."""
    c = package.builtin_case("paper-on-ground")
    ropes = []
    for car, k in zip(c.carriage, (k1, k2)):
        d = car.model_dump(exclude_none=True)
        d["rope"] = dict(d["rope"], stiffness=k, damping=1.0e4)
        ropes.append(d)
    return c.replace(
        beam={"second_moment": ei, "damping_ratio": zeta}, carriage=ropes, analysis={"duration": 3.0}
    )


def channels(case: hd.Case, t: np.ndarray) -> np.ndarray:
    traj = hd.simulate(case).trajectory
    return channel_values(traj, [parse_channel(n, case) for n in NAMES], t)


def main() -> None:
    warnings.simplefilter("ignore")
    truth_values = np.array([9.0e-3, 2.5e6, 2.5e6, 0.03])
    truth = crane(*truth_values)
    t = np.arange(0.0, 3.0, 1e-3)
    clean = channels(truth, t)
    noise = 0.01 * np.ptp(clean, axis=0)
    values = clean + np.random.default_rng(0).normal(0.0, 1.0, clean.shape) * noise
    record = pd.DataFrame({"time": t, **{n: values[:, k] for k, n in enumerate(NAMES)}})
    start_values = truth_values * np.array([1.3, 1 / 1.3, 1 / 1.3, 1.3])
    start = crane(*start_values)
    hd.calibrate(start, record.iloc[:600], PATHS[:1])  # warm: the compiled kernels loaded

    result, t_hd = best_of(lambda: hd.calibrate(start, record, PATHS), 2)

    runs = 0

    def residual(u):
        nonlocal runs
        runs += 1
        return ((channels(crane(*(u * start_values)), t) - values) / noise).ravel()

    t0 = time.perf_counter()
    sol = least_squares(residual, np.ones(4), jac="2-point", bounds=(0, np.inf), method="trf")
    t_scipy = time.perf_counter() - t0
    scipy_values = sol.x * start_values

    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"numpy {np.__version__}; {len(t)} rows x {len(NAMES)} channels, 4 parameters 30 % off"
    )
    print(f"{'method':58s}{'time (s)':>10s}{'runs':>7s}   fitted / truth - 1 (EI, k1, k2, zeta)")
    err = result.values / truth_values - 1
    print(
        f"{'hoistdyn.calibrate (batched Jacobian, growing window)':58s}{t_hd:10.2f}{result.evaluations:7d}   "
        + ", ".join(f"{e:+.1e}" for e in err)
    )
    err = scipy_values / truth_values - 1
    print(
        f"{'least_squares, 2-point, one simulate per run':58s}{t_scipy:10.2f}{runs:7d}   "
        + ", ".join(f"{e:+.1e}" for e in err)
    )
    z = (result.values - truth_values) / result.std_errors
    print("hoistdyn: (fitted - truth) / standard error = " + ", ".join(f"{v:+.2f}" for v in z))
    print(f"speed-up: {t_scipy / t_hd:.1f}x")


if __name__ == "__main__":
    main()
