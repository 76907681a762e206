"""Fairlead paths within one call of :meth:`LineSimulator.advance`."""
from __future__ import annotations

from dataclasses import dataclass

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
        m0, m1 = self.v0 * h, self.v1 * h
        # Hermite basis and its derivatives in s
        h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
        position = h00 * self.p0 + h10 * m0 + h01 * self.p1 + h11 * m1
        d00, d10, d01, d11 = 6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s
        velocity = (d00 * self.p0 + d10 * m0 + d01 * self.p1 + d11 * m1) / h
        a00, a10, a01, a11 = 12 * s - 6, 6 * s - 4, -12 * s + 6, 6 * s - 2
        acceleration = (a00 * self.p0 + a10 * m0 + a01 * self.p1 + a11 * m1) / h**2
        return position, velocity, acceleration
