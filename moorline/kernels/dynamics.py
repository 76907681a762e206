"""Python face of the compiled step: :func:`newton_step` takes and returns what
:func:`moorline.dynamics.step.newton_step` does."""
from __future__ import annotations

import numpy as np

from ..dynamics.schemes import Scheme
from ..dynamics.state import SimulatorState
from ..dynamics.step import StepOutcome, StepSettings
from .line import KernelLine, kernel_array


class CompiledStepper:
    """One step by :func:`moorline.kernels.step.newton_step` (as the numpy reference
    :func:`moorline.dynamics.step.newton_step`, called with the same arguments but the
    assembler), keeping the packed scheme and settings of the last call."""

    def __init__(self, line: KernelLine):
        self.line = line
        self._packed: dict = {}

    def _pack(self, scheme: Scheme, settings: StepSettings) -> tuple[np.ndarray, np.ndarray]:
        key = (scheme, settings)
        packed = self._packed.get(key)
        if packed is None:
            damped = -1 if settings.damped_after is None else settings.damped_after
            packed = (np.array([scheme.alpha_m, scheme.alpha_f, scheme.beta, scheme.gamma]),
                      np.array([settings.tolerance, settings.max_iterations,
                                settings.max_step, damped], dtype=float))
            self._packed[key] = packed
        return packed

    def __call__(self, scheme: Scheme, state: SimulatorState, t1: float,
                 fairlead: tuple[np.ndarray, np.ndarray, np.ndarray],
                 settings: StepSettings) -> StepOutcome:
        from .step import CONVERGED, newton_step as kernel
        line = self.line
        n = len(state.positions)
        y1, v1, a1 = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
        soil1, node_force = np.empty((n - 1, 3)), np.empty((n, 3))
        tension, fraction = np.empty(n - 1), np.empty(n - 1)
        motion = np.empty((3, 3))
        motion[0], motion[1], motion[2] = fairlead
        coefficients, packed = self._pack(scheme, settings)
        status, iterations, residual, evaluations, factorisations = kernel(
            kernel_array(state.positions), kernel_array(state.velocities),
            kernel_array(state.accelerations), kernel_array(state.soil),
            t1 - state.time, motion, coefficients, packed, line.seg, line.node, line.par,
            line.cz, line.cvel, y1, v1, a1, soil1, node_force, tension, fraction)
        if status != CONVERGED:
            return StepOutcome(False, None, iterations, residual, evaluations, factorisations)
        return StepOutcome(True, SimulatorState(t1, y1, v1, a1, soil1), iterations, residual,
                           evaluations, factorisations, node_force, tension, fraction)
