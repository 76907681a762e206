"""Elastic (and optional structural-damping) tension of the massless axial springs.

Eq. 2-3 (tension), Eq. 15-17 (stiffness), Xiong et al. 2016. A segment shorter than its
unstretched length carries no tension: a mooring line cannot push (REFERENCE.md section 1).
"""
from __future__ import annotations

import numpy as np

from ..banded import BlockTridiagonal
from ..mesh import Mesh
from . import NodalLoad, SegmentGeometry


def segment_tension(mesh: Mesh, geom: SegmentGeometry,
                    velocities: np.ndarray | None = None) -> np.ndarray:
    """Tension of every segment [N]: ``EA (l - L)/L + c dl/dt / L`` while taut, else 0."""
    strain = geom.length / mesh.length - 1.0
    tension = mesh.axial_stiffness * strain
    if velocities is not None and mesh.damped:
        rate = np.einsum("ij,ij->i", np.diff(velocities, axis=0), geom.tangent) / mesh.length
        tension = tension + mesh.axial_damping * rate
    return np.where(strain > 0.0, tension, 0.0)


def tension_gradient(mesh: Mesh, geom: SegmentGeometry) -> np.ndarray:
    """dT/dy of the fairlead-side node of every segment (= -dT/dy of the other) [N/m],
    shape (n_seg, 3): ``(EA/L) tau`` while taut, zero while slack."""
    taut = geom.length > mesh.length
    return np.where(taut, mesh.axial_stiffness / mesh.length, 0.0)[:, None] * geom.tangent


def tension_load(mesh: Mesh, geom: SegmentGeometry, velocities: np.ndarray | None = None,
                 *, slack_tangent: bool = True) -> tuple[np.ndarray, NodalLoad]:
    """Segment tensions and the nodal forces they exert, with Jacobians.

    Returns
    -------
    tension : ndarray (n_seg,)  [N]
    load : NodalLoad
        ``force``: +T tau on the padeye-side node, -T tau on the other (Eq. 3).
        ``dfdy``: Eq. 15-17, ``K = (EA/L) tau tau^T + (T/l) (I - tau tau^T)`` per segment.
        ``dfdv``: ``(c/L) tau tau^T`` from the axial damping, when velocities are given
        and some segment has damping (None otherwise).
        With ``slack_tangent`` (default) a slack segment keeps its axial stiffness
        ``(EA/L) tau tau^T`` in the Jacobian: the exact tangent there is zero, which leaves
        Newton no direction to re-tension it (a Newton Jacobian need not be exact, Low &
        Langley 2006; the residual is). ``slack_tangent=False`` gives the exact derivative.
    """
    tension = segment_tension(mesh, geom, velocities)
    pulling = tension[:, None] * geom.tangent
    force = np.zeros((mesh.n_nodes, 3))
    force[:-1] += pulling
    force[1:] -= pulling
    taut = (geom.length > mesh.length).astype(float)
    stiff = np.ones_like(taut) if slack_tangent else taut
    tt = geom.tangent_outer
    k = ((stiff * mesh.axial_stiffness / mesh.length)[:, None, None] * tt
         + (tension / geom.length)[:, None, None] * geom.projector)
    load = NodalLoad(force, dfdy=BlockTridiagonal.from_segments(-k, k, k, -k))
    if velocities is not None and mesh.damped:
        c = (taut * mesh.axial_damping / mesh.length)[:, None, None] * tt
        load.dfdv = BlockTridiagonal.from_segments(-c, c, c, -c)
    return tension, load


#: Strain past its unstretched length to which one Newton step may take a slack segment.
SNAP_OVERSHOOT = 1e-3


def snap_fraction(mesh: Mesh, positions: np.ndarray, step: np.ndarray) -> float:
    """The fraction of a Newton ``step`` (n_nodes, 3) to take so that no segment slack at
    ``positions`` ends more than ``SNAP_OVERSHOOT`` of strain past its unstretched length.

    A slack segment has no axial stiffness in the exact Jacobian, so a full step can carry
    it far into tension (meganewtons for a 2 m chain segment) and the next step back: Newton
    cycles through a snap. Stopped just past its length, the segment enters the next
    iteration taut, with its stiffness in the Jacobian. Returns 1 when no segment snaps.
    """
    delta = np.diff(positions, axis=0)
    change = np.diff(step, axis=0)
    target = mesh.length * (1.0 + SNAP_OVERSHOOT)
    before = np.einsum("ij,ij->i", delta, delta)
    after = np.einsum("ij,ij->i", delta + change, delta + change)
    snaps = (before < mesh.length**2) & (after > target**2)
    if not snaps.any():
        return 1.0
    # |delta + lam change| = target: the root in (0, 1) of a quadratic in lam
    a = np.einsum("ij,ij->i", change[snaps], change[snaps])
    b = np.einsum("ij,ij->i", delta[snaps], change[snaps])
    c = before[snaps] - target[snaps] ** 2                     # < 0
    lam = (-b + np.sqrt(b * b - a * c)) / a
    return float(np.min(lam))
