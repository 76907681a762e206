"""Prescribed vessel motions: ``path(t) -> (pose, rate, acceleration)``, each (6,) SI."""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..motions import Surge
from .statics import DOFS

#: Columns of a motion CSV file after ``time``: the pose [m, rad].
MOTION_COLUMNS = ("time", *DOFS)


#: The motion names of the pose components (``--dof`` and the sweeps' ``pattern.dof``):
#: name -> the component of :data:`~moorline.system.statics.DOFS` it moves.
MOTION_DOFS = {"surge": "x", "sway": "y", "heave": "z", "roll": "roll", "pitch": "pitch",
               "yaw": "yaw"}


def harmonic(dof: str, amplitude: float, period: float, ramp_periods: float = 1.0,
             *, neutral=None):
    """``pose(t) = neutral + r(t) a sin(2 pi t / T) e_dof`` with the smooth ramp of
    :class:`moorline.motions.Surge` (a [m] or [rad], T [s])."""
    if dof not in DOFS:
        raise ConfigError("dof", dof, f"must be one of {', '.join(DOFS)}")
    direction = np.zeros(6)
    direction[DOFS.index(dof)] = 1.0
    return harmonic_along(direction, amplitude, period, ramp_periods, neutral=neutral)


def harmonic_along(direction: np.ndarray, amplitude: float, period: float,
                   ramp_periods: float = 1.0, *, neutral=None):
    """:func:`harmonic` along any unit pose change ``direction`` (6,) (e.g. a surge turned
    to a heading)."""
    start = np.zeros(6) if neutral is None else np.array(neutral, dtype=float)
    along = Surge(amplitude, period, ramp_periods).path(np.zeros(3))   # x(t) along e_x

    def at(t: float):
        x, v, a = along(t)
        return start + x[0] * direction, v[0] * direction, a[0] * direction

    return at


def read_pose_csv(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """The (times [s], poses (k, 6) [m, rad]) of a CSV file with the header ``time,x,y,z,
    roll,pitch,yaw``: at least two rows, times from 0, strictly increasing.

    Raises
    ------
    ConfigError  naming the file and what is wrong.
    """
    name = str(path)
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError("motion", name, f"cannot be read: {exc}") from None
    if not rows or tuple(c.strip() for c in rows[0]) != MOTION_COLUMNS:
        raise ConfigError("motion", name, f"needs the header {','.join(MOTION_COLUMNS)}")
    try:
        table = np.array([[float(v) for v in row] for row in rows[1:] if row], dtype=float)
    except ValueError as exc:
        raise ConfigError("motion", name, f"every value must be a number ({exc})") from None
    if table.ndim != 2 or table.shape[0] < 2 or table.shape[1] != 7 \
            or not np.all(np.isfinite(table)):
        raise ConfigError("motion", name, "needs at least two rows of 7 finite numbers")
    if table[0, 0] != 0.0:
        raise ConfigError("motion", name, f"times must start at 0 s (first: {table[0, 0]:g})")
    if np.any(np.diff(table[:, 0]) <= 0):
        raise ConfigError("motion", name, "times (first column) must be strictly increasing")
    return table[:, 0].copy(), table[:, 1:].copy()


def pose_spline(times: np.ndarray, poses: np.ndarray):
    """``path(t) -> (pose, rate, acceleration)`` through the rows ``poses`` (k, 6) at
    ``times`` [s], a cubic spline (rate and acceleration from its derivatives); the path
    has ``start`` and ``end`` attributes [s]."""
    from scipy.interpolate import CubicSpline

    spline = CubicSpline(times, poses, axis=0)
    d1, d2 = spline.derivative(1), spline.derivative(2)

    def at(t: float):
        return spline(t), d1(t), d2(t)

    at.start, at.end = float(times[0]), float(times[-1])
    return at


def motion_from_csv(path: str | Path):
    """A pose path through the rows of a CSV file (:func:`read_pose_csv`), interpolated by
    :func:`pose_spline`.

    Raises
    ------
    ConfigError  naming the file and what is wrong.
    """
    return pose_spline(*read_pose_csv(path))
