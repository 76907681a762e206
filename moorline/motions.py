"""Prescribed fairlead motions: picklable values that say where the fairlead is at time t.

A motion is a frozen dataclass with ``at(t, origin) -> (position, velocity, acceleration)``
[m, m/s, m/s^2], ``origin`` being the fairlead at rest (the line model's fairlead), and
``parameters()``, a flat dict of its scalars (the columns of a load-case table). Motions
hold no closures or open files, so they pickle to equal objects and travel to worker
processes. ``motion.path(origin)`` binds a motion to its origin as the callable ``path(t)``
that :meth:`moorline.dynamics.LineSimulator.advance_path` follows.

- :class:`Surge`: the paper's forced surge (Section 5.2) with a smooth start-up ramp.
- :class:`Harmonic`: one frequency in x, y and z, each with its own amplitude and phase.
- :class:`MotionTable`: positions sampled in time (a CSV file ``time, x, y, z``),
  interpolated linearly or by a cubic spline.
"""
from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, fields
from functools import cached_property
from pathlib import Path

import numpy as np

from .errors import ConfigError

#: Interpolations a :class:`MotionTable` offers.
INTERPOLATIONS = ("linear", "cubic")


def _number(name: str, value, *, positive: bool = False, allow_zero: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(name, value, "must be a finite number")
    if positive and (value < 0 or (value == 0 and not allow_zero)):
        raise ConfigError(name, value, "must be >= 0" if allow_zero else "must be > 0")
    return float(value)


def _triple(name: str, value) -> tuple[float, float, float]:
    try:
        parts = tuple(value)
    except TypeError:
        parts = ()
    if len(parts) != 3:
        raise ConfigError(name, value, "must be three numbers (x, y, z)")
    return tuple(_number(name, v) for v in parts)


def smooth_ramp(t: float, span: float) -> tuple[float, float, float]:
    """``r = 3 s**2 - 2 s**3`` with ``s = t / span`` clipped to [0, 1], and its first two
    time derivatives; 1 everywhere when ``span`` is 0."""
    if span <= 0 or t >= span:
        return 1.0, 0.0, 0.0
    s = max(t, 0.0) / span
    return 3 * s**2 - 2 * s**3, 6 * s * (1 - s) / span, (6 - 12 * s) / span**2


def _sine(amplitude: float, omega: float, phase: float, t: float,
          ramp: tuple[float, float, float]) -> tuple[float, float, float]:
    """``r(t) a sin(omega t + phase)`` and its first two time derivatives."""
    r, dr, ddr = ramp
    sn, cs = math.sin(omega * t + phase), math.cos(omega * t + phase)
    return (amplitude * r * sn, amplitude * (dr * sn + r * omega * cs),
            amplitude * (ddr * sn + 2 * dr * omega * cs - r * omega * omega * sn))


@dataclass(frozen=True)
class MotionPath:
    """A motion bound to the fairlead's rest position: ``path(t) -> (position, velocity,
    acceleration)``, the callable a :class:`~moorline.dynamics.LineSimulator` follows."""

    motion: "Surge | Harmonic | MotionTable"  # noqa: F821 (defined below)
    origin: tuple[float, float, float]

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self.motion.at(t, self._origin)

    @cached_property
    def _origin(self) -> np.ndarray:
        """``origin`` as a read-only array (made once: a path is called every step)."""
        origin = np.asarray(self.origin, dtype=float)
        origin.flags.writeable = False
        return origin


class _Motion:
    """What every motion shares: binding to an origin and its flat parameters."""

    kind = ""

    def path(self, origin) -> MotionPath:
        """This motion about the fairlead rest position ``origin`` [m]."""
        return MotionPath(self, tuple(float(v) for v in np.asarray(origin, dtype=float)))

    def parameters(self) -> dict:
        """Flat ``{name: scalar}`` of the motion, its kind under ``"kind"``; a 3-vector
        field ``f`` becomes ``f_x``, ``f_y``, ``f_z``."""
        out: dict = {"kind": self.kind}
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, tuple):
                out.update({f"{f.name}_{axis}": v for axis, v in zip("xyz", value)})
            else:
                out[f.name] = value
        return out


@dataclass(frozen=True)
class Surge(_Motion):
    """``x(t) = x0 + r(t) a sin(2 pi t / T) e`` with the smooth ramp ``r = 3s^2 - 2s^3``,
    ``s = t / (R T)`` clipped to [0, 1] (R = ``ramp_periods``; R = 0: no ramp).

    Section 5.2 of the paper (``a`` = 12 m, T = 100 s and ``a`` = 6 m, T = 10 s along x).

    Attributes
    ----------
    amplitude : float  [m]  a.
    period : float  [s]  T.
    ramp_periods : float  R.
    direction : tuple  e, normalised (default x).
    """

    amplitude: float
    period: float
    ramp_periods: float = 1.0
    direction: tuple = (1.0, 0.0, 0.0)

    kind = "surge"

    def __post_init__(self):
        object.__setattr__(self, "amplitude", _number("amplitude", self.amplitude))
        object.__setattr__(self, "period", _number("period", self.period, positive=True))
        object.__setattr__(self, "ramp_periods", _number("ramp_periods", self.ramp_periods,
                                                         positive=True, allow_zero=True))
        direction = _triple("direction", self.direction)
        if not any(direction):
            raise ConfigError("direction", self.direction, "must not be zero")
        object.__setattr__(self, "direction", direction)

    def ramp(self, t: float) -> tuple[float, float, float]:
        """r and its first two time derivatives."""
        return smooth_ramp(t, self.ramp_periods * self.period)

    @cached_property
    def _unit(self) -> np.ndarray:
        """e normalised, read-only (made once: :meth:`at` runs every step)."""
        e = np.asarray(self.direction, dtype=float)
        e = e / np.linalg.norm(e)
        e.flags.writeable = False
        return e

    def at(self, t: float, origin: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity and acceleration at ``t`` [s], exact."""
        e = self._unit
        x, v, acc = _sine(self.amplitude, 2 * np.pi / self.period, 0.0, t, self.ramp(t))
        return origin + x * e, v * e, acc * e


@dataclass(frozen=True)
class Harmonic(_Motion):
    """``x_k(t) = x0_k + r(t) A_k sin(2 pi t / T + phi_k)`` for k = x, y, z, with the smooth
    ramp of :class:`Surge` over ``ramp_periods`` periods.

    Attributes
    ----------
    period : float  [s]  T.
    amplitude : tuple  [m]  (A_x, A_y, A_z).
    phase : tuple  [rad]  (phi_x, phi_y, phi_z), default 0.
    ramp_periods : float  R (0: no ramp).
    """

    period: float
    amplitude: tuple = (0.0, 0.0, 0.0)
    phase: tuple = (0.0, 0.0, 0.0)
    ramp_periods: float = 1.0

    kind = "harmonic"

    def __post_init__(self):
        object.__setattr__(self, "period", _number("period", self.period, positive=True))
        object.__setattr__(self, "amplitude", _triple("amplitude", self.amplitude))
        object.__setattr__(self, "phase", _triple("phase", self.phase))
        object.__setattr__(self, "ramp_periods", _number("ramp_periods", self.ramp_periods,
                                                         positive=True, allow_zero=True))

    def at(self, t: float, origin: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity and acceleration at ``t`` [s], exact."""
        w = 2 * np.pi / self.period
        ramp = smooth_ramp(t, self.ramp_periods * self.period)
        terms = np.array([_sine(a, w, phi, t, ramp)
                          for a, phi in zip(self.amplitude, self.phase)])  # (axis, derivative)
        return origin + terms[:, 0], terms[:, 1], terms[:, 2]



def array_digest(*arrays: np.ndarray) -> str:
    """A short hash (16 hex digits) of the arrays' bytes: a table's identity in a case id."""
    h = hashlib.sha256()
    for arr in arrays:
        h.update(np.ascontiguousarray(arr).tobytes())
    return h.hexdigest()[:16]

@dataclass(frozen=True, eq=False)
class MotionTable(_Motion):
    """Fairlead positions sampled in time, interpolated in between.

    Attributes
    ----------
    times : ndarray (n,)  [s]  strictly increasing, from 0 (the start of a run).
    positions : ndarray (n, 3)  [m]  fairlead at those times: absolute, or displacements
        from the rest position when ``relative``.
    interpolation : str  "linear" (piecewise linear position; the velocity is the slope of
        the interval a time ends, no acceleration) or "cubic" (a not-a-knot cubic spline,
        velocity and acceleration its derivatives).
    relative : bool  whether ``positions`` are displacements from the fairlead at rest.
    source : str  where the table came from (a file name, for the record only).

    The first position is where the run starts: the line's static equilibrium is solved
    there. Times outside ``[0, times[-1]]`` are refused.
    """

    times: np.ndarray
    positions: np.ndarray
    interpolation: str = "linear"
    relative: bool = False
    source: str = ""

    kind = "table"

    def __post_init__(self):
        try:
            times = np.array(self.times, dtype=float)
            positions = np.array(self.positions, dtype=float)
        except (TypeError, ValueError):
            raise ConfigError("motion.times", self.times, "times and positions must be "
                                                          "numbers") from None
        if times.ndim != 1 or len(times) < 2 or not np.all(np.isfinite(times)):
            raise ConfigError("motion.times", self.times, "must be two or more finite times [s]")
        if times[0] != 0.0 or np.any(np.diff(times) <= 0):
            raise ConfigError("motion.times", f"{times[0]:g} .. {times[-1]:g} s",
                              "must start at 0 s and be strictly increasing")
        if positions.shape != (len(times), 3) or not np.all(np.isfinite(positions)):
            raise ConfigError("motion.positions", positions.shape,
                              f"must be {len(times)} rows of three finite numbers x, y, z [m]")
        if self.interpolation not in INTERPOLATIONS:
            raise ConfigError("motion.interpolation", self.interpolation,
                              f"must be one of {', '.join(INTERPOLATIONS)}")
        if self.interpolation == "cubic" and len(times) < 4:
            raise ConfigError("motion.times", len(times), "a cubic table needs 4 or more rows")
        for arr in (times, positions):
            arr.flags.writeable = False
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "positions", positions)
        object.__setattr__(self, "relative", bool(self.relative))

    @classmethod
    def from_csv(cls, path: str | Path, *, interpolation: str = "linear",
                 relative: bool = False) -> "MotionTable":
        """Read a table ``time, x, y, z`` [s, m] from a CSV file; a first line that is not
        numbers (a header) is skipped.

        Raises
        ------
        ConfigError  when the file is missing or its rows are not four numbers each.
        """
        path = Path(path)
        try:
            lines = path.read_text(encoding="utf-8").splitlines()
        except (OSError, UnicodeDecodeError) as exc:
            raise ConfigError("motion.file", str(path), f"a readable CSV file ({exc})") from None
        rows = []
        for number, line in enumerate(lines, start=1):
            if not line.strip():
                continue
            cells = [c.strip() for c in line.split(",")]
            try:
                values = [float(c) for c in cells]
            except ValueError:
                if not rows and number == 1:
                    continue                           # a header
                raise ConfigError(f"{path.name}:{number}", line, "must be four numbers "
                                                                  "time, x, y, z") from None
            if len(values) != 4:
                raise ConfigError(f"{path.name}:{number}", line, "must be four numbers "
                                                                  "time, x, y, z")
            rows.append(values)
        table = np.array(rows, dtype=float).reshape(-1, 4)
        return cls(table[:, 0], table[:, 1:], interpolation=interpolation, relative=relative,
                   source=str(path))

    @cached_property
    def _spline(self):
        from scipy.interpolate import CubicSpline

        return CubicSpline(self.times, self.positions, axis=0)

    def at(self, t: float, origin: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Interpolated position, velocity and acceleration at ``t`` [s]."""
        if not (0.0 <= t <= self.times[-1] * (1 + 1e-12)):
            raise ConfigError("motion", f"t = {t:g} s", f"the table covers 0 .. "
                                                        f"{self.times[-1]:g} s")
        if self.interpolation == "cubic":
            s = self._spline
            position, velocity, acceleration = s(t), s(t, 1), s(t, 2)
        else:
            j = min(max(int(np.searchsorted(self.times, t, side="left")), 1),
                    len(self.times) - 1)
            t0, t1 = self.times[j - 1], self.times[j]
            p0, p1 = self.positions[j - 1], self.positions[j]
            velocity = (p1 - p0) / (t1 - t0)
            position = p0 + (t - t0) * velocity
            acceleration = np.zeros(3)
        if self.relative:
            position = origin + position
        return position, velocity, acceleration

    def digest(self) -> str:
        """A short hash of the table's values (its identity in a case id)."""
        return array_digest(self.times, self.positions)

    def parameters(self) -> dict:
        return {"kind": self.kind, "source": self.source, "interpolation": self.interpolation,
                "relative": self.relative, "samples": len(self.times),
                "end": float(self.times[-1]), "digest": self.digest()}

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return (np.array_equal(self.times, other.times)
                and np.array_equal(self.positions, other.positions)
                and (self.interpolation, self.relative, self.source)
                == (other.interpolation, other.relative, other.source))

    def __hash__(self) -> int:
        return hash((self.digest(), self.interpolation, self.relative, self.source))

    def __reduce__(self):
        return type(self), (self.times, self.positions, self.interpolation, self.relative,
                            self.source)


#: The motion types a load case accepts.
MOTIONS = (Surge, Harmonic, MotionTable)
