"""Where a result comes from: version, date, input and its hash, and the inputs derived from it.

One place for what results.nc, report.html and design.html record, so that a number in a
calculation can be traced back to the case that gave it.
"""

from __future__ import annotations

import datetime
import hashlib
from importlib.metadata import PackageNotFoundError, version

from ..model.case import Case

try:
    __version__ = version("hoistdyn")
except PackageNotFoundError:  # pragma: no cover - run from a source tree without installing
    __version__ = "0+unknown"


#: the SI unit of each derived input
DERIVED_UNITS = {
    "bending_stiffness_EI": "N m²",
    "mass_per_length_rhoA": "kg/m",
    "rope_stiffness": "N/m",
    "arm_l1": "m",
    "arm_l2": "m",
    "carriage_positions": "m",
}


def derived_inputs(case: Case) -> dict[str, float | list[float]]:
    """The inputs the model computes from the case file, in SI units (eq. 2, 29, 31)."""
    l1, l2 = case.arms
    return {
        "bending_stiffness_EI": case.beam.bending_stiffness,  # N m^2 (eq. 29 when from a box section)
        "mass_per_length_rhoA": case.beam.mass_per_length,  # kg/m (eq. 2)
        "rope_stiffness": [case.carriage[i].rope.spring_rate for i in case.roped_carriages],  # N/m (eq. 31)
        "arm_l1": l1,  # m, payload centre from the left rope
        "arm_l2": l2,
        "carriage_positions": [c.position for c in case.carriage],  # m, in case order
    }


def provenance(case: Case, solver: str | None = None) -> dict:
    """hoistdyn version, UTC date, input (file or built-in) and the SHA-256 of its text, solver."""
    if case.origin is not None:
        source, digest = case.origin
    else:
        source = "a Case built in Python"
        digest = hashlib.sha256(case.model_dump_json().encode()).hexdigest()
    return {
        "hoistdyn_version": __version__,
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "input": source,
        "input_sha256": digest,
        "solver": solver or case.analysis.solver,
    }
