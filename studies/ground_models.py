"""phi2 against the hoisting speed for the paper's crane, held-and-released (the paper) and standing
on two supports, with the paper's jump to full speed and with a 0.3 m/s^2 drive, beside the
EN 13001-2 hoisting classes HC1-HC4.

Run:  python studies/ground_models.py [--out studies/ground_models.png]     (about a minute)
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np

import hoistdyn as hd
from hoistdyn.studies.codes import HOISTING_CLASSES, en13001_phi2
from hoistdyn.studies.codes import hoisting_class_of as hoisting_class

SPEEDS = np.array([0.02, 0.05, 0.1, 0.133, 0.2, 0.3, 0.4, 0.5, 0.63, 0.8, 1.0])


def runs():
    out = {}
    for name, label in (("paper", "release (the paper)"), ("paper-on-ground", "on two supports")):
        base = hd.builtin_case(name)
        out[f"{label}, full speed from t = 0"] = hd.sweep(base, {"hoist.speed": SPEEDS})
        ramp = base.replace(hoist={"acceleration": 0.3})
        out[f"{label}, 0.3 m/s² drive"] = hd.sweep(ramp, {"hoist.speed": SPEEDS})
    return out


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--out", default=None, help="write the figure here (PNG)")
    args = p.parse_args()
    warnings.simplefilter("ignore", hd.AssumptionWarning)
    res = runs()
    names = list(res)
    print("v_h (m/s) | " + " | ".join(names))
    for i, v in enumerate(SPEEDS):
        cells = [f"{res[n]['phi2'][i]:.3f} ({hoisting_class(res[n]['phi2'][i], v)})" for n in names]
        print(f"{v:.3f} | " + " | ".join(cells))
    if args.out:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(9, 4.5))
        v = np.linspace(0, SPEEDS.max() * 1.05, 50)
        for (hc, _), ls in zip(HOISTING_CLASSES.items(), ["-", "--", "-.", ":"]):
            ax.plot(v, en13001_phi2(v, hc), color="0.3", ls=ls, lw=0.9, label=f"EN 13001-2 {hc}")
        for (n, df), mk in zip(res.items(), "osD^"):
            ax.plot(df["hoist.speed"], df["phi2"], marker=mk, ms=4, lw=1.2, label=f"hoistdyn: {n}")
        ax.set_xlabel("hoisting speed v_h (m/s)")
        ax.set_ylabel("dynamic factor φ2 = max(F1 + F2) / (m g)")
        ax.set_title("The paper's crane: φ2 by simulation beside the hoisting classes")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
        fig.tight_layout()
        fig.savefig(args.out, dpi=110)
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
