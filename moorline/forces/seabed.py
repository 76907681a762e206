"""Contact of the line with a rigid mudline where no soil is configured.

A vertical penalty per unit length, ``k D p + c D (-dz/dt)`` for a penetration ``p > 0``,
lumped on the nodes with their share ``sum(D_j L_j / 2)`` of the adjacent segments
(the seabed model of MoorDyn, kBot and cBot). Frictionless.
"""
from __future__ import annotations

import numpy as np

from ..banded import BlockTridiagonal
from ..mesh import Mesh
from ..model import Seabed
from . import NodalLoad


def seabed_load(mesh: Mesh, seabed: Seabed, mudline: float, positions: np.ndarray,
                velocities: np.ndarray | None = None) -> NodalLoad:
    """Nodal seabed reaction [N] with its Jacobians."""
    area = mesh.lumped(mesh.diameter * mesh.length)
    penetration = mudline - positions[:, 2]
    contact = penetration > 0.0
    stiffness = np.where(contact, seabed.stiffness * area, 0.0)
    force = np.zeros_like(positions)
    force[:, 2] = stiffness * penetration
    diag = np.zeros((mesh.n_nodes, 3, 3))
    diag[:, 2, 2] = -stiffness
    load = NodalLoad(force, dfdy=BlockTridiagonal.from_nodes(diag))
    if velocities is not None:
        damping = np.where(contact, seabed.damping * area, 0.0)
        force[:, 2] -= damping * velocities[:, 2]
        ddiag = np.zeros((mesh.n_nodes, 3, 3))
        ddiag[:, 2, 2] = -damping
        load.dfdv = BlockTridiagonal.from_nodes(ddiag)
    return load
