"""Contact of the line with a rigid mudline where no soil is configured.

A vertical penalty per unit length, ``k D p + c D (-dz/dt) min(1, p / DAMPING_ONSET)`` for
a penetration ``p > 0``, lumped on the nodes with their share ``sum(D_j L_j / 2)`` of the
adjacent segments (the seabed model of MoorDyn, kBot and cBot). Frictionless.

The damping fades in over the first ``DAMPING_ONSET`` of penetration (small against the
8 mm that the paper's chain sinks into the default seabed) so that the contact force stays
continuous when a moving node touches down: at full strength from p = 0 it would jump by
``c D dz/dt``, and Newton would cycle across the jump (measured: the catenary deck of the
MoorDyn cross-check at 0.1 s steps, at its touchdown node).
"""
from __future__ import annotations

import numpy as np

from ..banded import BlockTridiagonal
from ..mesh import Mesh
from ..model import Seabed
from . import NodalLoad

#: Penetration over which the seabed damping fades in [m].
DAMPING_ONSET = 1e-3


def seabed_load(mesh: Mesh, seabed: Seabed, mudline: float, positions: np.ndarray,
                velocities: np.ndarray | None = None) -> NodalLoad:
    """Nodal seabed reaction [N] with its Jacobians."""
    area = mesh.lumped(mesh.diameter * mesh.length)
    penetration = mudline - positions[:, 2]
    contact = penetration > 0.0
    stiffness = np.where(contact, seabed.stiffness * area, 0.0)
    force = np.zeros_like(positions)
    force[:, 2] = stiffness * penetration
    dfz_dz = -stiffness
    ddamping = None
    if velocities is not None:
        onset = np.clip(penetration / DAMPING_ONSET, 0.0, 1.0)
        damping = seabed.damping * area * onset
        force[:, 2] -= damping * velocities[:, 2]
        fading = contact & (penetration < DAMPING_ONSET)    # d(onset)/dz = -1/DAMPING_ONSET
        dfz_dz = dfz_dz + np.where(fading, seabed.damping * area * velocities[:, 2]
                                   / DAMPING_ONSET, 0.0)
        ddamping = _vertical(-damping)
    return NodalLoad(force, dfdy=_vertical(dfz_dz), dfdv=ddamping)


def _vertical(dfz: np.ndarray) -> BlockTridiagonal:
    """A block-diagonal Jacobian with ``dfz`` in the z-z entry of every node."""
    diag = np.zeros((len(dfz), 3, 3))
    diag[:, 2, 2] = dfz
    return BlockTridiagonal.from_nodes(diag)
