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

    @classmethod
    def on_rows(cls, time: float, packed: np.ndarray, step: float = 0.0,
                error: float = 1.0) -> "SimulatorState":
        """The state whose arrays are the rows of ``packed`` ((4 n - 1, 3): the positions,
        velocities and accelerations of n nodes, then the soil forces, as the compiled
        steps write it, :mod:`moorline.kernels.dynamics`), made when one of them is first
        read (a time loop that reads none makes none)."""
        state = cls.__new__(cls)
        own = state.__dict__                # item by item: the quickest (a step's end)
        own["time"], own["step"], own["error"], own["_packed"] = time, step, error, packed
        return state

    def packed(self) -> np.ndarray | None:
        """The array of :meth:`on_rows` this state's arrays are rows of (writing into
        them writes into it); None for a state made otherwise, or once one of its arrays
        has been rebound."""
        own = self.__dict__
        packed = own.get("_packed")
        if packed is None:
            return None
        made = own.get("_made")
        if made is None:
            return packed if own.keys().isdisjoint(_ARRAYS) else None
        return packed if all(own[k] is v for k, v in zip(_ARRAYS, made)) else None

    def _rows(self, name: str) -> np.ndarray:
        """An array of a state of :meth:`on_rows` read first (through :class:`_Rows`):
        all four views made (an array rebound before stays)."""
        own = self.__dict__
        packed = own.get("_packed")
        if packed is None or "_made" in own:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        n = (packed.shape[0] + 1) // 4
        made = own["_made"] = (packed[:n], packed[n:2 * n], packed[2 * n:3 * n],
                               packed[3 * n:])
        for key, view in zip(_ARRAYS, made):
            own.setdefault(key, view)
        return own[name]

    def __getstate__(self) -> dict:
        """Its fields (a pickle holds the arrays, not the rows they were made on)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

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


class _Rows:
    """An array field of :class:`SimulatorState` on the class: a non-data descriptor, so
    the instance's own value is read directly, and this only while a state of
    :meth:`SimulatorState.on_rows` has made none of its views."""

    __slots__ = ("name",)

    def __init__(self, name: str):
        self.name = name

    def __get__(self, state, owner=None):
        if state is None:
            raise AttributeError(self.name)
        return state._rows(self.name)


#: The array fields of a state, in the order of the rows of :meth:`SimulatorState.on_rows`.
_ARRAYS = ("positions", "velocities", "accelerations", "soil")
for _name in _ARRAYS:
    setattr(SimulatorState, _name, _Rows(_name))
del _name
