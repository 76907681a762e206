"""The water's motion where the loads need it: the environment seam of the force assembler.

Morison's equation (Eq. 5-6) needs the fluid velocity and acceleration at the segment
midpoints. A :class:`FluidKinematics` answers both for given points and time; today's
environment is a steady current (:class:`SteadyCurrent`), and a wave model plugs in by
implementing the same two methods.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..model import Current


class FluidKinematics(Protocol):
    """Fluid velocity [m/s] and acceleration [m/s^2] at points (n, 3) [m] and time [s]."""

    #: True when the acceleration is identically zero (no Froude-Krylov load to evaluate).
    steady: bool

    def velocity(self, points: np.ndarray, time: float) -> np.ndarray: ...

    def acceleration(self, points: np.ndarray, time: float) -> np.ndarray: ...


@dataclass(frozen=True)
class SteadyCurrent:
    """A current profile constant in time (``None``: still water)."""

    current: Current | None = None
    steady: bool = True

    def velocity(self, points: np.ndarray, time: float) -> np.ndarray:
        """The profile's velocity at the heights of ``points`` (time-independent)."""
        if self.current is None:
            return np.zeros((len(points), 3))
        return self.current.at(points[:, 2])

    def acceleration(self, points: np.ndarray, time: float) -> np.ndarray:
        """Zero: a steady current does not accelerate."""
        return np.zeros((len(points), 3))
