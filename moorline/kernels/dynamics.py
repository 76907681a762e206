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
        self._last: tuple[SimulatorState | None, np.ndarray | None] = (None, None)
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
        this stepper made it, else a packed copy)."""
        last, packed = self._last
        if state is last:
            return packed
        return kernel_array(np.concatenate((state.positions, state.velocities,
                                            state.accelerations, state.soil)))

    def unpacked(self, time: float, packed: np.ndarray, step: float = 0.0,
                 error: float = 1.0) -> SimulatorState:
        """The state at ``time`` of a packed array, with the controller fields given."""
        n = self.nodes
        state = SimulatorState(time, packed[:n], packed[n:2 * n], packed[2 * n:3 * n],
                               packed[3 * n:], step, error)
        self._last = (state, packed)
        return state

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
