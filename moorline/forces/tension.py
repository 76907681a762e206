"""Elastic (and optional structural-damping) tension of the massless axial springs.

Eq. 2-3 (tension), Eq. 15-17 (stiffness), Xiong et al. 2016. A segment shorter than its
unstretched length carries no tension: a mooring line cannot push (docs/reference.md,
"Model").
"""
from __future__ import annotations

import numpy as np

from ..banded import BlockTridiagonal
from ..mesh import Mesh
from . import NodalLoad, SegmentGeometry


#: Strain over which the axial damping of a segment fades in once it is taut [-].
DAMPING_ONSET = 1e-5


def _pulling(tension: np.ndarray, geom: SegmentGeometry) -> np.ndarray:
    """Nodal forces of segment tensions: +T tau on the padeye-side node, -T tau on the other
    (Eq. 3), shape (n_nodes, 3)."""
    pulling = tension[:, None] * geom.tangent
    force = np.zeros((len(tension) + 1, 3))
    force[:-1] += pulling
    force[1:] -= pulling
    return force


def _spring_blocks(k: np.ndarray) -> BlockTridiagonal:
    """Jacobian of :func:`_pulling` given each segment's dF_b/dy_b = ``k`` (n_seg, 3, 3)."""
    return BlockTridiagonal.from_segments(-k, k, k, -k)


def _tension_parts(mesh: Mesh, geom: SegmentGeometry, velocities: np.ndarray | None):
    """Tension, strain, strain rate and damping onset factor of every segment (the last two
    zero without damping)."""
    strain = geom.length / mesh.length - 1.0
    tension = mesh.axial_stiffness * np.maximum(strain, 0.0)
    if velocities is None or not mesh.damped:
        zeros = np.zeros_like(strain)
        return tension, strain, zeros, zeros
    rate = np.einsum("ij,ij->i", np.diff(velocities, axis=0), geom.tangent) / mesh.length
    onset = np.clip(strain / DAMPING_ONSET, 0.0, 1.0)
    tension = np.maximum(tension + mesh.axial_damping * rate * onset, 0.0)
    return tension, strain, rate, onset


def segment_tension(mesh: Mesh, geom: SegmentGeometry,
                    velocities: np.ndarray | None = None) -> np.ndarray:
    """Tension of every segment [N]: ``EA e + c de/dt min(1, e / DAMPING_ONSET)`` while taut
    (strain ``e = (l - L)/L > 0``), else 0, and never negative.

    The structural damping c fades in over the first ``DAMPING_ONSET`` of strain, so that
    the tension stays continuous when a slack segment snaps taut: at full strength from
    e = 0 it would jump from 0 to ``c de/dt`` (190 kN on a 0.5 m chain segment of the
    paper's line at a damping ratio of 0.5) and Newton would cycle across the jump. A
    segment unloading faster than its damping allows goes slack rather than push.
    """
    return _tension_parts(mesh, geom, velocities)[0]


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
        ``dfdy``: Eq. 15-17, ``K = (EA/L) tau tau^T + (T/l) (I - tau tau^T)`` per segment
        (with damping, plus the derivative of its onset; the dependence of the strain rate
        on the direction is left out).
        ``dfdv``: ``(c/L) tau tau^T`` (times the onset) from the axial damping, when
        velocities are given and some segment has damping (None otherwise).
        With ``slack_tangent`` (default) a slack segment keeps its axial stiffness
        ``(EA/L) tau tau^T`` in the Jacobian: the exact tangent there is zero, which leaves
        Newton no direction to re-tension it (a Newton Jacobian need not be exact, Low &
        Langley 2006; the residual is). ``slack_tangent=False`` gives the exact derivative.
    """
    tension, strain, rate, onset = _tension_parts(mesh, geom, velocities)
    active = (strain > 0.0) & (tension > 0.0)
    fading = active & (strain < DAMPING_ONSET)
    axial = np.where(active, mesh.axial_stiffness, 0.0) / mesh.length
    axial += np.where(fading, mesh.axial_damping * rate / DAMPING_ONSET, 0.0) / mesh.length
    if slack_tangent:
        axial = np.where(active, axial, mesh.axial_stiffness / mesh.length)
    tt = geom.tangent_outer
    k = axial[:, None, None] * tt + (tension / geom.length)[:, None, None] * geom.projector
    load = NodalLoad(_pulling(tension, geom), dfdy=_spring_blocks(k))
    if velocities is not None and mesh.damped:
        c = (np.where(active, onset, 0.0) * mesh.axial_damping / mesh.length)[:, None, None] * tt
        load.dfdv = _spring_blocks(c)
    return tension, load


def tension_model_change(mesh: Mesh, geom: SegmentGeometry, tension: np.ndarray,
                         modelled_taut: np.ndarray) -> tuple[np.ndarray, BlockTridiagonal]:
    """Change of the linear model of the tension forces at the current positions (nodal
    force and dF/dy) when the segments flagged ``modelled_taut`` are modelled taut and the
    others slack, instead of each in the state it is in.

    A segment is taut where it carries tension. Modelled taut while slack, it follows the
    elastic law continued below its length, ``T = EA (l - L)/L`` (a compression), with the
    axial stiffness ``(EA/L) tau tau^T`` (its negative geometric stiffness left out: a
    Newton Jacobian need not be exact); modelled slack while taut, it loses its force and
    its whole stiffness (Eq. 15-17). Newton iterations of the dynamics use it to take each
    correction with every segment in the state it ends in (see
    :class:`moorline.dynamics.LineSimulator`).

    Returns
    -------
    force : ndarray (n_nodes, 3)  [N]
    dfdy : BlockTridiagonal  [N/m]
    """
    taut = tension > 0.0
    on = modelled_taut & ~taut
    off = taut & ~modelled_taut
    axial = mesh.axial_stiffness / mesh.length
    change = (np.where(on, axial * (geom.length - mesh.length), 0.0)
              - np.where(off, tension, 0.0))
    k = (np.where(on, axial, 0.0) - np.where(off, axial, 0.0))[:, None, None] * geom.tangent_outer
    k -= np.where(off, tension / geom.length, 0.0)[:, None, None] * geom.projector
    return _pulling(change, geom), _spring_blocks(k)
