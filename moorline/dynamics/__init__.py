"""Dynamics: the stepping API (:class:`LineSimulator`), the step function and the
time-integration schemes."""
from .paths import FairleadPath
from .schemes import SCHEMES, Scheme, make_scheme
from .simulator import LineSimulator, SolverStats
from .state import SimulatorState
from .step import StepOutcome, StepSettings, newton_step

__all__ = ["FairleadPath", "LineSimulator", "SCHEMES", "Scheme", "SimulatorState", "SolverStats",
           "StepOutcome", "StepSettings", "make_scheme", "newton_step"]
