"""Python face of the compiled steps: :class:`CompiledStepper` solves one step as
:func:`moorline.dynamics.step.newton_step` does (the same arguments and outcome), and all
the equal steps of an ``advance`` in one compiled call (:meth:`CompiledStepper.advance`).

The states it returns are views of one packed array per call (positions, velocities,
accelerations and soil forces, :func:`moorline.kernels.step.advance_steps`), fresh each
call: no later step writes into them. The workspace is the stepper's and is reused.
"""
from __future__ import annotations

import numpy as np

from ..dynamics.schemes import Scheme
from ..dynamics.state import SimulatorState
from ..dynamics.step import StepOutcome, StepSettings
from ..results import compiled_result
from . import step as _kernels              # looked up per call: a test may stub its entries
from .line import KernelLine, kernel_array


class CompiledStepper:
    """Steps by :func:`moorline.kernels.step.advance_steps` (as the numpy reference
    :func:`moorline.dynamics.step.newton_step`, called with the same arguments but the
    assembler), with the packed scheme and settings of each (scheme, settings) met and a
    workspace of its own."""

    def __init__(self, line: KernelLine):
        self.line = line
        self.nodes = len(line.node)
        self._packed: dict = {}
        self._workspace = _kernels.workspace(self.nodes)
        self._warm()

    def _warm(self) -> None:
        """Call the compiled advance once with no steps, so that numba loads (or compiles)
        its entry for calls from Python here, not in the first step."""
        n, line = self.nodes, self.line
        state = np.zeros((4 * n - 1, 3))
        _kernels.advance_steps(state, np.zeros(1), np.zeros((1, 3, 3)), np.zeros(4),
                               np.zeros(4), line.seg, line.node, line.par, line.cz, line.cvel,
                               state.copy(), np.zeros((n, 3)), np.zeros(n - 1),
                               np.zeros(n - 1), *self._workspace)

    def _pack(self, scheme: Scheme, settings: StepSettings) -> tuple[np.ndarray, np.ndarray]:
        key = (id(scheme), id(settings))         # hashing the dataclasses costs microseconds
        packed = self._packed.get(key)
        if packed is None or packed[2] is not scheme or packed[3] is not settings:
            damped = -1 if settings.damped_after is None else settings.damped_after
            packed = (np.array([scheme.alpha_m, scheme.alpha_f, scheme.beta, scheme.gamma]),
                      np.array([settings.tolerance, settings.max_iterations,
                                settings.max_step, damped], dtype=float), scheme, settings)
            self._packed[key] = packed
        return packed[0], packed[1]

    def packed_state(self, state: SimulatorState) -> np.ndarray:
        """``state`` as the (4 n - 1, 3) array the kernel takes (the one it came in when
        a compiled step made it, :meth:`SimulatorState.packed`, else a packed copy)."""
        packed = state.packed()
        if packed is not None:
            return packed
        return kernel_array(np.concatenate((state.positions, state.velocities,
                                            state.accelerations, state.soil)))

    @staticmethod
    def unpacked(time: float, packed: np.ndarray, step: float = 0.0,
                 error: float = 1.0) -> SimulatorState:
        """The state at ``time`` of a packed array, with the controller fields given."""
        return SimulatorState.on_rows(time, packed, step, error)

    def advance(self, scheme: Scheme, state: SimulatorState, times: list[float],
                motions: np.ndarray, settings: StepSettings, keep: bool = True):
        """Steps from ``state`` (at ``times[0]``) to ``times[1]``, ... ``times[-1]``,
        ``motions[k]`` (3, 3) the fairlead's position, velocity and acceleration at the
        end of step k.

        Returns (converged, steps done, the state after them (at ``times[done]``; the
        controller fields of ``state`` when ``keep``, else none), iterations, residual,
        evaluations,
        factorisations, node force, tension, embedded fraction (of the last step)).
        """
        line = self.line
        n = self.nodes
        coefficients, packed = self._pack(scheme, settings)
        out = np.empty((4 * n - 1, 3))
        node_force, lines = np.empty((n, 3)), np.empty((2, n - 1))
        (status, done, iterations, residual, evaluations,
         factorisations) = _kernels.advance_steps(
            self.packed_state(state), np.array(times), motions, coefficients, packed,
            line.seg, line.node, line.par, line.cz, line.cvel, out, node_force, lines[0],
            lines[1], *self._workspace)
        new = (self.unpacked(times[done], out, state.step, state.error) if keep
               else self.unpacked(times[done], out))
        return (status == _kernels.CONVERGED, done, new, iterations, residual, evaluations,
                factorisations, node_force, lines[0], lines[1])

    def __call__(self, scheme: Scheme, state: SimulatorState, t1: float,
                 fairlead: tuple[np.ndarray, np.ndarray, np.ndarray],
                 settings: StepSettings) -> StepOutcome:
        motion = np.empty((1, 3, 3))
        motion[0, 0], motion[0, 1], motion[0, 2] = fairlead
        (converged, _, new, iterations, residual, evaluations, factorisations, node_force,
         tension, fraction) = self.advance(scheme, state, [state.time, t1], motion, settings,
                                           keep=False)
        if not converged:
            return StepOutcome(False, None, iterations, residual, evaluations, factorisations)
        return StepOutcome(True, new, iterations, residual, evaluations, factorisations,
                           node_force, tension, fraction)


class CompiledAdvance:
    """:meth:`LineSimulator.advance_path` and :meth:`~LineSimulator.advance` with equal
    steps in one call of :mod:`moorline.kernels.advance` (the path's motion and the reach
    check compiled too), from the simulator's state to its new state and result (the
    same values, bit for bit, as its step-by-step path: ``tests/test_kernels.py``).

    A call it cannot make (a path it does not know, an end point out of reach, bad
    inputs) returns None having changed nothing: the simulator then takes its Python
    path, which says what is wrong. A step that does not converge goes on in the
    simulator's retry loop (:meth:`LineSimulator._after_failure`).
    """

    def __init__(self, stepper: CompiledStepper, model):
        from . import advance
        from .paths import reach_of
        self._kernels = advance
        self.stepper = stepper
        self.nodes = n = stepper.nodes
        self._rows = advance.out_rows(n)
        r = 4 * n - 1                             # out's rows: the state, then the result's
        self._state_rows = slice(0, r)
        self._result_rows = (slice(0, n), slice(r, r + n), slice(r + n, r + 2 * n),
                             slice(r + 2 * n, r + 3 * n), r + 3 * n, r + 3 * n + 1,
                             r + 3 * n + 2, r + 3 * n + 3)
        self._model = model
        self._reach = reach_of(model)
        self._fixed: tuple = (None, None, None, None)
        self._path: tuple = (None, None)
        self._scratch = advance.scratch_for(8)
        line = stepper.line
        advance.warm((line.seg, line.node, line.par, line.cz, line.cvel), stepper._workspace)

    def prepare(self, sim) -> None:
        """What a simulator's first call would do otherwise (made when it is built): its
        ``fixed`` (:meth:`_fixed_of`), and the workspace's memory written once, so that
        the first step does not fault its pages in (tens of microseconds on a short
        line; nothing in the workspace carries over from one step to the next)."""
        self._fixed_of(sim)
        for array in self.stepper._workspace:
            array.fill(0)

    def _fixed_of(self, sim) -> np.ndarray:
        """``fixed`` (:func:`moorline.kernels.advance.pack_fixed`) for the simulator's
        scheme and settings (made again when one of them is rebound)."""
        scheme, settings, model, fixed = self._fixed
        if scheme is sim.scheme and settings is sim._settings[0] and model is sim.model:
            return fixed
        from .paths import reach_of
        if sim.model is not self._model:
            self._model, self._reach = sim.model, reach_of(sim.model)
        coefficients, packed = self.stepper._pack(sim.scheme, sim._settings[0])
        line = self.stepper.line
        fixed = self._kernels.pack_fixed((line.seg, line.node, line.par, line.cz, line.cvel),
                                         coefficients, packed, self._reach)
        self._fixed = (sim.scheme, sim._settings[0], sim.model, fixed)
        return fixed

    def along(self, sim, state: SimulatorState, time: float, path):
        """``sim.advance_path(time, path)`` (None: not made, see the class)."""
        known, packed = self._path
        if path is not known:
            from .paths import pack_path
            packed = pack_path(path)
            self._path = (path, packed)        # held: its id is not reused meanwhile
        if packed is None or type(state.time) is not float:
            return None
        return self._advance(sim, state, time, self._kernels.along_path, (packed,), path)

    def to_point(self, sim, state: SimulatorState, time: float, target, velocity,
                 linear: bool):
        """``sim.advance(time, target, velocity)`` (``linear``: no velocity given), the
        target and velocity three floats each (None: not made, see the class)."""
        if type(state.time) is not float:
            return None
        x, y, z = target
        vx, vy, vz = velocity
        return self._advance(sim, state, time, self._kernels.to_point,
                             (x, y, z, vx, vy, vz, linear), None)

    def _advance(self, sim, state: SimulatorState, time: float, entry, inputs: tuple, path):
        """The call of ``entry`` (:func:`moorline.kernels.advance.along_path` or
        ``to_point``, ``inputs`` its arguments after ``dt_max``; ``path`` the Python path
        its retries follow, None: the Hermite path of ``to_point``'s inputs)."""
        stepper = self.stepper
        out = np.empty((self._rows, 3))
        lines = np.empty((self._kernels.LINE_ROWS, self.nodes - 1))
        while True:
            outcome = entry(stepper.packed_state(state), state.time, time, float(sim.dt_max),
                            *inputs, self._fixed_of(sim), out, lines, self._scratch,
                            *stepper._workspace)
            if outcome[0] != self._kernels.MORE_STEPS:
                break
            self._scratch = self._kernels.scratch_for(outcome[1])
        if outcome[0] == _kernels.CONVERGED:
            return self._adopt(sim, state, time, out, lines, outcome)
        if outcome[0] == self._kernels.REFUSED:
            return None
        if path is None:                              # the retries need it in Python
            from ..dynamics.paths import FairleadPath
            start, p0, p1 = state.time, state.positions[-1], np.array(inputs[:3])
            path = (FairleadPath.linear(start, time, p0, p1) if inputs[6] else
                    FairleadPath(start, time, p0, p1, state.velocities[-1].copy(),
                                 np.array(inputs[3:6])))
        return sim._after_failure(state, time, path, path(time), out[:4 * self.nodes - 1],
                                  outcome)

    def _adopt(self, sim, state: SimulatorState, time: float, out: np.ndarray,
               lines: np.ndarray, outcome):
        """The simulator's new state and result after a call that reached ``time`` (the
        result's arrays made when first read, :func:`_result_views`)."""
        (_, done, iterations, residual, evaluations, factorisations, fairlead_tension,
         anchor_tension, tdp_tension, embedded, embedded_unstretched) = outcome
        stats = sim.stats
        stats.evaluations += evaluations
        stats.factorisations += factorisations
        stats.took((time - state.time) / done, done)
        sim._state = SimulatorState.on_rows(time, out[self._state_rows], state.step,
                                            state.error)
        sim._result = result = compiled_result(
            (_result_views, out, lines, self._result_rows, sim._unstretched, sim._mudline),
            iterations, residual, time, fairlead_tension, anchor_tension, tdp_tension,
            embedded, embedded_unstretched)
        return result


def _result_views(out: np.ndarray, lines: np.ndarray, rows: tuple, unstretched: np.ndarray,
                  mudline: float):
    """The arrays of a result of :meth:`CompiledAdvance._adopt` from the call's ``out``
    and ``lines`` (:mod:`moorline.kernels.advance`; ``rows`` its slices of the state's
    positions, the result's positions and velocities and the node forces, and its rows of
    the two end forces, the touchdown point and the force there): the fields it gives
    (its segment lengths for the embedded lengths among them) and the arguments of
    :func:`moorline.results._derived`."""
    positions, own_positions, own_velocities, node_force, fairlead, anchor, tdp, force = rows
    return ({"positions": out[own_positions], "velocities": out[own_velocities],
             "segment_tension": lines[2], "fairlead_force": out[fairlead],
             "anchor_force": out[anchor], "tdp_position": out[tdp], "tdp_force": out[force],
             "_length": lines[3]},
            (out[positions], lines[0], out[node_force], lines[1], unstretched, mudline))
