"""What a solution reports: end reactions, touchdown point, embedded length (docs/reference.md)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .forces import SegmentGeometry


@dataclass
class LineResult:
    """A solved line state.

    Attributes
    ----------
    positions : ndarray (n_nodes, 3)  [m]  node positions, padeye first.
    segment_tension : ndarray (n_seg,)  [N]
    fairlead_force : ndarray (3,)  [N]  force of the line on the fairlead: the reaction at the
        fairlead node (end segment tension plus the loads lumped on that node).
    anchor_force : ndarray (3,)  [N]  force of the line on the padeye, likewise.
    tdp_position : ndarray (3,)  [m]  touchdown point: where the line crosses the mudline,
        nearest the fairlead; the padeye when it never reaches the mudline elsewhere.
    tdp_force : ndarray (3,)  [N]  internal force of the line at the TDP (toward the fairlead).
    embedded_length : float  [m]  stretched length of line below the mudline.
    embedded_unstretched_length : float  [m]
    iterations : int  Newton iterations of the solve (the last step's, in dynamics).
    residual : float  [N]  largest nodal force residual left.
    time : float  [s]
    velocities : ndarray (n_nodes, 3) or None  [m/s]
    """

    positions: np.ndarray
    segment_tension: np.ndarray
    fairlead_force: np.ndarray
    anchor_force: np.ndarray
    tdp_position: np.ndarray
    tdp_force: np.ndarray
    embedded_length: float
    embedded_unstretched_length: float
    iterations: int = 0
    residual: float = 0.0
    time: float = 0.0
    velocities: np.ndarray | None = field(default=None, repr=False)

    @property
    def fairlead_tension(self) -> float:
        """[N]"""
        return float(np.linalg.norm(self.fairlead_force))

    @property
    def anchor_tension(self) -> float:
        """[N]"""
        return float(np.linalg.norm(self.anchor_force))

    @property
    def tdp_tension(self) -> float:
        """[N]"""
        return float(np.linalg.norm(self.tdp_force))

    def to_dict(self) -> dict:
        """JSON-ready summary in SI units."""
        out = {
            "fairlead": {"position": self.positions[-1].tolist(),
                         "force": self.fairlead_force.tolist(),
                         "tension": self.fairlead_tension},
            "anchor": {"position": self.positions[0].tolist(),
                       "force": self.anchor_force.tolist(), "tension": self.anchor_tension},
            "tdp": {"position": self.tdp_position.tolist(), "force": self.tdp_force.tolist(),
                    "tension": self.tdp_tension},
            "embedded_length": self.embedded_length,
            "embedded_unstretched_length": self.embedded_unstretched_length,
            "nodes": self.positions.tolist(),
            "segment_tension": self.segment_tension.tolist(),
            "iterations": self.iterations,
            "residual": self.residual,
            "time": self.time,
        }
        if self.velocities is not None:
            out["velocities"] = self.velocities.tolist()
        return out


def touchdown(positions: np.ndarray, node_tension: np.ndarray,
              mudline: float) -> tuple[np.ndarray, np.ndarray]:
    """TDP position and internal force, by linear interpolation along the crossing segment.

    ``node_tension`` (n_nodes, 3) is the internal force at every node, pointing toward the
    fairlead (the reactions at the two ends).
    """
    z = positions[:, 2]
    crossing = np.flatnonzero((z[:-1] <= mudline) & (z[1:] > mudline))
    if len(crossing) == 0:
        return positions[0].copy(), node_tension[0].copy()
    j = crossing[-1]
    t = (mudline - z[j]) / (z[j + 1] - z[j])
    return ((1 - t) * positions[j] + t * positions[j + 1],
            (1 - t) * node_tension[j] + t * node_tension[j + 1])


def line_result(positions: np.ndarray, tension: np.ndarray, node_force: np.ndarray,
                fraction: np.ndarray, unstretched: np.ndarray, mudline: float,
                **extra) -> LineResult:
    """Build a :class:`LineResult` from a solved state.

    Parameters
    ----------
    node_force : ndarray (n_nodes, 3)  [N]  net force of the line model on every node
        (in dynamics less the node's inertia); its end rows are the reactions.
    fraction : ndarray (n_seg,)  embedded fraction of every segment.
    unstretched : ndarray (n_seg,)  [m]  unstretched segment lengths.
    """
    geom = SegmentGeometry.of(positions)
    seg_vec = tension[:, None] * geom.tangent
    node_tension = np.empty_like(positions)
    node_tension[1:-1] = 0.5 * (seg_vec[:-1] + seg_vec[1:])
    node_tension[0] = node_force[0]
    node_tension[-1] = -node_force[-1]
    tdp, tdp_force = touchdown(positions, node_tension, mudline)
    return LineResult(positions=positions.copy(), segment_tension=tension.copy(),
                      fairlead_force=node_force[-1].copy(), anchor_force=node_force[0].copy(),
                      tdp_position=tdp, tdp_force=tdp_force,
                      embedded_length=float(np.dot(geom.length, fraction)),
                      embedded_unstretched_length=float(np.dot(unstretched, fraction)), **extra)
