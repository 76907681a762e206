"""What carries over from one time step of the dynamics to the next."""
from __future__ import annotations

import io
from dataclasses import dataclass, fields

import numpy as np


@dataclass
class SimulatorState:
    """Everything that carries over from one step to the next.

    Attributes
    ----------
    time : [s]
    positions, velocities, accelerations : (n_nodes, 3)  [m], [m/s], [m/s^2]
    soil : (n_seg, 3)  [N]  segment soil forces (the sliders' state; zeros without soil).
    step : [s]  the step error control proposes next (:mod:`moorline.dynamics.control`;
        0: none yet, the first step is ``dt_max``).
    error : the scaled error of the last accepted step (the PI controller's history; 1
        before the first).
    """

    time: float
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    soil: np.ndarray
    step: float = 0.0
    error: float = 1.0

    def copy(self) -> "SimulatorState":
        return SimulatorState(self.time, self.positions.copy(), self.velocities.copy(),
                              self.accelerations.copy(), self.soil.copy(), self.step,
                              self.error)

    def to_bytes(self) -> bytes:
        """Serialise (numpy .npz, exact)."""
        buf = io.BytesIO()
        np.savez(buf, **{f.name: np.asarray(getattr(self, f.name)) for f in fields(self)})
        return buf.getvalue()

    @classmethod
    def from_bytes(cls, data: bytes) -> "SimulatorState":
        with np.load(io.BytesIO(data)) as arrays:
            values = {f.name: arrays[f.name].copy() for f in fields(cls)
                      if f.name in arrays.files}     # a state saved before error control
        for name in ("time", "step", "error"):
            if name in values:
                values[name] = float(values[name])
        return cls(**values)
