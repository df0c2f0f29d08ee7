"""hoistdyn: uprising dynamics of double-carriage overhead cranes (beam, carriages, ropes, payload)."""

from .case import (
    BUILTIN_CASES,
    Case,
    CaseError,
    builtin_case,
    builtin_case_text,
    case_from_dict,
    load_case,
    loads_case,
    paper_case,
    paper_case_text,
)
from .design import DesignResult, design
from .modes import BeamModes, beam_modes
from .options import RK4, Exact, OutputGrid
from .simulate import AssumptionWarning, SimulationError, SimulationResult, simulate
from .sweeps import ParameterPathError, sample, sensitivity, sweep

__all__ = [
    "BUILTIN_CASES",
    "AssumptionWarning",
    "BeamModes",
    "Case",
    "CaseError",
    "DesignResult",
    "Exact",
    "OutputGrid",
    "ParameterPathError",
    "RK4",
    "SimulationError",
    "SimulationResult",
    "beam_modes",
    "builtin_case",
    "builtin_case_text",
    "case_from_dict",
    "design",
    "load_case",
    "loads_case",
    "paper_case",
    "paper_case_text",
    "sample",
    "sensitivity",
    "simulate",
    "sweep",
]
try:
    from importlib.metadata import version as _version

    __version__ = _version("hoistdyn")
except Exception:  # pragma: no cover - not installed
    __version__ = "0+unknown"
