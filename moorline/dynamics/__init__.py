"""Dynamics: the stepping API (:class:`LineSimulator`) and its time-integration schemes."""
from .paths import FairleadPath
from .schemes import SCHEMES, Scheme, make_scheme
from .simulator import LineSimulator, SimulatorState, SolverStats

__all__ = ["FairleadPath", "LineSimulator", "SCHEMES", "Scheme", "SimulatorState", "SolverStats",
           "make_scheme"]
