"""Nodal forces of the lumped-mass line, one module per physical effect.

Every force function returns a :class:`NodalLoad`: the forces on all nodes and their
block-tridiagonal Jacobians with respect to node positions (``dfdy``) and, for
velocity-dependent loads, node velocities (``dfdv``), vectorised over segments.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..banded import BlockTridiagonal


@dataclass(frozen=True)
class SegmentGeometry:
    """Chord of every segment: ``delta = y_(j+1) - y_j``, its length and unit vector."""

    delta: np.ndarray     # (n_seg, 3) [m]
    length: np.ndarray    # (n_seg,) [m]
    tangent: np.ndarray   # (n_seg, 3) unit vector tau from the padeye side to the fairlead side

    @classmethod
    def of(cls, positions: np.ndarray) -> "SegmentGeometry":
        delta = np.diff(positions, axis=0)
        length = np.sqrt(np.einsum("ij,ij->i", delta, delta))
        return cls(delta, length, delta / length[:, None])

    @cached_property
    def tangent_outer(self) -> np.ndarray:
        """``tau tau^T`` for every segment, shape (n_seg, 3, 3)."""
        return self.tangent[:, :, None] * self.tangent[:, None, :]

    @cached_property
    def projector(self) -> np.ndarray:
        """``I - tau tau^T`` for every segment, shape (n_seg, 3, 3)."""
        return np.eye(3) - self.tangent_outer


@dataclass
class NodalLoad:
    """Forces on the nodes [N] and their Jacobians (None where identically zero)."""

    force: np.ndarray                       # (n_nodes, 3)
    dfdy: BlockTridiagonal | None = None    # [N/m]
    dfdv: BlockTridiagonal | None = None    # [N s/m]


def lump_segment_force(segment_force: np.ndarray) -> np.ndarray:
    """Put half of each segment's force on each of its end nodes (Fig. 4)."""
    out = np.zeros((len(segment_force) + 1, 3))
    out[:-1] += 0.5 * segment_force
    out[1:] += 0.5 * segment_force
    return out


def lumped_blocks(d_segment: np.ndarray) -> BlockTridiagonal:
    """Jacobian of :func:`lump_segment_force` given d(segment force)/d(y_a or y_b).

    ``d_segment`` is a pair ``(dG/dy_a, dG/dy_b)`` of (n_seg, 3, 3) arrays; each end node
    carries half of G.
    """
    ga, gb = d_segment
    return BlockTridiagonal.from_segments(0.5 * ga, 0.5 * gb, 0.5 * ga, 0.5 * gb)
