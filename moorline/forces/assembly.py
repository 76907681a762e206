"""The force assembler: every load of the line and its Jacobians, static or dynamic.

:class:`LineForces` is the one place the loads are summed (Eq. 13 for the statics, Eq. 26
for the dynamics, Xiong et al. 2016); it takes time and the fluid kinematics as inputs, so a
wave model plugs in through :class:`moorline.forces.fluid.FluidKinematics`. This module is
the numpy reference built from the force modules, one per effect; the compiled backend
(:mod:`moorline.kernels`) computes the same arrays and is held to these by the tests.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..banded import BlockTridiagonal
from ..mesh import Mesh
from ..model import LineModel
from . import NodalLoad, SegmentGeometry
from .fluid import FluidKinematics, SteadyCurrent
from .morison import added_mass, drag_load, froude_krylov_load
from .seabed import seabed_load
from .soil import Embedment, embedment, slider_soil_load, static_soil_load
from .tension import tension_gradient, tension_load
from .weight import weight_load


@dataclass
class StaticForces:
    """Nodal forces of a static state, by effect, with their total and Jacobian."""

    tension: np.ndarray                 # (n_seg,) [N]
    embedment: Embedment
    soil: np.ndarray | None             # (n_seg, 3) [N] segment soil forces
    loads: dict[str, NodalLoad]         # "tension", "weight", "soil", "seabed", "current"
    total: np.ndarray                   # (n_nodes, 3) [N]
    jacobian: BlockTridiagonal          # dF/dy [N/m]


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


class LineForces:
    """All loads of one discretised line in its environment.

    Parameters
    ----------
    model : LineModel
    mesh : Mesh  the model's discretisation.
    kinematics : FluidKinematics, optional  the water's motion; defaults to the model's
        steady current (:class:`SteadyCurrent`).

    Attributes
    ----------
    structural_mass : ndarray (n_nodes, 3, 3)  [kg]  the lumped dry mass of every node.
    """

    def __init__(self, model: LineModel, mesh: Mesh,
                 kinematics: FluidKinematics | None = None):
        self.model = model
        self.mesh = mesh
        self.kinematics = (SteadyCurrent(model.environment.current) if kinematics is None
                           else kinematics)
        self.structural_mass = node_mass(mesh)

    def static(self, positions: np.ndarray, time: float = 0.0) -> StaticForces:
        """Every static load at ``positions`` (n_nodes, 3) [m] (Eq. 13) and dF/dy (Eq. 15-25);
        the fluid moves at the kinematics' velocity at ``time`` [s] (a current's drag)."""
        model, mesh = self.model, self.mesh
        geom = SegmentGeometry.of(positions)
        mudline = model.environment.mudline
        emb = embedment(mesh, model.soil, mudline, positions)
        tension, tension_nodes = tension_load(mesh, geom)
        loads = {"tension": tension_nodes, "weight": weight_load(mesh)}
        soil = None
        if model.soil is not None:
            soil, loads["soil"] = static_soil_load(mesh, model.soil, emb, geom, tension,
                                                   tension_gradient(mesh, geom))
        else:
            loads["seabed"] = seabed_load(mesh, model.seabed, mudline, positions)
        if model.environment.current is not None:
            fluid = self.kinematics.velocity(_midpoints(positions), time)
            loads["current"] = drag_load(mesh, geom, 1.0 - emb.fraction,
                                         model.environment.water_density, fluid,
                                         np.zeros_like(positions))
        total = sum(load.force for load in loads.values())
        jacobian = BlockTridiagonal.zeros(mesh.n_nodes)
        for load in loads.values():
            if load.dfdy is not None:
                jacobian += load.dfdy
        return StaticForces(tension, emb, soil, loads, total, jacobian)

    def dynamic(self, positions: np.ndarray, velocities: np.ndarray,
                soil_committed: np.ndarray | None, soil_displacement: np.ndarray | None,
                time: float = 0.0) -> DynamicForces:
        """Every load of Eq. 26 at ``positions`` [m] and ``velocities`` [m/s] (n_nodes, 3)
        and ``time`` [s], with dF/dy, dF/dv and the mass matrices (Eq. 7).

        ``soil_committed`` is the segment soil force at the start of the step and
        ``soil_displacement`` the segment midpoint displacement since then (see
        :func:`moorline.forces.soil.slider_soil_load`); both unused without soil.
        """
        model, mesh = self.model, self.mesh
        env = model.environment
        geom = SegmentGeometry.of(positions)
        emb = embedment(mesh, model.soil, env.mudline, positions)
        wet = 1.0 - emb.fraction
        tension, tension_nodes = tension_load(mesh, geom, velocities, slack_tangent=False)
        mid = _midpoints(positions)
        loads = {
            "tension": tension_nodes,
            "weight": weight_load(mesh),
            "drag": drag_load(mesh, geom, wet, env.water_density,
                              self.kinematics.velocity(mid, time), velocities),
        }
        by_effect = {name: load.force for name, load in loads.items()}
        fluid_acceleration = (np.zeros((mesh.n_segments, 3)) if self.kinematics.steady
                              else self.kinematics.acceleration(mid, time))
        by_effect["froude_krylov"] = froude_krylov_load(mesh, geom, wet, env.water_density,
                                                        fluid_acceleration)
        soil_force = None
        if model.soil is not None:
            soil_force, loads["soil"] = slider_soil_load(mesh, model.soil, emb, geom,
                                                         soil_committed, soil_displacement)
            by_effect["soil"] = loads["soil"].force
        else:
            loads["seabed"] = seabed_load(mesh, model.seabed, env.mudline, positions,
                                          velocities)
            by_effect["seabed"] = loads["seabed"].force
        total = sum(by_effect.values())
        dfdy = BlockTridiagonal.sum([load.dfdy for load in loads.values()], mesh.n_nodes)
        dfdv = BlockTridiagonal.sum([load.dfdv for load in loads.values()], mesh.n_nodes)
        mass = added_mass(mesh, geom, wet, env.water_density) + self.structural_mass
        return DynamicForces(total, dfdy, dfdv, mass, tension, soil_force, emb, geom,
                             by_effect)


def _midpoints(positions: np.ndarray) -> np.ndarray:
    """Segment midpoints (n_seg, 3) [m]."""
    return 0.5 * (positions[:-1] + positions[1:])
