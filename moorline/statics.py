"""Static equilibrium by Newton-Raphson (Eq. 13-14, Xiong et al. 2016).

``F(y) = T + W + F_soil (+ seabed, + current drag) = 0`` at the interior nodes, the padeye and
the fairlead held; Jacobian ``J = K_Te + K_S`` (Eq. 15-25), block tridiagonal, solved banded
at a cost linear in the number of segments. Each Newton step is capped in length and damped
by Deuflhard's natural monotonicity test (:mod:`moorline.newton`).
"""
from __future__ import annotations

import numpy as np

from .catenary import initial_positions
from .errors import ConvergenceError
from .forces.assembly import LineForces, StaticForces
from .kernels.assembly import CompiledLineForces, line_forces
from .mesh import Mesh, discretise
from .model import LineModel
from .newton import (MAX_STEP, TOLERANCE, damped_step, force_scale, has_converged,
                     largest_residual)
from .results import LineResult, line_result

#: Default most Newton iterations of a static solve.
MAX_ITERATIONS = 200

__all__ = ["MAX_STEP", "TOLERANCE", "StaticForces", "force_scale", "solve_static",
           "static_forces", "stiffness_curve"]


def static_forces(model: LineModel, mesh: Mesh, positions: np.ndarray) -> StaticForces:
    """Every static load at ``positions`` (n_nodes, 3) (see :meth:`LineForces.static`)."""
    return LineForces(model, mesh).static(positions)


def solve_static(model: LineModel, fairlead=None, *, mesh: Mesh | None = None,
                 initial: np.ndarray | None = None, tolerance: float = TOLERANCE,
                 max_iterations: int = MAX_ITERATIONS, backend: str = "auto") -> LineResult:
    """Static equilibrium of ``model`` with its fairlead at ``fairlead``.

    Parameters
    ----------
    fairlead : array_like (3,), optional  [m]  defaults to ``model.fairlead``.
    mesh : Mesh, optional  defaults to ``discretise(model)``.
    initial : ndarray (n_nodes, 3), optional  [m]  starting positions (warm start); the
        catenary of :mod:`moorline.catenary` by default. Where its end nodes are not at the
        padeye and the fairlead, every node is moved by the ends' displacements weighted by
        its arc length; if that leaves a segment slack that was taut, the catenary guess is
        used instead (a slack segment gives Newton no stiffness to start from).
    tolerance : float  converged when the largest nodal force residual is at most
        ``tolerance`` times the largest segment tension.
    backend : str  "auto" (default), "numba" or "numpy" (see :mod:`moorline.kernels`).

    Raises
    ------
    ConvergenceError  after ``max_iterations``, with the iterations and residual reached.
    """
    mesh = discretise(model) if mesh is None else mesh
    return _solve(line_forces(model, mesh, backend), fairlead, initial, tolerance,
                  max_iterations)


def _solve(forces: LineForces, fairlead, initial: np.ndarray | None, tolerance: float,
           max_iterations: int) -> LineResult:
    """:func:`solve_static` with the force assembler made."""
    model, mesh = forces.model, forces.mesh
    fairlead = model.fairlead if fairlead is None else model.check_fairlead(fairlead)
    y = None if initial is None else _warm_start(model, mesh, np.array(initial, float), fairlead)
    if y is None:
        y = initial_positions(model, mesh, fairlead)
    max_step = MAX_STEP * float(np.max(mesh.length))
    newton = _newton_numpy
    if isinstance(forces, CompiledLineForces):
        from .kernels.statics import newton as newton
    converged, iteration, res_max, y = newton(forces, y, tolerance, max_iterations, max_step)
    state = forces.static(y)
    if converged:
        return _result(model, mesh, y, state, iteration, res_max)
    raise ConvergenceError(
        f"static solve of {model.name or 'line'} did not converge in {max_iterations} "
        f"iterations: largest residual {res_max:.4g} N "
        f"(tolerance {tolerance * force_scale(mesh, state.tension):.4g} N)"
        + _slack_embedded_hint(mesh, state), iterations=max_iterations, residual=res_max)


def _newton_numpy(forces: LineForces, y: np.ndarray, tolerance: float, max_iterations: int,
                  max_step: float) -> tuple[bool, int, float, np.ndarray]:
    """The Newton iteration of :func:`solve_static` on the numpy reference: (converged,
    iterations, largest residual [N], positions [m])."""
    state = forces.static(y)
    damping = 1.0
    for iteration in range(max_iterations + 1):
        res_max = largest_residual(state.total[1:-1])
        if has_converged(res_max, forces.mesh, state.tension, tolerance):
            return True, iteration, res_max, y
        if iteration == max_iterations:
            break
        y, state, damping, _ = damped_step(forces.static, lambda st: st.total[1:-1], y, state,
                                           state.jacobian, max_step=max_step,
                                           damping=min(1.0, 4.0 * damping))
    return False, max_iterations, res_max, y


def _slack_embedded_hint(mesh: Mesh, state: StaticForces) -> str:
    """Why a line with slack embedded chain has no static solution, when that is the case."""
    slack = (state.embedment.fraction > 0) & (state.tension < 1e-3 * force_scale(mesh, state.tension))
    if not np.any(slack):
        return ""
    return (f"; {int(np.sum(slack))} embedded segments are slack: the paper's static soil law "
            "(bearing always at its capacity, Eq. 19) has no equilibrium for embedded chain "
            "that the line does not pull taut; move the fairlead farther from the padeye")


def _warm_start(model: LineModel, mesh: Mesh, initial: np.ndarray,
                fairlead: np.ndarray) -> np.ndarray | None:
    """``initial`` with its ends moved to the padeye and ``fairlead`` (see solve_static)."""
    share = mesh.arc_length / mesh.arc_length[-1]
    moved = initial + (np.outer(1.0 - share, model.anchor - initial[0])
                       + np.outer(share, fairlead - initial[-1]))
    stretch = lambda y: np.linalg.norm(np.diff(y, axis=0), axis=1) > mesh.length  # noqa: E731
    return None if np.any(stretch(initial) & ~stretch(moved)) else moved


def _result(model, mesh, y, state, iterations, residual) -> LineResult:
    return line_result(y, state.tension, state.total, state.embedment.fraction, mesh.length,
                       model.environment.mudline, iterations=iterations, residual=residual)


def stiffness_curve(model: LineModel, xs: np.ndarray, *, mesh: Mesh | None = None,
                    tolerance: float = TOLERANCE, backend: str = "auto") -> list[LineResult]:
    """Static solutions with the fairlead moved to each x of ``xs`` (y, z kept), the paper's
    Fig. 13; each solve starts from the previous solution (from the catenary guess where
    that start does not converge). ``backend``: see :func:`solve_static`."""
    mesh = discretise(model) if mesh is None else mesh
    forces = line_forces(model, mesh, backend)
    results, previous = [], None
    for x in xs:
        fairlead = model.fairlead.copy()
        fairlead[0] = x
        try:
            res = _solve(forces, fairlead, previous, tolerance, MAX_ITERATIONS)
        except ConvergenceError:
            if previous is None:
                raise
            res = _solve(forces, fairlead, None, tolerance, MAX_ITERATIONS)
        results.append(res)
        previous = res.positions
    return results
