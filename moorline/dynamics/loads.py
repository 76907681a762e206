"""All loads of the dynamic problem (Eq. 26, Xiong et al. 2016) at one state of the line.

The assembly lives in :class:`moorline.forces.assembly.LineForces`; this module keeps the
functional form of it.
"""
from __future__ import annotations

import numpy as np

from ..forces.assembly import DynamicForces, LineForces, node_mass
from ..mesh import Mesh
from ..model import LineModel

__all__ = ["DynamicForces", "dynamic_forces", "node_mass"]


def dynamic_forces(model: LineModel, mesh: Mesh, structural_mass: np.ndarray,
                   positions: np.ndarray, velocities: np.ndarray,
                   soil_committed: np.ndarray | None,
                   soil_midpoint_displacement: np.ndarray | None,
                   time: float = 0.0) -> DynamicForces:
    """Every load at ``positions`` and ``velocities`` (n_nodes, 3), the node masses
    ``structural_mass`` (n_nodes, 3, 3) [kg] (see :meth:`LineForces.dynamic`)."""
    forces = LineForces(model, mesh)
    forces.structural_mass = structural_mass
    return forces.dynamic(positions, velocities, soil_committed, soil_midpoint_displacement,
                          time)
