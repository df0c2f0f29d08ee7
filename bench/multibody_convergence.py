"""Convergence of the Exudyn model and what separates it from the analytical one (paper case).

Run:  python bench/multibody_convergence.py          (about two minutes on 2 cores)

Prints one table: each row is one multibody setting (girder mesh, time step, rope model and
rope segment length / mass) or one analytical mode count, with t1, D1, D2, D3, F, phi1, phi2 as
the relative difference in percent from the analytical 3-mode result (the paper's setting).
"""

from __future__ import annotations

import time

import hoistdyn as hd
from hoistdyn.checks.multibody import MultibodyOptions, simulate_multibody

KEYS = [
    ("t1", "lift_off_time", None),
    ("D1", "max_carriage_displacement", 0),
    ("D2", "max_carriage_displacement", 1),
    ("D3", "max_beam_deflection", None),
    ("F", "max_rope_force_sum", None),
    ("phi1", "phi1", None),
    ("phi2", "phi2", None),
]


def pick(s, key, i):
    return s[key] if i is None else s[key][i]


def row(label, s, ref, seconds):
    cells = [f"{100 * (pick(s, k, i) / pick(ref, k, i) - 1):+8.3f}" for _, k, i in KEYS]
    return f"{label:<44} " + " ".join(cells) + f" {seconds:7.1f}"


def main():
    case = hd.paper_case()
    ref = hd.simulate(case).summary
    print(
        f"{'setting (difference from analytical, 3 modes, %)':<44} "
        + " ".join(f"{n:>8}" for n, _, _ in KEYS)
        + "  time(s)"
    )
    for n in (6, 12, 24):
        t = time.perf_counter()
        print(row(f"analytical, {n} modes", hd.simulate(case, modes=n).summary, ref, time.perf_counter() - t))
    studies = [
        ("girder mesh", [("elements", e) for e in (40, 48, 96, 192)]),
        ("time step", [("step", h) for h in (4e-4, 2e-4, 1e-4, 5e-5)]),
        ("spectral radius", [("spectral_radius", r) for r in (0.8, 0.9, 1.0)]),
    ]
    for title, settings in studies:
        for name, value in settings:
            t = time.perf_counter()
            s = simulate_multibody(case, MultibodyOptions(**{name: value})).summary
            print(row(f"multibody, {title}: {name} = {value:g}", s, ref, time.perf_counter() - t))
    for seg, mu in ((0.8, 1.0), (0.4, 1.0), (0.2, 1.0), (0.1, 1.0), (0.2, 0.1), (0.2, 0.01)):
        t = time.perf_counter()
        s = simulate_multibody(
            case, MultibodyOptions(rope="segments", segment_length=seg, rope_mass_per_length=mu)
        ).summary
        print(row(f"multibody, rope segments {seg:g} m, {mu:g} kg/m", s, ref, time.perf_counter() - t))


if __name__ == "__main__":
    main()
