"""Time-domain simulation of a mooring system along a pose path.

A :class:`SystemSimulator` holds one :class:`~moorline.dynamics.LineSimulator` per line and
advances them together: the fairlead of each line follows the body point it is fixed to,
``p_i(t) = r(t) + R(theta(t)) b_i``, with its velocity and acceleration from the pose's
(:func:`moorline.system.kinematics.body_point_motion`). The vessel load at the end of a
call is assembled as in the statics (:func:`moorline.system.results.system_result`). A
call that fails (a line out of reach or not converging) leaves every line where it was. The
state (every line's state and the pose) is saved and restored as the line simulator's;
steps after a restore repeat bit for bit.
"""
from __future__ import annotations

import io
import math
from dataclasses import dataclass

import numpy as np

from ..dynamics import LineSimulator
from ..dynamics.simulator import SimulatorState, SolverStats
from ..errors import ConfigError
from .compiled import compiled_lines
from .kinematics import body_point_motion_of, check_pose
from .model import MooringSystem
from .results import SystemResult, assembled, system_result


@dataclass
class SystemState:
    """Everything that carries over from one call to the next.

    Attributes
    ----------
    time : [s]
    pose, rate : (6,)  [m, rad], [m/s, rad/s]  the pose and its rate at ``time``.
    lines : tuple of SimulatorState  each line's solver state.
    """

    time: float
    pose: np.ndarray
    rate: np.ndarray
    lines: tuple[SimulatorState, ...]

    def copy(self) -> "SystemState":
        return SystemState(self.time, self.pose.copy(), self.rate.copy(),
                           tuple(state.copy() for state in self.lines))

    def to_bytes(self) -> bytes:
        """Serialise (numpy .npz of the arrays, exact)."""
        arrays = {"time": np.asarray(self.time), "pose": self.pose, "rate": self.rate,
                  "n_lines": np.asarray(len(self.lines))}
        for i, state in enumerate(self.lines):
            arrays[f"line{i}"] = np.frombuffer(state.to_bytes(), dtype=np.uint8)
        buf = io.BytesIO()
        np.savez(buf, **arrays)
        return buf.getvalue()

    @classmethod
    def from_bytes(cls, data: bytes) -> "SystemState":
        with np.load(io.BytesIO(data)) as arrays:
            lines = tuple(SimulatorState.from_bytes(arrays[f"line{i}"].tobytes())
                          for i in range(int(arrays["n_lines"])))
            return cls(float(arrays["time"]), arrays["pose"].copy(), arrays["rate"].copy(),
                       lines)


class _FairleadPaths:
    """The fairlead paths of all lines along one pose path, the pose evaluated once per
    time for all of them (``motion``: :func:`~moorline.system.kinematics.body_point_motion_of`
    the system's fairleads)."""

    __slots__ = ("_path", "_motion_of", "_time", "_pose", "_motion")

    def __init__(self, path, motion):
        self._path, self._motion_of = path, motion
        self._time = self._pose = self._motion = None

    def pose(self, t: float):
        """``path(t)``: the pose, its rate and acceleration."""
        if t != self._time:
            pose = self._path(t)
            self._motion = self._motion_of(*pose)
            self._time, self._pose = t, pose
        return self._pose

    def of_line(self, i: int):
        def path(t: float):
            if t != self._time:
                self.pose(t)
            position, velocity, acceleration = self._motion
            return position[i], velocity[i], acceleration[i]
        return path


#: Zero rate and acceleration (read, never written: the kinematics kernel and the line
#: simulators only read it, and the state keeps a copy).
_ZERO6 = np.zeros(6)
#: The types of a call's time the compiled path takes (others take the lines' own path,
#: which checks them).
_TIMES = (float, int, np.float64)


class SystemSimulator:
    """Dynamics of every line of a :class:`MooringSystem` under a prescribed pose.

    Parameters
    ----------
    system : MooringSystem
    **options : passed to each line's :class:`~moorline.dynamics.LineSimulator`
        (``dt_max``, ``scheme``, ``rho_inf``, ``tolerance``, ...).
    """

    def __init__(self, system: MooringSystem, **options):
        self.system = system
        self.lines = tuple(LineSimulator(line, **options) for line in system.lines)
        self.meshes = tuple(sim.mesh for sim in self.lines)
        self._motion = body_point_motion_of(system.fairleads, system.euler_order)
        # the compiled kinematics loaded (or compiled) here, not in the first step
        self._motion(system.neutral_pose, _ZERO6, _ZERO6)
        self._compiled = compiled_lines(self.lines, system.fairleads, system.euler_order)
        self._pose: np.ndarray | None = None
        self._rate = np.zeros(6)
        self._result: SystemResult | None = None

    # ---------------------------------------------------------------- public API
    def initialise(self, pose=None, *, time: float = 0.0) -> SystemResult:
        """Start at rest from the static equilibrium at ``pose`` (default neutral)."""
        pose = self.system.neutral_pose.copy() if pose is None else check_pose(pose)
        points = self.system.fairlead_positions(pose)
        results = [sim.initialise(point, time=time) for sim, point in zip(self.lines, points)]
        self._pose, self._rate = pose, np.zeros(6)
        self._result = system_result(self.system, self.meshes, pose, results, time=time)
        return self._result

    @property
    def result(self) -> SystemResult:
        """The result of the last call."""
        self._require_started()
        return self._result

    @property
    def time(self) -> float:
        self._require_started()
        return self.lines[0].state.time

    @property
    def stats(self) -> SolverStats:
        """The work of all lines since :meth:`initialise`, summed."""
        total = SolverStats()
        for sim in self.lines:
            total = total + sim.stats
        return total

    def get_state(self) -> SystemState:
        """A deep copy of the complete state."""
        self._require_started()
        return SystemState(self.time, self._pose.copy(), self._rate.copy(),
                           tuple(sim.get_state() for sim in self.lines))

    def set_state(self, state: SystemState) -> SystemResult:
        """Restore a state from :meth:`get_state`; later steps repeat bit for bit."""
        if len(state.lines) != len(self.lines):
            raise ValueError(f"state has {len(state.lines)} lines; this system has "
                             f"{len(self.lines)}")
        results = [sim.set_state(line) for sim, line in zip(self.lines, state.lines)]
        self._pose, self._rate = state.pose.copy(), state.rate.copy()
        self._result = system_result(self.system, self.meshes, self._pose, results,
                                     time=state.time)
        return self._result

    def advance(self, time: float, pose, rate=None) -> SystemResult:
        """Advance to ``time`` with the vessel arriving at ``pose``.

        Each fairlead moves linearly from its last position, or, when the pose's ``rate``
        (6,) [m/s, rad/s] at ``time`` is given, along the cubic Hermite path matching the
        fairlead velocities of the previous call's end and of this one's.
        """
        self._require_started()
        pose = check_pose(pose)
        rate = _ZERO6 if rate is None else check_pose(rate, "rate")
        compiled = self._compiled
        if compiled is not None and type(time) in _TIMES and math.isfinite(time) \
                and time > self.lines[0].state.time and compiled.applies():
            loads = compiled.to(float(time), pose, rate, rate is _ZERO6)
            if loads is not None:
                return self._assemble(time, pose, rate, *loads)
        points, velocities, _ = self._motion(pose, rate, _ZERO6)
        states = tuple(sim.state for sim in self.lines)     # to go back to (see checkpoint)
        results = []
        try:
            if rate is _ZERO6:
                for sim, point in zip(self.lines, points):
                    results.append(sim.advance(time, point))
            else:
                for sim, point, velocity in zip(self.lines, points, velocities):
                    results.append(sim.advance(time, point, velocity))
        except ConfigError as exc:
            self._roll_back(states)
            raise ConfigError(f"pose {np.round(pose, 6).tolist()}: "
                              f"lines[{len(results)}].{exc.field}", exc.value,
                              exc.allowed) from None
        except BaseException:
            self._roll_back(states)
            raise
        return self._finish(time, pose, rate, results)

    def advance_path(self, time: float, path) -> SystemResult:
        """Advance to ``time`` with the pose following ``path(t) -> (pose, rate,
        acceleration)`` (each (6,), SI), every line along its body point's exact path.

        Raises
        ------
        ConfigError  if the path takes a fairlead out of its line's reach.
        ConvergenceError  if a line's step fails.
        """
        self._require_started()
        lines = self.lines
        start = lines[0].state.time
        if not (math.isfinite(time) and time > start):
            raise ValueError(f"time {time!r} must be finite and later than {start!r}")
        compiled = self._compiled
        if compiled is not None and compiled.applies():
            done = compiled.along(time, path)
            if done is not None:
                force, moment, (pose, rate, _) = done
                return self._assemble(time, pose, rate, force, moment)
        states = tuple(sim.state for sim in lines)     # to go back to (see checkpoint)
        paths = _FairleadPaths(path, self._motion)
        results = []
        try:
            for i, sim in enumerate(lines):
                results.append(sim.advance_path(time, paths.of_line(i)))
        except ConfigError as exc:
            self._roll_back(states)
            raise ConfigError(f"lines[{i}].{exc.field}", exc.value, exc.allowed) from None
        except BaseException:
            self._roll_back(states)
            raise
        pose, rate, _ = paths.pose(time)
        return self._finish(time, pose, rate, results)

    # ---------------------------------------------------------------- internals
    def checkpoint(self) -> SystemState:
        """The present state, cheaply, to go back to with :meth:`set_state` if a later call
        fails (an FMU's before each step): the lines' states themselves, not copies (a line
        simulator never writes into a state it has made; ``set_state`` copies them when it
        restores); the pose arrays are replaced, never written. The caller must not write
        into it (:meth:`get_state` gives a copy of one's own)."""
        return SystemState(self.time, self._pose, self._rate,
                           tuple(sim.state for sim in self.lines))

    def _roll_back(self, states) -> None:
        """Back to the lines' ``states`` taken at the start of a failed call (as
        :meth:`checkpoint`, made only when a call fails)."""
        self.set_state(SystemState(states[0].time, self._pose, self._rate, states))

    def _finish(self, time, pose, rate, results) -> SystemResult:
        self._pose, self._rate = np.array(pose, dtype=float), np.array(rate, dtype=float)
        self._result = system_result(self.system, self.meshes, self._pose, results, time=time)
        return self._result

    def _assemble(self, time, pose, rate, force, moment) -> SystemResult:
        """:meth:`_finish` of a compiled call of all lines (:mod:`.compiled`), which hands
        the force and moment over."""
        self._pose, self._rate = np.array(pose, dtype=float), np.array(rate, dtype=float)
        self._result = assembled(self.system, self.meshes, self._pose.copy(),
                                 [sim._result for sim in self.lines], force, moment, time=time)
        return self._result

    def _require_started(self) -> None:
        if self._pose is None:
            raise RuntimeError("call initialise() first")
