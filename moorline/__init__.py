"""moorline: lumped-mass mooring-line dynamics with embedded anchor chains.

Implements Xiong, Yang & Zhao, "Dynamics of a taut mooring line accounting for the embedded
anchor chains", Ocean Engineering 121 (2016) 403-413.
"""
from .errors import ConfigError, ConvergenceError
from .mesh import Mesh, discretise
from .model import Current, Environment, LineModel, MeshSpec, Seabed, Section, Soil
from .results import LineResult
from .statics import solve_static, stiffness_curve

__all__ = [
    "ConfigError", "ConvergenceError", "Current", "Environment", "LineModel", "LineResult",
    "Mesh", "MeshSpec", "Seabed", "Section", "Soil", "discretise", "solve_static",
    "stiffness_curve",
]
__version__ = "0.1.0"
