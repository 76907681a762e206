"""Discretisation of a line into lumped-mass segments (Section 2, Fig. 2 of the paper)."""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from .errors import ConfigError
from .model import LineModel


@dataclass(frozen=True)
class Mesh:
    """Per-segment properties of a discretised line, segment j joining nodes j and j+1.

    Attributes (arrays of length n_segments unless noted)
    ----------
    length : [m] unstretched segment length L_j.
    axial_stiffness : [N] EA.
    diameter : [m] D.
    dry_mass : [kg/m] mass per length in air.
    weight : [N/m] submerged weight per length (Eq. 4).
    cdn, cdt, can, cat : Morison coefficients.
    axial_damping : [N s] structural damping c.
    section : index of the section each segment belongs to.
    """

    length: np.ndarray
    axial_stiffness: np.ndarray
    diameter: np.ndarray
    dry_mass: np.ndarray
    weight: np.ndarray
    cdn: np.ndarray
    cdt: np.ndarray
    can: np.ndarray
    cat: np.ndarray
    axial_damping: np.ndarray
    section: np.ndarray

    @property
    def n_segments(self) -> int:
        return len(self.length)

    @property
    def n_nodes(self) -> int:
        return len(self.length) + 1

    def lumped(self, per_segment: np.ndarray) -> np.ndarray:
        """Lump a per-segment quantity half on each end node (Fig. 4), shape (n_nodes,)."""
        half = 0.5 * per_segment
        out = np.zeros(self.n_nodes)
        out[:-1] += half
        out[1:] += half
        return out

    @cached_property
    def damped(self) -> bool:
        """Whether any segment has structural (axial) damping."""
        return bool(self.axial_damping.any())

    @cached_property
    def heaviest_segment_weight(self) -> float:
        """[N] the largest submerged weight of one segment."""
        return float(np.max(np.abs(self.weight * self.length)))

    @property
    def arc_length(self) -> np.ndarray:
        """Unstretched arc length of each node from the padeye [m], shape (n_nodes,)."""
        return np.concatenate([[0.0], np.cumsum(self.length)])


#: Most segments a line may be cut into (a length typed in mm, or 1e30, would ask for more).
MAX_SEGMENTS = 100_000


def _cuts(start: float, stop: float, fine_end: float, fine: float, coarse: float) -> list[float]:
    """Segment lengths for the arc interval [start, stop] of one section."""
    pieces = []
    split = min(max(fine_end, start), stop)
    for a, b, longest in ((start, split, fine), (split, stop, coarse)):
        if b - a > 1e-9:
            count = (b - a) / longest - 1e-9
            if not count <= MAX_SEGMENTS:
                raise ValueError(f"{b - a:.6g} m in segments of {longest:g} m would need "
                                 f"{count:.3g} segments; at most {MAX_SEGMENTS} allowed")
            n = max(1, math.ceil(count))
            pieces += [(b - a) / n] * n
    return pieces


def discretise(model: LineModel) -> Mesh:
    """Cut ``model`` into segments, finer over the first ``mesh.fine_length`` m (padeye side)."""
    g, rho = model.environment.gravity, model.environment.water_density
    rows = []
    start = 0.0
    for index, sec in enumerate(model.sections):
        stop = start + sec.length
        dry_mass, wet_mass = sec.masses(rho)
        try:
            cuts = _cuts(start, stop, model.mesh.fine_length, model.mesh.fine_segment_length,
                         sec.segment_length)
        except ValueError as exc:
            raise ConfigError(f"sections[{index}].length", sec.length, str(exc)) from None
        for length in cuts:
            rows.append((length, sec.axial_stiffness, sec.diameter, dry_mass,
                         wet_mass * g, sec.cdn, sec.cdt, sec.can, sec.cat,
                         sec.axial_damping, index))
        start = stop
    cols = np.array(rows, dtype=float).T
    return Mesh(*cols[:-1], section=cols[-1].astype(int))


def refined(model: LineModel, factor: float, *, keep_damping_ratio: bool = False) -> LineModel:
    """The same line with every segment length, fine zone included, divided by ``factor``
    (for convergence studies: ``factor`` 2 halves them).

    The axial damping c [N s] is a property of the line and stays, unless
    ``keep_damping_ratio``: then it is divided by ``factor`` too, so that every segment keeps
    its damping ratio ``c / (L sqrt(EA m))``, as MoorDyn does for a negative BA when NumSegs
    is raised.
    """
    if not (isinstance(factor, (int, float)) and math.isfinite(factor) and factor > 0):
        raise ConfigError("factor", factor, "must be a positive number")
    damping = 1.0 / factor if keep_damping_ratio else 1.0
    sections = [replace(s, segment_length=s.segment_length / factor,
                        axial_damping=s.axial_damping * damping)
                for s in model.sections]
    mesh = replace(model.mesh, fine_segment_length=model.mesh.fine_segment_length / factor)
    return replace(model, sections=sections, mesh=mesh)
