"""hoistdyn: uprising dynamics of double-carriage overhead cranes (beam, carriages, ropes, payload)."""

from .engine.precompile import compile_kernels
from .model.case import (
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
from .model.modes import BeamModes, beam_modes
from .results.options import RK4, Exact, OutputGrid
from .results.provenance import __version__ as __version__
from .results.simulate import AssumptionWarning, SimulationError, SimulationResult, simulate
from .studies.calibration import CalibrationError, CalibrationResult, RecordError, calibrate
from .studies.design import DesignResult, design
from .studies.fatigue import FatigueResult, fatigue
from .studies.sweeps import ParameterPathError, sample, sensitivity, sweep

__all__ = [
    "BUILTIN_CASES",
    "AssumptionWarning",
    "BeamModes",
    "CalibrationError",
    "CalibrationResult",
    "Case",
    "CaseError",
    "DesignResult",
    "Exact",
    "FatigueResult",
    "OutputGrid",
    "ParameterPathError",
    "RK4",
    "RecordError",
    "SimulationError",
    "SimulationResult",
    "beam_modes",
    "builtin_case",
    "builtin_case_text",
    "calibrate",
    "case_from_dict",
    "compile_kernels",
    "design",
    "fatigue",
    "load_case",
    "loads_case",
    "paper_case",
    "paper_case_text",
    "sample",
    "sensitivity",
    "simulate",
    "sweep",
]
