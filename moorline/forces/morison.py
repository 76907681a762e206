"""Hydrodynamic loads of Morison's equation on the segments in water (Eq. 5-7).

Each segment's load is scaled by its wet fraction ``1 - embedded fraction``: embedded
segments carry none, and the segment crossing the mudline carries its wet part's share.
The fluid velocity is that of the current at the segment midpoint (no waves here).
"""
from __future__ import annotations

import numpy as np

from ..banded import BlockTridiagonal
from ..mesh import Mesh
from . import NodalLoad, SegmentGeometry, lump_segment_force


def drag_load(mesh: Mesh, geom: SegmentGeometry, wet: np.ndarray, rho: float,
              fluid_velocity: np.ndarray, velocities: np.ndarray) -> NodalLoad:
    """Normal and tangential drag on the relative velocity (Eq. 5).

    ``F = 1/2 rho D L [C_dn |V_n| V_n + C_dt |V_t| V_t]`` with ``V_r = u - (v_a + v_b)/2``,
    ``V_t = (V_r . tau) tau``, ``V_n = V_r - V_t``.

    Parameters
    ----------
    wet : ndarray (n_seg,)  wet fraction of every segment.
    fluid_velocity : ndarray (n_seg, 3)  [m/s] at the segment midpoints.
    velocities : ndarray (n_nodes, 3)  [m/s] node velocities.

    Returns
    -------
    NodalLoad with ``dfdv`` (the dependence of tau on the positions is left out of the
    Newton Jacobian: the residual stays exact, convergence is barely affected).
    """
    tau = geom.tangent
    rel = fluid_velocity - 0.5 * (velocities[:-1] + velocities[1:])
    vt = np.einsum("ij,ij->i", rel, tau)
    vn = rel - vt[:, None] * tau
    speed_n = np.sqrt(np.einsum("ij,ij->i", vn, vn))
    q = 0.5 * rho * mesh.diameter * mesh.length * wet
    cn, ct = q * mesh.cdn, q * mesh.cdt
    segment_force = (cn * speed_n)[:, None] * vn + (ct * np.abs(vt) * vt)[:, None] * tau
    safe = np.where(speed_n > 0, speed_n, 1.0)
    outer_n = vn[:, :, None] * vn[:, None, :] / safe[:, None, None]
    # d(|V_n| V_n)/dV_r = (|V_n| I + V_n V_n^T / |V_n|) P = |V_n| P + V_n V_n^T / |V_n|
    d_rel = (cn[:, None, None] * (speed_n[:, None, None] * geom.projector + outer_n)
             + (2.0 * ct * np.abs(vt))[:, None, None] * geom.tangent_outer)
    d_node = -0.25 * d_rel        # dV_r/dv = -I/2 for both nodes, half the force on each
    return NodalLoad(lump_segment_force(segment_force),
                     dfdv=BlockTridiagonal.from_segments(d_node, d_node, d_node, d_node))


def added_mass(mesh: Mesh, geom: SegmentGeometry, wet: np.ndarray, rho: float) -> np.ndarray:
    """Lumped added-mass matrices of the nodes (Eq. 7), shape (n_nodes, 3, 3) [kg].

    ``M_a = rho pi D^2/4 L [C_An (I - tau tau^T) + C_At tau tau^T]`` per segment, half on each
    end node.
    """
    half_vol = 0.5 * rho * np.pi * mesh.diameter**2 / 4.0 * mesh.length * wet
    seg = (half_vol * mesh.can)[:, None, None] * geom.projector
    if mesh.cat.any():
        seg += (half_vol * mesh.cat)[:, None, None] * geom.tangent_outer
    out = np.zeros((mesh.n_nodes, 3, 3))
    out[:-1] += seg
    out[1:] += seg
    return out


def froude_krylov_load(mesh: Mesh, geom: SegmentGeometry, wet: np.ndarray, rho: float,
                       fluid_acceleration: np.ndarray) -> np.ndarray:
    """Fluid inertia force (Eq. 6): ``rho pi D^2/4 L [(1 + C_An) a_n + (1 + C_At) a_t]`` [N].

    Zero in a steady current; kept so that a wave kinematics model only has to supply
    ``fluid_acceleration`` (n_seg, 3) at the segment midpoints.
    """
    if not fluid_acceleration.any():
        return np.zeros((mesh.n_nodes, 3))
    vol = rho * np.pi * mesh.diameter**2 / 4.0 * mesh.length * wet
    at = np.einsum("ij,ij->i", fluid_acceleration, geom.tangent)[:, None] * geom.tangent
    an = fluid_acceleration - at
    seg = (vol * (1 + mesh.can))[:, None] * an + (vol * (1 + mesh.cat))[:, None] * at
    return lump_segment_force(seg)
