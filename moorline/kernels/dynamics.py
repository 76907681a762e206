"""Python face of the compiled step: :func:`newton_step` takes and returns what
:func:`moorline.dynamics.step.newton_step` does."""
from __future__ import annotations

import numpy as np

from ..dynamics.schemes import Scheme
from ..dynamics.state import SimulatorState
from ..dynamics.step import StepOutcome, StepSettings
from .line import KernelLine


def _settings(settings: StepSettings) -> np.ndarray:
    damped = -1 if settings.damped_after is None else settings.damped_after
    return np.array([settings.tolerance, settings.max_iterations, settings.max_step, damped],
                    dtype=float)


def newton_step(line: KernelLine, scheme: Scheme, state: SimulatorState, t1: float,
                fairlead: tuple[np.ndarray, np.ndarray, np.ndarray],
                settings: StepSettings) -> StepOutcome:
    """One step by :func:`moorline.kernels.step.newton_step` (see the numpy reference
    :func:`moorline.dynamics.step.newton_step`)."""
    from .step import CONVERGED, newton_step as kernel
    n = len(state.positions)
    y1, v1, a1 = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
    soil1, node_force = np.empty((n - 1, 3)), np.empty((n, 3))
    tension, fraction = np.empty(n - 1), np.empty(n - 1)
    motion = np.array([fairlead[0], fairlead[1], fairlead[2]], dtype=float)
    coefficients = np.array([scheme.alpha_m, scheme.alpha_f, scheme.beta, scheme.gamma])
    status, iterations, residual, evaluations, factorisations = kernel(
        state.positions, state.velocities, state.accelerations, state.soil,
        t1 - state.time, motion, coefficients, _settings(settings), line.seg, line.node,
        line.par, line.cz, line.cvel, y1, v1, a1, soil1, node_force, tension, fraction)
    if status != CONVERGED:
        return StepOutcome(False, None, iterations, residual, evaluations, factorisations)
    return StepOutcome(True, SimulatorState(t1, y1, v1, a1, soil1), iterations, residual,
                       evaluations, factorisations, node_force, tension, fraction)
