"""All loads of the dynamic problem (Eq. 26, Xiong et al. 2016) at one state of the line."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..banded import BlockTridiagonal
from ..forces import SegmentGeometry
from ..forces.morison import added_mass, drag_load, froude_krylov_load
from ..forces.seabed import seabed_load
from ..forces.soil import Embedment, embedment, slider_soil_load
from ..forces.tension import tension_load
from ..forces.weight import weight_load
from ..mesh import Mesh
from ..model import LineModel


@dataclass
class DynamicForces:
    """Nodal loads of a dynamic state, with the Jacobians Newton needs.

    Attributes
    ----------
    total : ndarray (n_nodes, 3)  [N]  F(y, v) of Eq. 26 (everything but inertia).
    dfdy, dfdv : BlockTridiagonal  [N/m], [N s/m]
    mass : ndarray (n_nodes, 3, 3)  [kg]  node mass plus added mass (Eq. 7).
    tension : ndarray (n_seg,)  [N]
    soil : ndarray (n_seg, 3) or None  [N]  segment soil forces (the slider state).
    embedment : Embedment
    geometry : SegmentGeometry  the chords the loads were evaluated on.
    by_effect : dict of ndarray (n_nodes, 3)  the nodal force of each effect, for diagnostics.
    """

    total: np.ndarray
    dfdy: BlockTridiagonal
    dfdv: BlockTridiagonal
    mass: np.ndarray
    tension: np.ndarray
    soil: np.ndarray | None
    embedment: Embedment
    geometry: SegmentGeometry
    by_effect: dict


def node_mass(mesh: Mesh) -> np.ndarray:
    """Lumped structural (dry) mass matrix of every node [kg], shape (n_nodes, 3, 3)."""
    return mesh.lumped(mesh.dry_mass * mesh.length)[:, None, None] * np.eye(3)


def dynamic_forces(model: LineModel, mesh: Mesh, structural_mass: np.ndarray,
                   positions: np.ndarray, velocities: np.ndarray,
                   soil_committed: np.ndarray | None,
                   soil_midpoint_displacement: np.ndarray | None) -> DynamicForces:
    """Evaluate every load at ``positions`` and ``velocities`` (n_nodes, 3).

    ``soil_committed`` is the segment soil force at the start of the step and
    ``soil_midpoint_displacement`` the segment midpoint displacement since then
    (see :func:`moorline.forces.soil.slider_soil_load`).
    """
    env = model.environment
    geom = SegmentGeometry.of(positions)
    emb = embedment(mesh, model.soil, env.mudline, positions)
    wet = 1.0 - emb.fraction
    tension, tension_nodes = tension_load(mesh, geom, velocities, slack_tangent=False)
    mid_z = 0.5 * (positions[:-1, 2] + positions[1:, 2])
    fluid_velocity = (env.current.at(mid_z) if env.current is not None
                      else np.zeros((mesh.n_segments, 3)))
    loads = {
        "tension": tension_nodes,
        "weight": weight_load(mesh),
        "drag": drag_load(mesh, geom, wet, env.water_density, fluid_velocity, velocities),
    }
    by_effect = {name: load.force for name, load in loads.items()}
    fluid_acceleration = np.zeros((mesh.n_segments, 3))   # steady current, no waves
    by_effect["froude_krylov"] = froude_krylov_load(mesh, geom, wet, env.water_density,
                                                    fluid_acceleration)
    soil_force = None
    if model.soil is not None:
        soil_force, loads["soil"] = slider_soil_load(mesh, model.soil, emb, geom,
                                                     soil_committed, soil_midpoint_displacement)
        by_effect["soil"] = loads["soil"].force
    else:
        loads["seabed"] = seabed_load(mesh, model.seabed, env.mudline, positions, velocities)
        by_effect["seabed"] = loads["seabed"].force
    total = sum(by_effect.values())
    dfdy = BlockTridiagonal.sum([load.dfdy for load in loads.values()], mesh.n_nodes)
    dfdv = BlockTridiagonal.sum([load.dfdv for load in loads.values()], mesh.n_nodes)
    mass = added_mass(mesh, geom, wet, env.water_density) + structural_mass
    return DynamicForces(total, dfdy, dfdv, mass, tension, soil_force, emb, geom, by_effect)
