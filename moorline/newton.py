"""The damped Newton step of the static solver.

Deuflhard's natural monotonicity test (Deuflhard, *Newton Methods for Nonlinear Problems*,
2004, Sec. 3.3): the Newton correction ``dy = -J^-1 F(y)`` is taken at a fraction ``lam``
when the simplified correction there, ``J^-1 F(y + lam dy)`` with the same factorised J, is
shorter than ``(1 - lam/4) |dy|``. Measured in metres, the test is unaffected by the stiff
axial springs of a mooring line, which make the raw force residual a poor guide: a rotation
of a short chain segment by a few centimetres changes its tension by meganewtons.

The dynamic solver takes plain Newton steps: there the mass term keeps the iteration in its
basin, and the damping measured slower (linear) convergence through snap events. Each
correction is solved with the segments that go slack or taut in their new state
(:meth:`moorline.dynamics.LineSimulator._correction`); a step that still fails is retried
with substeps, whose corrections are damped by this test after a few plain iterations.
"""
from __future__ import annotations

from typing import Callable, TypeVar

import numpy as np

from .banded import BlockTridiagonal, banded_solver

State = TypeVar("State")

#: Smallest damping factor tried before a step is taken anyway.
MIN_DAMPING = 1e-4


def damped_step(evaluate: Callable[[np.ndarray], State], residual: Callable[[State], np.ndarray],
                y: np.ndarray, state: State, jacobian: BlockTridiagonal, *, max_step: float,
                damping: float = 1.0) -> tuple[np.ndarray, State, float]:
    """One damped Newton step on the interior nodes of ``y`` (n_nodes, 3).

    Parameters
    ----------
    evaluate : y -> state  everything at positions y (forces, residual, ...).
    residual : state -> ndarray (n_nodes - 2, 3)  [N]  the interior force residual F.
    state : the evaluation at ``y``; ``jacobian`` its dF/dy (whole line).
    max_step : [m]  cap on any node's move.
    damping : first fraction tried (the last accepted one, grown, is a good guess).

    Returns
    -------
    (y_new, state_new, lam)
    """
    solve = factorised(jacobian)
    step = np.zeros_like(y)
    step[1:-1] = solve(-residual(state))
    longest = float(np.max(np.linalg.norm(step, axis=1)))
    if longest > max_step:
        step *= max_step / longest
    size = np.linalg.norm(step)
    lam = damping
    while True:
        trial = y + lam * step
        trial_state = evaluate(trial)
        correction = np.linalg.norm(solve(-residual(trial_state)))
        if correction <= (1.0 - 0.25 * lam) * size or lam <= MIN_DAMPING:
            return trial, trial_state, lam
        lam = max(0.5 * lam, MIN_DAMPING)


def factorised(jacobian: BlockTridiagonal):
    """A solver ``rhs -> J^-1 rhs`` for the interior nodes, factorised once; directions with
    no stiffness (slack segments in statics) get a small diagonal floor."""
    diag = np.einsum("nii->ni", jacobian.diag)
    floor = 1e-9 * float(np.max(np.abs(diag))) if diag.size else 1.0
    weak = np.abs(diag) < floor
    if np.any(weak):
        jacobian = BlockTridiagonal(jacobian.diag.copy(), jacobian.upper, jacobian.lower)
        idx = np.nonzero(weak)
        jacobian.diag[idx[0], idx[1], idx[1]] -= floor
    return banded_solver(jacobian)
