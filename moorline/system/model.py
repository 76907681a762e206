"""The mooring system of a floater: N moorline lines whose fairleads are fixed in the body."""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from ..errors import ConfigError
from ..model import LineModel
from .kinematics import DEFAULT_ORDER, body_points, check_order, check_pose


def _frozen(array: np.ndarray) -> np.ndarray:
    out = np.array(array, dtype=float)
    out.flags.writeable = False
    return out


@dataclass(frozen=True)
class MooringSystem:
    """N mooring lines attached to one rigid vessel (an immutable value).

    Each line is a full :class:`~moorline.model.LineModel` (sections, soil, seabed, padeye in
    the global frame); its fairlead is the body point ``fairleads[i]``, in body coordinates
    relative to the vessel's reference point. The pose of the reference point is
    ``(x, y, z, roll, pitch, yaw)`` [m, rad] with the Euler sequence ``euler_order``
    (:mod:`moorline.system.kinematics`).

    Parameters
    ----------
    lines : sequence of LineModel
        The lines; each one's ``fairlead`` is replaced by its body point placed at
        ``neutral_pose`` (so every line validates its reach there).
    fairleads : array_like (n, 3)  [m]
        Fairlead positions in the body frame, about the reference point.
    neutral_pose : array_like (6,)  [m, rad]
        The pose at which the configuration is declared (zeros by default); the default
        pose of the statics and the starting pose of a simulation.
    euler_order : str
        ``"zyx"`` (marine yaw-pitch-roll, default) or ``"xyz"`` (MoorDyn).
    name, description : str
    """

    lines: tuple[LineModel, ...]
    fairleads: np.ndarray
    neutral_pose: np.ndarray = field(default_factory=lambda: np.zeros(6))
    euler_order: str = DEFAULT_ORDER
    name: str = ""
    description: str = ""

    def __post_init__(self) -> None:
        lines = tuple(self.lines) if isinstance(self.lines, (list, tuple)) else None
        if not lines or not all(isinstance(line, LineModel) for line in lines):
            raise ConfigError("lines", self.lines, "must be a non-empty list of line models")
        try:
            points = np.asarray(self.fairleads, dtype=float)
        except (TypeError, ValueError):
            points = np.zeros(0)
        if points.shape != (len(lines), 3) or not np.all(np.isfinite(points)):
            raise ConfigError("fairleads", self.fairleads,
                              f"must be {len(lines)} rows [x, y, z] of finite numbers [m] "
                              f"(one per line, body frame)")
        order = check_order(self.euler_order)
        pose = check_pose(self.neutral_pose, "neutral_pose")
        placed = body_points(pose, points, order)
        fixed = []
        for i, (line, position) in enumerate(zip(lines, placed)):
            if not np.allclose(line.fairlead, position, rtol=0.0, atol=1e-9):
                try:
                    line = replace(line, fairlead=position)
                except ConfigError as exc:
                    raise ConfigError(f"lines[{i}].fairlead", position.tolist(),
                                      exc.allowed) from None
            fixed.append(line)
        for key, value in (("name", self.name), ("description", self.description)):
            if not isinstance(value, str):
                raise ConfigError(key, value, "must be a string")
        object.__setattr__(self, "lines", tuple(fixed))
        object.__setattr__(self, "fairleads", _frozen(points))
        object.__setattr__(self, "neutral_pose", _frozen(pose))
        object.__setattr__(self, "euler_order", order)

    @property
    def n_lines(self) -> int:
        return len(self.lines)

    @cached_property
    def line_names(self) -> tuple[str, ...]:
        """Each line's name, ``line<i>`` (from 1) where it has none or names repeat."""
        names = [line.name for line in self.lines]
        if any(not name for name in names) or len(set(names)) != len(names):
            return tuple(f"line{i + 1}" for i in range(len(names)))
        return tuple(names)

    def fairlead_positions(self, pose=None) -> np.ndarray:
        """Global fairlead positions (n, 3) [m] at ``pose`` (default the neutral pose)."""
        pose = self.neutral_pose if pose is None else check_pose(pose)
        return body_points(pose, self.fairleads, self.euler_order)

    def rotated(self, angle: float) -> "MooringSystem":
        """The whole system (padeyes, fairleads, neutral pose) turned by ``angle`` [rad]
        about the global z axis through the origin (for invariance checks)."""
        if not math.isfinite(angle):
            raise ConfigError("angle", angle, "must be finite")
        c, s = math.cos(angle), math.sin(angle)
        turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        pose = self.neutral_pose.copy()
        pose[:3] = turn @ pose[:3]
        if np.any(pose[3:5] != 0.0) and self.euler_order != "zyx":
            raise ConfigError("euler_order", self.euler_order,
                              "a tilted neutral pose turns about z only in the zyx sequence")
        pose[5] += angle
        lines = tuple(replace(line, anchor=turn @ line.anchor, fairlead=turn @ line.fairlead)
                      for line in self.lines)
        return replace(self, lines=lines, neutral_pose=pose)
