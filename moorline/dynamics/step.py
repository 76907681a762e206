"""One time step of the dynamics solved by Newton-Raphson (Eq. 28-29, Xiong et al. 2016),
as a function of explicit inputs: the loads, the scheme, the state at the step's start, the
fairlead's motion at its end and the solver settings. It returns what it did (converged or
not, iterations, residual, the work counts) and owns no state; :class:`LineSimulator`
counts the work and retries failed steps.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..banded import BlockTridiagonal, banded_solver
from ..forces.assembly import DynamicForces, LineForces
from ..forces.tension import tension_model_change
from ..mesh import Mesh
from ..newton import damped_step, has_converged, largest_residual, reverses
from .schemes import Scheme
from .state import SimulatorState

#: Most re-solves of a Newton correction for segments that change state
#: (see :func:`active_set_correction`).
STATE_PASSES = 4


@dataclass(frozen=True)
class StepSettings:
    """How a step is solved.

    Attributes
    ----------
    tolerance : converged when the largest residual is at most this times the force scale
        (:func:`moorline.newton.has_converged`).
    max_iterations : Newton iterations before the step gives up.
    max_step : [m]  longest node move of a damped correction.
    damped_after : iterations after which each correction is damped
        (:func:`moorline.newton.damped_step`); None: never.
    """

    tolerance: float
    max_iterations: int
    max_step: float
    damped_after: int | None = None


@dataclass
class StepOutcome:
    """What one :func:`newton_step` did.

    Attributes
    ----------
    converged : bool
    state : SimulatorState or None  the state at the step's end (None unless converged).
    iterations : Newton iterations taken.
    residual : [N]  largest residual reached.
    evaluations, factorisations : the work done (see :class:`SolverStats`).
    node_force : ndarray (n_nodes, 3) or None  [N]  F - M a of every node at the step's end
        (its end rows are the reactions).
    tension : ndarray (n_seg,) or None  [N]  segment tensions at the step's end.
    embedded_fraction : ndarray (n_seg,) or None  at the step's end.
    """

    converged: bool
    state: SimulatorState | None
    iterations: int
    residual: float
    evaluations: int
    factorisations: int
    node_force: np.ndarray | None = None
    tension: np.ndarray | None = None
    embedded_fraction: np.ndarray | None = None


@dataclass
class _Iterate:
    """One Newton iterate of a step: end-of-step positions, velocities and accelerations,
    and the loads (at the alpha point) and residual they give."""

    y: np.ndarray
    v: np.ndarray
    a: np.ndarray
    forces: DynamicForces
    residual: np.ndarray


class _StepProblem:
    """The residual of one step as a function of the end positions (Eq. 28-29)."""

    def __init__(self, forces: LineForces, scheme: Scheme, state: SimulatorState, t1: float,
                 fairlead: tuple[np.ndarray, np.ndarray, np.ndarray]):
        sc = self.scheme = scheme
        self.forces, self.state, self.t1 = forces, state, t1
        self.dt = dt = t1 - state.time
        y0, v0, a0 = state.positions, state.velocities, state.accelerations
        self.mid0 = 0.5 * (y0[:-1] + y0[1:])
        self.predictor = y0 + dt * v0 + dt * dt * (0.5 - sc.beta) * a0
        self.fairlead = fairlead
        self.c_a = 1.0 / (sc.beta * dt * dt)
        self.c_v = sc.gamma / (sc.beta * dt)
        self.weight_f, self.weight_m = 1.0 - sc.alpha_f, 1.0 - sc.alpha_m

    def start(self) -> np.ndarray:
        """The first guess: constant acceleration, the ends where they must be."""
        y1 = self.predictor + self.scheme.beta * self.dt * self.dt * self.state.accelerations
        y1[0] = self.state.positions[0]
        y1[-1] = self.fairlead[0]
        return y1

    def evaluate(self, y1: np.ndarray) -> _Iterate:
        sc, st = self.scheme, self.state
        y0, v0, a0 = st.positions, st.velocities, st.accelerations
        a1 = self.c_a * (y1 - self.predictor)
        v1 = v0 + self.dt * ((1.0 - sc.gamma) * a0 + sc.gamma * a1)
        a1[0], v1[0] = 0.0, 0.0
        a1[-1], v1[-1] = self.fairlead[2], self.fairlead[1]
        if sc.alpha_f:
            y_g = self.weight_f * y1 + sc.alpha_f * y0
            v_g = self.weight_f * v1 + sc.alpha_f * v0
        else:                                 # the default (rho_inf = 0) and Newmark
            y_g, v_g = y1, v1
        a_g = self.weight_m * a1 + sc.alpha_m * a0
        t_g = self.t1 - sc.alpha_f * self.dt
        forces = self.forces.dynamic(y_g, v_g, st.soil, 0.5 * (y_g[:-1] + y_g[1:]) - self.mid0,
                                     t_g)
        inertia = np.einsum("nij,nj->ni", forces.mass, a_g)
        return _Iterate(y1, v1, a1, forces, (forces.total - inertia)[1:-1])

    def end_forces(self, it: _Iterate) -> DynamicForces:
        """The loads at the step's end t1 (the alpha point's with alpha_f = 0)."""
        return self.forces.dynamic(it.y, it.v, self.state.soil,
                                   0.5 * (it.y[:-1] + it.y[1:]) - self.mid0, self.t1)

    def jacobian(self, forces: DynamicForces) -> BlockTridiagonal:
        """d(residual)/d(y1) of the whole line."""
        jac = forces.dfdy.scaled(self.weight_f)
        jac += forces.dfdv.scaled(self.weight_f * self.c_v)
        jac.diag -= (self.weight_m * self.c_a) * forces.mass
        return jac


def newton_step(forces: LineForces, scheme: Scheme, state: SimulatorState, t1: float,
                fairlead: tuple[np.ndarray, np.ndarray, np.ndarray],
                settings: StepSettings) -> StepOutcome:
    """Solve one generalised-alpha / Newmark step from ``state`` to ``t1`` [s] by
    Newton-Raphson, with the fairlead at ``fairlead = (position, velocity, acceleration)``
    at t1; damped corrections after ``settings.damped_after`` iterations.

    Each plain correction is an active-set solve (:func:`active_set_correction`); one that
    undoes the previous is halved (:func:`moorline.newton.reverses`).
    """
    problem = _StepProblem(forces, scheme, state, t1, fairlead)
    it, previous = problem.evaluate(problem.start()), None
    evaluations, factorisations = 1, 0
    mesh = forces.mesh
    for iteration in range(settings.max_iterations + 1):
        res_max = largest_residual(it.residual)
        if has_converged(res_max, mesh, it.forces.tension, settings.tolerance):
            end = it.forces
            if scheme.alpha_f:                    # report the loads at t1, not the alpha point
                end = problem.end_forces(it)
                evaluations += 1
            soil = end.soil if end.soil is not None else state.soil
            new = SimulatorState(t1, it.y, it.v, it.a, soil.copy())
            node_force = end.total - np.einsum("nij,nj->ni", end.mass, it.a)
            return StepOutcome(True, new, iteration, res_max, evaluations, factorisations,
                               node_force, end.tension, end.embedment.fraction)
        if iteration == settings.max_iterations or not np.isfinite(res_max):
            break
        jac = problem.jacobian(it.forces)
        try:
            if settings.damped_after is not None and iteration >= settings.damped_after:
                factorisations += 1
                it, calls = damped_step(problem.evaluate, lambda i: i.residual, it.y, it, jac,
                                        max_step=settings.max_step)[1::2]
                evaluations += calls
                continue
            step, solves = active_set_correction(mesh, jac, it.residual, it.forces,
                                                 problem.weight_f)
            factorisations += solves
        except (np.linalg.LinAlgError, ValueError):
            break
        if previous is not None and reverses(step, previous):
            step = 0.5 * step
        previous = step
        y1 = it.y.copy()
        y1[1:-1] += step
        it = problem.evaluate(y1)
        evaluations += 1
    return StepOutcome(False, None, iteration, res_max, evaluations, factorisations)


def active_set_correction(mesh: Mesh, jac: BlockTridiagonal, residual: np.ndarray,
                          forces: DynamicForces, weight: float) -> tuple[np.ndarray, int]:
    """Newton correction of the interior nodes, solved with every segment's tension
    modelled in the state, taut or slack, that it has after the correction.

    Plain Newton models a slack segment with no stiffness, so through a snap a full step
    carries it far into tension (meganewtons on a 2 m chain segment) and the next one
    back: the iteration cycles. Here the correction is solved again with the segments
    that change state modelled in their new one (:func:`tension_model_change`), up to
    ``STATE_PASSES`` times, until the states it predicts are those it assumed (an
    active-set iteration). Measured on Case A at 6 m / 10 s: 2427 force evaluations and
    36 retried steps without it, 1564 and none with it.

    Returns
    -------
    (correction (n_nodes - 2, 3) [m], factorisations made)
    """
    correction = banded_solver(jac)(-residual)
    solves = 1
    geom, tension = forces.geometry, forces.tension
    rest = mesh.length**2
    assumed = tension > 0.0
    for _ in range(STATE_PASSES):
        delta = geom.delta.copy()
        delta[:-1] += weight * correction
        delta[1:] -= weight * correction
        after = np.einsum("ij,ij->i", delta, delta) > rest
        if np.array_equal(after, assumed):
            break
        assumed = after
        force, dfdy = tension_model_change(mesh, geom, tension, assumed)
        switched = BlockTridiagonal.sum([jac, dfdy.scaled(weight)], len(geom.delta) + 1)
        correction = banded_solver(switched)(-(residual + force[1:-1]))
        solves += 1
    return correction, solves
