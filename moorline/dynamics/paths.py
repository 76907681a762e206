"""Fairlead paths within one call of :meth:`LineSimulator.advance`."""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np


@dataclass(frozen=True)
class FairleadPath:
    """Cubic Hermite motion from (t0, p0, v0) to (t1, p1, v1); linear when the velocities are
    the chord's. Returns position, velocity and acceleration at time t."""

    t0: float
    t1: float
    p0: np.ndarray
    p1: np.ndarray
    v0: np.ndarray
    v1: np.ndarray

    @classmethod
    def linear(cls, t0: float, t1: float, p0: np.ndarray, p1: np.ndarray) -> "FairleadPath":
        v = (p1 - p0) / (t1 - t0)
        return cls(t0, t1, p0, p1, v, v)

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        h = self.t1 - self.t0
        s = (t - self.t0) / h
        # Hermite basis and its derivatives in s
        h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
        d00, d10, d01, d11 = 6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s
        a00, a10, a01, a11 = 12 * s - 6, 6 * s - 4, -12 * s + 6, 6 * s - 2
        h2 = h**2
        position, velocity, acceleration = [], [], []
        # component by component in floats: numpy's elementwise arithmetic, in the same
        # order, without its per-call overhead on 3-vectors (a path is evaluated per step)
        for p0, p1, v0, v1 in zip(*self._rows):
            m0, m1 = v0 * h, v1 * h
            position.append(h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1)
            velocity.append((d00 * p0 + d10 * m0 + d01 * p1 + d11 * m1) / h)
            acceleration.append((a00 * p0 + a10 * m0 + a01 * p1 + a11 * m1) / h2)
        return np.array(position), np.array(velocity), np.array(acceleration)

    @cached_property
    def _rows(self) -> tuple[list[float], ...]:
        """p0, p1, v0, v1 as lists of floats (made once)."""
        return tuple(np.asarray(v, dtype=float).tolist() for v in (self.p0, self.p1,
                                                                   self.v0, self.v1))
