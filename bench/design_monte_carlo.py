"""The 2,000-sample Monte Carlo envelope of ``hoistdyn design`` (issue 11: under 10 s here).

Run:  python bench/design_monte_carlo.py          (about a minute)

The paper-on-ground case, drive class HD3 with a 0.3 m/s^2 drive, the issue's uncertain inputs (rope
slack of the left rope 0-5 cm, girder damping 0.5-3 %). Each envelope is one load combination:
A1/B1 (creep 0.0133 m/s until lift-off) and C1 (the full-speed start). Side by side: the envelope
with the hoist-load read-out alone (what ``design`` runs) and with every summary quantity (what
``hoistdyn sweep`` reports), both in-process with the defaults (this process and a forked worker
on two cores), best of 2; the two give the same phi2.
"""

from __future__ import annotations

import os
import platform
import sys
import warnings

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import hoistdyn as hd  # noqa: E402
from _timing import best_of  # noqa: E402
from hoistdyn.studies.design import design_inputs, drive_profile, profile_case  # noqa: E402
from hoistdyn.studies.sweeps import sample  # noqa: E402

UNCERTAIN = {"carriage[0].rope.slack": ("uniform", 0.0, 0.05), "beam.damping_ratio": ("uniform", 0.005, 0.03)}
N = 2000


def main():
    warnings.simplefilter("ignore", hd.AssumptionWarning)
    case = hd.builtin_case("paper-on-ground").replace(
        hoist={"acceleration": 0.3}, design={"drive_class": "HD3", "creep_speed": 0.0133}
    )
    inputs = design_inputs(case)
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"numpy {np.__version__}; paper-on-ground HD3, {N} samples per envelope"
    )
    print(f"{'envelope':<12} {'read-outs':<22} {'time (s)':>9} {'samples/s':>10} {'phi2 p95':>9}")
    for comb in ("A1/B1", "C1"):
        pc = profile_case(case, drive_profile(inputs, "HD3", comb)[0])
        sample(pc, UNCERTAIN, 20, 0)  # warm the mode cache
        lean, t_lean = best_of(lambda pc=pc: sample(pc, UNCERTAIN, N, 0, quantities="phi2"), 2)
        full, t_full = best_of(lambda pc=pc: sample(pc, UNCERTAIN, N, 0), 2)
        assert np.array_equal(lean["phi2"].to_numpy(), full["phi2"].to_numpy()) or np.allclose(
            lean["phi2"], full["phi2"], rtol=1e-12
        )
        for label, df, t in (("hoist load (design)", lean, t_lean), ("every quantity", full, t_full)):
            p95 = np.percentile(df["phi2"], 95)
            print(f"{comb:<12} {label:<22} {t:9.2f} {N / t:10.0f} {p95:9.4f}")


if __name__ == "__main__":
    main()
