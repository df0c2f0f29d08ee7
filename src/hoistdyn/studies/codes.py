"""Dynamic factors of the crane codes, as their formulas give them (no simulation here).

Every number carries its source. None of the standards' full texts could be checked against:
of EN 13001-2:2014 only the title pages were at hand, and no text of ISO 8686-1, FEM 1.001,
DIN 15018-1 or CMAA 70. The values are the ones in wide use in the crane literature, and they agree
with published hand calculations. Where two readings of a table differ, the text says which one is
used and why (:data:`CHARACTERISTIC_SPEED`); every output that shows these numbers says that the
texts could not be checked.

Speeds are in m/s everywhere; the DIN and CMAA formulas are written in m/min and ft/min and
converted here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

EN13001 = "EN 13001-2:2014"

#: EN 13001-2:2014 4.2.2.2, Table 2A; ISO 8686-1:2012 Table 3: hoisting class -> (beta2 s/m, phi2,min)
HOISTING_CLASSES = {"HC1": (0.17, 1.05), "HC2": (0.34, 1.10), "HC3": (0.51, 1.15), "HC4": (0.68, 1.20)}
DRIVE_CLASSES = ("HD1", "HD2", "HD3", "HD4", "HD5")
#: EN 13001-2:2014 Table 2B: phi2,min for A1/B1 with HD3 and HD5, whatever the hoisting class
PHI2_MIN_HD3_HD5 = 1.05


@dataclass(frozen=True)
class CharacteristicSpeed:
    """v_h for the estimation of phi2 as a multiple of the rated or the creep speed."""

    of: str  # "rated", "creep" or "zero"
    factor: float = 1.0

    def speed(self, rated: float, creep: float | None) -> float:
        if self.of == "zero":
            return 0.0
        if self.of == "creep":
            if creep is None:
                raise ValueError("a creep speed is needed (design.creep_speed)")
            return self.factor * creep
        return self.factor * rated

    def __str__(self) -> str:
        if self.of == "zero":
            return "v_h = 0"
        base = "v_h,max" if self.of == "rated" else "v_h,cs"
        return base if self.factor == 1 else f"{self.factor:g} {base}"


_MAX, _HALF, _CS, _ZERO = (
    CharacteristicSpeed("rated"),
    CharacteristicSpeed("rated", 0.5),
    CharacteristicSpeed("creep"),
    CharacteristicSpeed("zero"),
)
#: EN 13001-2:2014 Table 2B: drive class -> {load combination: characteristic speed v_h}.
#: Some readings list HD3 as v_h,cs for both combinations. C1 is the exceptional combination in which
#: the creep is lost (a fault of the control): as we know Table 2B it takes v_h,max for HD3, the
#: conservative reading, which is used here. HD1 has no separate C1 in Table 2B; it is shown with
#: v_h,max (the same as A1/B1).
CHARACTERISTIC_SPEED = {
    "HD1": {"A1/B1": _MAX, "C1": _MAX},
    "HD2": {"A1/B1": _CS, "C1": _MAX},
    "HD3": {"A1/B1": _CS, "C1": _MAX},
    "HD4": {"A1/B1": _HALF, "C1": _MAX},
    "HD5": {"A1/B1": _ZERO, "C1": _HALF},
}
DRIVE_CLASS_TEXT = {
    "HD1": "no creep; the drive starts at full speed (or ramps to it)",
    "HD2": "the operator may select a creep speed before lift-off",
    "HD3": "the control keeps the creep speed until the load has left the ground",
    "HD4": "stepless control: the operator lifts off at about half the rated speed",
    "HD5": "stepless automatic control: the load is picked up at (nearly) zero speed",
}


def phi2_min(hoisting_class: str, drive_class: str, combination: str) -> float:
    """phi2,min of EN 13001-2:2014 Table 2A, or 1.05 for HD3/HD5 in A1/B1 (Table 2B)."""
    if combination == "A1/B1" and drive_class in ("HD3", "HD5"):
        return PHI2_MIN_HD3_HD5
    return HOISTING_CLASSES[hoisting_class][1]


def en13001_phi2(speed, hoisting_class: str, drive_class: str = "HD1", combination: str = "A1/B1"):
    """EN 13001-2:2014 4.2.2.2 (ISO 8686-1:2012 6.1.2): phi2 = phi2,min + beta2 v_h, v_h in m/s."""
    beta2 = HOISTING_CLASSES[hoisting_class][0]
    return phi2_min(hoisting_class, drive_class, combination) + beta2 * np.asarray(speed, float)


def hoisting_class_of(phi2: float, speed: float, drive_class: str = "HD1", combination: str = "A1/B1") -> str:
    """The lowest hoisting class whose phi2 at ``speed`` covers ``phi2`` ("above HC4" if none)."""
    for name in HOISTING_CLASSES:
        if phi2 <= en13001_phi2(speed, name, drive_class, combination):
            return name
    return "above HC4"


#: FEM 1.001 (3rd ed. 1998) 2.2.2.1.1: psi = 1 + xi V_L; xi = 0.6 for overhead travelling cranes
FEM_XI_OVERHEAD = 0.6
FEM_PSI_MIN = 1.15
#: above 1 m/s the coefficient does not grow (psi = 1.6 for overhead cranes)
FEM_SPEED_CAP = 1.0


def fem_psi(speed, xi: float = FEM_XI_OVERHEAD):
    """FEM 1.001 dynamic coefficient psi = 1 + xi V_L (V_L m/s, capped at 1 m/s), at least 1.15."""
    v = np.minimum(np.asarray(speed, float), FEM_SPEED_CAP)
    return np.maximum(FEM_PSI_MIN, 1.0 + xi * v)


#: DIN 15018-1 (1984) Table 2: lifting class -> (psi at v = 0, per m/min, cap above 90 m/min)
DIN_CLASSES = {
    "H1": (1.1, 0.0022, 1.3),
    "H2": (1.2, 0.0044, 1.6),
    "H3": (1.3, 0.0066, 1.9),
    "H4": (1.4, 0.0088, 2.2),
}


def din_psi(speed, lifting_class: str):
    """DIN 15018-1 Table 2 Hublastbeiwert psi = psi_0 + a v_h (v_h in m/min up to 90, then constant)."""
    base, slope, cap = DIN_CLASSES[lifting_class]
    v = np.asarray(speed, float) * 60.0
    return np.where(v <= 90.0, base + slope * v, cap)


#: CMAA Specification 70 (2020) 3.3.2.1.1.3: HLF = 0.005 per ft/min of hoist speed, 0.15..0.5
CMAA_PER_FPM, CMAA_HLF_MIN, CMAA_HLF_MAX = 0.005, 0.15, 0.5
FT_PER_M = 1 / 0.3048


def cmaa_factor(speed):
    """CMAA 70: 1 + HLF, HLF = 0.005 x hoist speed in ft/min, within [0.15, 0.5]."""
    fpm = np.asarray(speed, float) * 60.0 * FT_PER_M
    return 1.0 + np.clip(CMAA_PER_FPM * fpm, CMAA_HLF_MIN, CMAA_HLF_MAX)


#: EN 13001-2:2014 4.2.2.3: beta3 = 0.5 for grabs or slow-release devices, 1.0 for rapid release
BETA3 = {"slow": 0.5, "rapid": 1.0}


def en13001_phi3(released_mass: float, mass: float, release: str = "rapid") -> float:
    """EN 13001-2:2014 4.2.2.3: phi3 = 1 - (Delta m / m)(1 + beta3)."""
    return 1.0 - released_mass / mass * (1.0 + BETA3[release])


def code_table(speed: float) -> dict[str, float]:
    """Every code's factor for the hoist load at hoisting speed ``speed`` (m/s), HD1 A1/B1 for EN."""
    out = {f"EN 13001-2 {hc}": float(en13001_phi2(speed, hc)) for hc in HOISTING_CLASSES}
    out["FEM 1.001 psi"] = float(fem_psi(speed))
    out.update({f"DIN 15018-1 {h}": float(din_psi(speed, h)) for h in DIN_CLASSES})
    out["CMAA 70 1 + HLF"] = float(cmaa_factor(speed))
    return out
