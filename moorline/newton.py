"""Newton-Raphson policy shared by the statics and the dynamics: when a state has converged,
how a correction is damped, and when one undoes the last.

Convergence: the largest interior nodal force residual at most ``tolerance`` times
:func:`force_scale` (the largest segment tension, at least the heaviest segment's weight).

Damping: Deuflhard's natural monotonicity test (Deuflhard, *Newton Methods for Nonlinear
Problems*, 2004, Sec. 3.3): the Newton correction ``dy = -J^-1 F(y)`` is taken at a fraction
``lam`` when the simplified correction there, ``J^-1 F(y + lam dy)`` with the same factorised
J, is shorter than ``(1 - lam/4) |dy|``. Measured in metres, the test is unaffected by the
stiff axial springs of a mooring line, which make the raw force residual a poor guide: a
rotation of a short chain segment by a few centimetres changes its tension by meganewtons.

The dynamic solver takes plain Newton steps: there the mass term keeps the iteration in its
basin, and the damping measured slower (linear) convergence through snap events. Each
correction is solved with the segments that go slack or taut in their new state
(:func:`moorline.dynamics.step.active_set_correction`); a step that still fails is retried
with substeps, whose corrections are damped by this test after a few plain iterations.
"""
from __future__ import annotations

from typing import Callable, TypeVar

import numpy as np

from .banded import BlockTridiagonal, banded_solver
from .mesh import Mesh

State = TypeVar("State")

#: Default convergence tolerance: largest nodal residual / largest segment tension.
TOLERANCE = 1e-6
#: Longest node move of one Newton correction, as a fraction of a segment length.
MAX_STEP = 0.5
#: Smallest damping factor tried before a step is taken anyway.
MIN_DAMPING = 1e-4
#: Cosine between two corrections below which the second undoes the first.
REVERSAL_COSINE = -0.99


def force_scale(mesh: Mesh, tension: np.ndarray) -> float:
    """Force against which residuals are judged [N]: the largest tension, at least the
    weight of the heaviest segment (a line with no tension still has to carry itself)."""
    return max(float(tension.max()), mesh.heaviest_segment_weight, 1.0)


def largest_residual(residual: np.ndarray) -> float:
    """The largest absolute entry of an interior residual [N] (0 for a line of one segment)."""
    return float(np.max(np.abs(residual))) if len(residual) else 0.0


def has_converged(res_max: float, mesh: Mesh, tension: np.ndarray, tolerance: float) -> bool:
    """Whether a largest residual ``res_max`` [N] meets the tolerance (module docstring)."""
    return res_max <= tolerance * force_scale(mesh, tension)


def reverses(step: np.ndarray, previous: np.ndarray) -> bool:
    """Whether a Newton correction undoes the previous one (cosine below -0.99).

    Where a node sits between segments at their unstretched length, Newton can jump back and
    forth between two points, each segment slack at one and taut at the other; half the
    correction lands between them (measured: the paper's Case D cut into 144 segments, with
    a damping ratio of 0.5, otherwise fails at 26.2 s of the 6 m / 10 s surge).
    """
    dot = float(np.vdot(step, previous))
    return dot < REVERSAL_COSINE * float(np.linalg.norm(step) * np.linalg.norm(previous))


def damped_step(evaluate: Callable[[np.ndarray], State], residual: Callable[[State], np.ndarray],
                y: np.ndarray, state: State, jacobian: BlockTridiagonal, *, max_step: float,
                damping: float = 1.0) -> tuple[np.ndarray, State, float, int]:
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
    (y_new, state_new, lam, evaluations)  ``evaluations``: calls of ``evaluate`` made.
    """
    solve = factorised(jacobian)
    step = np.zeros_like(y)
    step[1:-1] = solve(-residual(state))
    longest = float(np.max(np.linalg.norm(step, axis=1)))
    if longest > max_step:
        step *= max_step / longest
    size = np.linalg.norm(step)
    lam = damping
    evaluations = 0
    while True:
        trial = y + lam * step
        trial_state = evaluate(trial)
        evaluations += 1
        correction = np.linalg.norm(solve(-residual(trial_state)))
        if correction <= (1.0 - 0.25 * lam) * size or lam <= MIN_DAMPING:
            return trial, trial_state, lam, evaluations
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
