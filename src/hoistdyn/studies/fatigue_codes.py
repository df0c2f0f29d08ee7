"""The fatigue proof's formulas as the codes give them (no simulation here): EN 13001-3-1's stress
history parameter, its limit design stress range and S-N curve, Palmgren-Miner's damage, the classes
S of EN 13001-1, and EN 1991-3's fatigue factor.

Definitions as FATIGUE.md fixes them. None of the standards' texts could be checked here (only their
title pages were at hand): the formulas and the clause numbers are those in wide use, and every output
that shows them says so (:data:`UNCHECKED`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

EN13001_3_1 = "EN 13001-3-1:2012+A2:2018"
EN13001_1 = "EN 13001-1:2015"
EN1991_3 = "EN 1991-3:2006"
#: N_ref: the number of cycles at which the detail category Δσ_c is given (EN 13001-3-1 5.2)
N_REF = 2.0e6
#: the clause of every number a fatigue result shows
CLAUSES = {
    "stress_history": f"{EN13001_3_1} 5.4 (s_m = nu k_m, Annex D/H categories)",
    "limit_stress_range": f"{EN13001_3_1} 5.3 (Δσ_Rd = Δσ_c / (γ_mf s_m^(1/m)))",
    "partial_factor": f"{EN13001_3_1} 5.2, Table 3 (γ_mf)",
    "proof": f"{EN13001_3_1} 5.1 (Δσ̂_Sd ≤ Δσ_Rd)",
    "S_class": f"{EN13001_1} 4.3.3, Table 3 (classes S of the stress history parameter)",
    "U_class": f"{EN13001_1} Table 2 (ISO 4301-1:2016; classes U of the total number of lifts)",
    "damage": "Palmgren-Miner on the one-slope S-N curve of EN 13001-3-1 (no knee, no cut-off)",
    "phi_fat": f"{EN1991_3} 2.12.1 (φ_fat = (1 + φ2) / 2)",
    "phi2": "EN 13001-2:2014 4.2.2.2, Table 2A/2B (the design check's φ2)",
}
#: said wherever these numbers are shown
UNCHECKED = (
    "the texts of EN 13001-3-1, EN 13001-1 and EN 1991-3 could not be checked here: formulas, "
    "class limits, γ_mf and clause numbers are as widely quoted"
)

#: EN 13001-1 classes S by the upper bound of s (doubling; S02 and S01 below S0)
S_CLASSES = (
    ("S02", 0.002),
    ("S01", 0.004),
    ("S0", 0.008),
    ("S1", 0.016),
    ("S2", 0.032),
    ("S3", 0.063),
    ("S4", 0.125),
    ("S5", 0.25),
    ("S6", 0.5),
    ("S7", 1.0),
    ("S8", 2.0),
    ("S9", 4.0),
)


def s_class(s: float) -> str:
    """The class S whose range holds the stress history parameter s ("above S9" beyond 4)."""
    for name, upper in S_CLASSES:
        if s <= upper:
            return name
    return "above S9"


def stress_history(ranges: ArrayLike, counts: ArrayLike, slope: float) -> dict:
    """EN 13001-3-1 5.4 for cycles of ``ranges`` [Pa] counted ``counts`` times over the life:
    Δσ̂ (the largest range), N_t = Σ n_i, ν = N_t / N_ref, k_m = Σ (Δσ_i / Δσ̂)^m n_i / N_t and
    s_m = ν k_m."""
    r = np.asarray(ranges, float)
    n = np.asarray(counts, float)
    keep = (n > 0) & (r > 0)
    r, n = r[keep], n[keep]
    if len(r) == 0:
        return {"max_stress_range": 0.0, "total_cycles": 0.0, "nu": 0.0, "k_m": 0.0, "s_m": 0.0}
    top = float(r.max())
    total = float(n.sum())
    k_m = float(np.sum((r / top) ** slope * n) / total)
    nu = total / N_REF
    return {"max_stress_range": top, "total_cycles": total, "nu": nu, "k_m": k_m, "s_m": nu * k_m}


def limit_stress_range(category: float, partial_factor: float, s_m: float, slope: float) -> float:
    """EN 13001-3-1 5.3: Δσ_Rd = Δσ_c / (γ_mf s_m^(1/m)) [Pa]; infinite for s_m = 0 (no cycles)."""
    if s_m <= 0:
        return float("inf")
    return category / (partial_factor * s_m ** (1.0 / slope))


def miner_damage(ranges: ArrayLike, counts: ArrayLike, category: float, partial_factor: float, slope: float):
    """Palmgren-Miner on the one-slope S-N curve: D = Σ n_i (γ_mf Δσ_i / Δσ_c)^m / N_ref."""
    r = np.asarray(ranges, float)
    n = np.asarray(counts, float)
    return float(np.sum(n * (partial_factor * r / category) ** slope) / N_REF)


def phi_fat(phi2: float) -> float:
    """EN 1991-3 2.12.1: the damage-equivalent dynamic factor φ_fat = (1 + φ2) / 2."""
    return (1.0 + phi2) / 2.0
