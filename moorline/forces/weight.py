"""Wet weight of the line (Eq. 4): submerged weight, lumped half on each end node.

In soil the soil's buoyancy is ignored, as the paper does, so the weight is the same in water
and in soil; it does not depend on the positions and adds nothing to the Jacobian.
"""
from __future__ import annotations

import numpy as np

from ..mesh import Mesh
from . import NodalLoad


def weight_load(mesh: Mesh) -> NodalLoad:
    """Nodal wet weight [N], downward."""
    force = np.zeros((mesh.n_nodes, 3))
    force[:, 2] = -mesh.lumped(mesh.weight * mesh.length)
    return NodalLoad(force)
