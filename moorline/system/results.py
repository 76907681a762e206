"""What the statics of a mooring system report: per line, and for the vessel."""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..mesh import Mesh
from ..model import LineModel
from ..results import LineResult
from .kinematics import rotation


@dataclass(frozen=True)
class LineReport:
    """One line of a solved system; the summaries are computed when first read.

    Attributes
    ----------
    name : str
    result : LineResult  the line's full solution (node positions, segment tensions, end
        forces, TDP, embedded length; :class:`moorline.results.LineResult`).
    model : LineModel
    mesh : Mesh
    """

    name: str
    result: LineResult
    model: LineModel = field(repr=False)
    mesh: Mesh = field(repr=False)

    @property
    def fairlead_force(self) -> np.ndarray:
        """[N]  force of the line on the vessel at the fairlead."""
        return self.result.fairlead_force

    @property
    def anchor_force(self) -> np.ndarray:
        """[N]  force of the line on the padeye."""
        return self.result.anchor_force

    @property
    def fairlead_tension(self) -> float:
        """[N]"""
        return self.result.fairlead_tension

    @property
    def anchor_tension(self) -> float:
        """[N]"""
        return self.result.anchor_tension

    @property
    def tdp(self) -> np.ndarray:
        """[m]  touchdown point (:func:`moorline.results.touchdown`)."""
        return self.result.tdp_position

    @property
    def embedded_length(self) -> float:
        """[m]  stretched length below the mudline (zero without soil)."""
        return float(self.result.embedded_length)

    @cached_property
    def uplift_angle(self) -> float:
        """[rad]  angle of the anchor force above the horizontal (positive when the line
        pulls the padeye up)."""
        anchor = self.result.anchor_force
        return math.atan2(float(anchor[2]), float(np.hypot(anchor[0], anchor[1])))

    @cached_property
    def length_on_seabed(self) -> float:
        """[m]  stretched length of line lying on the mudline: the arc from the padeye to
        the touchdown point less the embedded length."""
        arc = _arc_to_tdp(self.result.positions, self.model.environment.mudline)
        return max(0.0, arc - self.embedded_length)

    @cached_property
    def section_tension(self) -> tuple[float, ...]:
        """[N]  largest segment tension of each section."""
        tension = np.asarray(self.result.segment_tension)
        return tuple(float(tension[self.mesh.section == k].max())
                     for k in range(len(self.model.sections)))

    @cached_property
    def utilisation(self) -> tuple[float | None, ...]:
        """Each section's largest tension over its ``breaking_load`` (None without one)."""
        return tuple(None if s.breaking_load is None else peak / s.breaking_load
                     for s, peak in zip(self.model.sections, self.section_tension))

    def warn_overload(self) -> None:
        """Warn for every section whose utilisation exceeds 1."""
        for k, (section, use) in enumerate(zip(self.model.sections, self.utilisation)):
            if use is not None and use > 1.0:
                warnings.warn(f"{self.name}: section {k} ({section.name or 'unnamed'}) "
                              f"carries {self.section_tension[k] / 1e3:.1f} kN, above its "
                              f"breaking load {section.breaking_load / 1e3:.1f} kN "
                              f"(utilisation {use:.2f})", stacklevel=4)

    def to_dict(self) -> dict:
        """JSON-ready summary in SI units."""
        return {"name": self.name, "fairlead_position": self.result.positions[-1].tolist(),
                "fairlead_force": self.fairlead_force.tolist(),
                "fairlead_tension": self.fairlead_tension,
                "anchor_force": self.anchor_force.tolist(),
                "anchor_tension": self.anchor_tension, "uplift_angle": self.uplift_angle,
                "tdp": self.tdp.tolist(), "length_on_seabed": self.length_on_seabed,
                "embedded_length": self.embedded_length,
                "section_tension": list(self.section_tension),
                "utilisation": list(self.utilisation)}


def line_report(name: str, model: LineModel, mesh: Mesh, result: LineResult) -> LineReport:
    """Summarise one solved line; warns when a section's utilisation exceeds 1."""
    report = _report(name, result, model, mesh)
    if model.rated:
        report.warn_overload()
    return report


def _report(name: str, result: LineResult, model: LineModel, mesh: Mesh) -> LineReport:
    """``LineReport(name, result, model, mesh)`` without the frozen dataclass's
    field-by-field ``object.__setattr__`` (the same object: a plain instance dict)."""
    report = object.__new__(LineReport)
    report.__dict__.update(name=name, result=result, model=model, mesh=mesh)
    return report


def _arc_to_tdp(positions: np.ndarray, mudline: float) -> float:
    """Stretched arc length from the padeye to the touchdown point [m] (0 when the line only
    touches the mudline at the padeye)."""
    z = positions[:, 2]
    crossing = np.flatnonzero((z[:-1] <= mudline) & (z[1:] > mudline))
    if len(crossing) == 0:
        return 0.0
    j = int(crossing[-1])
    lengths = np.linalg.norm(np.diff(positions, axis=0), axis=1)
    t = (mudline - z[j]) / (z[j + 1] - z[j])
    return float(lengths[:j].sum() + t * lengths[j])


@dataclass(frozen=True)
class SystemResult:
    """The mooring's load on the vessel at one pose.

    Attributes
    ----------
    pose : ndarray (6,)  [m, rad]
    force : ndarray (3,)  [N]  total force of the lines on the vessel, global axes.
    moment : ndarray (3,)  [N m]  their moment about the reference point, global axes.
    lines : tuple of LineReport
    euler_order : str
    time : float  [s]  (dynamics; 0 for statics)
    """

    pose: np.ndarray
    force: np.ndarray
    moment: np.ndarray
    lines: tuple[LineReport, ...]
    euler_order: str
    time: float = 0.0

    @property
    def load(self) -> np.ndarray:
        """Force and moment stacked (6,) [N, N m], global axes."""
        return np.concatenate([self.force, self.moment])

    def body_axes(self) -> tuple[np.ndarray, np.ndarray]:
        """Force and moment in the vessel's body axes: ``R^T F``, ``R^T M``."""
        rot = rotation(self.pose[3:], self.euler_order)
        return rot.T @ self.force, rot.T @ self.moment

    def to_dict(self, *, body_axes: bool = False) -> dict:
        """JSON-ready summary in SI units (``force``, ``moment`` about the reference point
        in global axes; ``body_force``, ``body_moment`` too when ``body_axes``)."""
        out = {"time": self.time, "pose": self.pose.tolist(), "euler_order": self.euler_order,
               "force": self.force.tolist(), "moment": self.moment.tolist(),
               "lines": [line.to_dict() for line in self.lines]}
        if body_axes:
            force, moment = self.body_axes()
            out["body_force"], out["body_moment"] = force.tolist(), moment.tolist()
        return out


def system_result(system, meshes, pose: np.ndarray, results: list[LineResult], *,
                  time: float = 0.0) -> SystemResult:
    """The vessel load of solved lines: ``F = sum f_i``, ``M = sum a_i x f_i`` with the arm
    ``a_i`` from the reference point at ``pose`` to fairlead i (the line's last node, which
    the pose placed there), global axes (:func:`moment_of`)."""
    pose = np.array(pose, dtype=float)
    forces = np.array([r.fairlead_force for r in results])
    moment = moment_of([r.positions[-1] for r in results], forces, pose)
    return assembled(system, meshes, pose, results, forces.sum(axis=0), moment, time=time)


def moment_of(points, forces, pose) -> np.ndarray:
    """``M = sum_i (p_i - r) x f_i`` [N m] of the forces ``forces[i]`` at the points
    ``points[i]`` about the reference point ``r = pose[:3]``: each component's two sums of
    products over the lines in order, in plain floats, then their difference (the
    compiled advance of all lines, :mod:`moorline.kernels.system`, sums the same way)."""
    x, y, z = pose[:3].tolist()
    s12 = s21 = s20 = s02 = s01 = s10 = 0.0
    for (p0, p1, p2), (f0, f1, f2) in zip(np.asarray(points).tolist(),
                                          np.asarray(forces).tolist()):
        a0, a1, a2 = p0 - x, p1 - y, p2 - z
        s12 += a1 * f2
        s21 += a2 * f1
        s20 += a2 * f0
        s02 += a0 * f2
        s01 += a0 * f1
        s10 += a1 * f0
    return np.array([s12 - s21, s20 - s02, s01 - s10])


def assembled(system, meshes, pose: np.ndarray, results, force: np.ndarray,
              moment: np.ndarray, *, time: float = 0.0) -> SystemResult:
    """:func:`system_result` of the force and moment (3,) each, computed already (by it,
    or by the compiled advance of all lines: :mod:`moorline.system.compiled`); ``pose``
    is kept, not copied."""
    reports = tuple([line_report(name, line, mesh, result) if line.rated
                     else _report(name, result, line, mesh)
                     for name, line, mesh, result
                     in zip(system.line_names, system.lines, meshes, results)])
    out = object.__new__(SystemResult)
    out.__dict__.update(pose=pose, force=force, moment=moment, lines=reports,
                        euler_order=system.euler_order, time=float(time))
    return out
