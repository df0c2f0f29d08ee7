"""hoistdyn: uprising dynamics of double-carriage overhead cranes (beam, carriages, ropes, payload)."""

from .case import Case, CaseError, case_from_dict, load_case, loads_case, paper_case, paper_case_text
from .modes import BeamModes, beam_modes
from .options import RK4, Exact, OutputGrid
from .simulate import AssumptionWarning, SimulationResult, crane_parameters, simulate
from .sweeps import ParameterPathError, sample, sensitivity, sweep

__all__ = [
    "AssumptionWarning",
    "BeamModes",
    "Case",
    "CaseError",
    "Exact",
    "OutputGrid",
    "ParameterPathError",
    "RK4",
    "SimulationResult",
    "beam_modes",
    "case_from_dict",
    "crane_parameters",
    "load_case",
    "loads_case",
    "paper_case",
    "paper_case_text",
    "sample",
    "sensitivity",
    "simulate",
    "sweep",
]
__version__ = "0.1.0"
