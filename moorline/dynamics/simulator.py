"""The stepping API a co-simulation master drives (Section 3.2, Xiong et al. 2016).

A :class:`LineSimulator` starts from the static equilibrium and advances the line from t to
t + dt given the fairlead position at t + dt, with internal steps no longer than ``dt_max``;
each internal step is solved by Newton-Raphson on the block-banded system (Eq. 28-29).
"""
from __future__ import annotations

import io
import math
from dataclasses import dataclass, fields, replace

import numpy as np

from ..banded import BlockTridiagonal, banded_solver
from ..errors import ConfigError, ConvergenceError
from ..forces.tension import tension_model_change
from ..mesh import Mesh, discretise
from ..model import LineModel
from ..results import LineResult, line_result
from ..newton import damped_step
from ..statics import MAX_STEP, TOLERANCE, force_scale, solve_static, static_forces
from .loads import DynamicForces, dynamic_forces, node_mass
from .paths import FairleadPath
from .schemes import Scheme, make_scheme

#: Default longest internal step [s].
DEFAULT_DT_MAX = 0.1
#: Default scheme and its high-frequency spectral radius (see :class:`LineSimulator`).
DEFAULT_SCHEME = "generalized-alpha"
DEFAULT_RHO_INF = 0.0
#: In a retried step, Newton iterations after which each correction is damped (Deuflhard's
#: natural monotonicity test, :func:`moorline.newton.damped_step`, no node moving more than
#: MAX_STEP of the shortest segment). A first attempt takes plain Newton steps, quadratic
#: where they converge; near the padeye of a finely cut line (0.5 m chain on the seabed)
#: they can instead cycle for centimetres at meganewton residuals, and the retries then need
#: the damping (measured: the paper's Case D at a damping ratio of 0.5 cut into 288 segments
#: fails at 16.2 s of the 6 m / 10 s surge without it, and runs with it).
DAMPED_AFTER = 4
#: Most re-solves of a Newton correction for segments that change state (see _correction).
STATE_PASSES = 4


@dataclass
class SimulatorState:
    """Everything that carries over from one step to the next.

    Attributes
    ----------
    time : [s]
    positions, velocities, accelerations : (n_nodes, 3)  [m], [m/s], [m/s^2]
    soil : (n_seg, 3)  [N]  segment soil forces (the sliders' state; zeros without soil).
    """

    time: float
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    soil: np.ndarray

    def copy(self) -> "SimulatorState":
        return SimulatorState(self.time, self.positions.copy(), self.velocities.copy(),
                              self.accelerations.copy(), self.soil.copy())

    def to_bytes(self) -> bytes:
        """Serialise (numpy .npz, exact)."""
        buf = io.BytesIO()
        np.savez(buf, **{f.name: np.asarray(getattr(self, f.name)) for f in fields(self)})
        return buf.getvalue()

    @classmethod
    def from_bytes(cls, data: bytes) -> "SimulatorState":
        with np.load(io.BytesIO(data)) as arrays:
            values = {f.name: arrays[f.name].copy() for f in fields(cls)}
        values["time"] = float(values["time"])
        return cls(**values)


@dataclass
class SolverStats:
    """Work done since :meth:`LineSimulator.initialise` (as SciPy's ``nfev`` and ``nlu``).

    Attributes
    ----------
    steps : accepted internal time steps.
    evaluations : force evaluations (one per Newton iteration and one more per step tried,
        and with ``alpha_f`` > 0 one to report the loads at the end of the step).
    factorisations : banded LU factorisations of the Newton matrix.
    retried_steps : steps that failed and were retried with substeps.
    """

    steps: int = 0
    evaluations: int = 0
    factorisations: int = 0
    retried_steps: int = 0


@dataclass
class _Iterate:
    """One Newton iterate of a step: end-of-step positions, velocities and accelerations,
    and the loads (at the alpha point) and residual they give."""

    y: np.ndarray
    v: np.ndarray
    a: np.ndarray
    forces: DynamicForces
    residual: np.ndarray


class LineSimulator:
    """Time-domain simulation of one line with a prescribed fairlead motion.

    Parameters
    ----------
    model : LineModel
    dt_max : float  [s]  longest internal time step.
    scheme : str  "generalized-alpha" (default) or "newmark" (average acceleration, the
        paper's Eq. 27, no numerical damping).
    rho_inf : float  spectral radius at infinite frequency for "generalized-alpha"
        (default 0: the highest modes are annihilated in one step; the scheme stays second
        order for the low frequencies). Why not the paper's undamped Newmark by default: under
        the paper's 6 m / 10 s surge the ground chain goes slack at every inward stroke and
        snaps taut within a step; each snap then feeds energy into the axial modes of the
        stiff chain (omega dt ~ 40 at dt = 0.05 s) unless the scheme damps them. Measured on
        Case D, peak fairlead tension [kN] at dt = 0.1 / 0.05 / 0.025 / 0.0125 s:
        rho_inf = 0: 5783 / 5783 / 5783 / 5794; rho_inf = 0.5: stable at 0.05 s only;
        rho_inf >= 0.8 and Newmark: 10^5 and more (blow-up). At 12 m / 100 s the damping
        changes the peak by < 0.1%.
    tolerance : float  a step has converged when the largest nodal force residual is at most
        ``tolerance`` times the largest segment tension (as the statics).
    max_iterations : int  Newton iterations per step before the step is retried.
    max_halvings : int  times a failed step is retried with half the step.
    mesh : Mesh, optional  defaults to ``discretise(model)``.

    Attributes
    ----------
    stats : SolverStats  the work done since the last :meth:`initialise` (not part of the
        state: :meth:`set_state` leaves it counting).
    """

    def __init__(self, model: LineModel, *, dt_max: float = DEFAULT_DT_MAX,
                 scheme: str = DEFAULT_SCHEME, rho_inf: float = DEFAULT_RHO_INF,
                 tolerance: float = TOLERANCE, max_iterations: int = 25,
                 max_halvings: int = 6, mesh: Mesh | None = None):
        if not (isinstance(dt_max, (int, float)) and math.isfinite(dt_max) and dt_max > 0):
            raise ConfigError("dt_max", dt_max, "must be a positive number of seconds")
        if not (isinstance(tolerance, (int, float)) and 0 < tolerance < 1):
            raise ConfigError("tolerance", tolerance, "must be in (0, 1)")
        self.model = model
        self.mesh = discretise(model) if mesh is None else mesh
        self.dt_max = float(dt_max)
        self.scheme: Scheme = make_scheme(scheme, rho_inf)
        self.tolerance = float(tolerance)
        self.max_iterations = int(max_iterations)
        self.max_halvings = int(max_halvings)
        self._mass = node_mass(self.mesh)
        self._max_step = MAX_STEP * float(np.min(self.mesh.length))
        self._state: SimulatorState | None = None
        self._result: LineResult | None = None
        self._fairlead_velocity = np.zeros(3)
        self.stats = SolverStats()

    # ---------------------------------------------------------------- public API
    def initialise(self, fairlead=None, *, time: float = 0.0) -> LineResult:
        """Start at rest from the static equilibrium with the fairlead at ``fairlead``."""
        static = solve_static(self.model, fairlead, mesh=self.mesh, tolerance=self.tolerance)
        forces = static_forces(self.model, self.mesh, static.positions)
        zeros = np.zeros_like(static.positions)
        soil = forces.soil if forces.soil is not None else np.zeros((self.mesh.n_segments, 3))
        self._state = SimulatorState(float(time), static.positions.copy(), zeros, zeros.copy(),
                                     soil.copy())
        self._fairlead_velocity = np.zeros(3)
        self.stats = SolverStats()
        self._result = replace(static, time=float(time), velocities=zeros.copy())
        return self._result

    @property
    def state(self) -> SimulatorState:
        self._require_started()
        return self._state

    @property
    def result(self) -> LineResult:
        """The result of the last call."""
        self._require_started()
        return self._result

    def get_state(self) -> SimulatorState:
        """A deep copy of the complete solver state."""
        self._require_started()
        return self._state.copy()

    def set_state(self, state: SimulatorState) -> LineResult:
        """Restore a state from :meth:`get_state`; later steps repeat bit for bit."""
        if state.positions.shape != (self.mesh.n_nodes, 3):
            raise ValueError(f"state has {state.positions.shape[0]} nodes; this line has "
                             f"{self.mesh.n_nodes}")
        self._state = state.copy()
        self._fairlead_velocity = self._state.velocities[-1].copy()
        self._result = self._evaluate(self._state)
        return self._result

    def advance(self, time: float, fairlead, velocity=None) -> LineResult:
        """Advance to ``time`` with the fairlead arriving at ``fairlead``.

        The fairlead moves linearly from its last position, or, when ``velocity`` [m/s] at
        ``time`` is given, along the cubic Hermite path matching the velocity of the previous
        call's end and ``velocity`` at this one's.
        """
        state = self.state
        target = self.model.check_fairlead(fairlead, "fairlead")
        if not (math.isfinite(time) and time > state.time):
            raise ValueError(f"time {time!r} must be finite and later than {state.time!r}")
        if velocity is None:
            path = FairleadPath.linear(state.time, float(time), state.positions[-1], target)
        else:
            v1 = np.asarray(velocity, dtype=float)
            if v1.shape != (3,) or not np.all(np.isfinite(v1)):
                raise ValueError(f"velocity {velocity!r} must be three finite numbers")
            path = FairleadPath(state.time, float(time), state.positions[-1], target,
                                self._fairlead_velocity, v1)
        return self.advance_path(float(time), path)

    def advance_path(self, time: float, path) -> LineResult:
        """Advance to ``time`` with the fairlead following ``path(t) -> (position, velocity,
        acceleration)``, in equal internal steps no longer than ``dt_max``.

        Raises
        ------
        ConfigError  if the path's end point is out of the line's reach.
        ConvergenceError  if a step fails (see the class).
        """
        state = self.state
        self.model.check_fairlead(path(time)[0], "fairlead")
        start, span = state.time, time - state.time
        n = max(1, math.ceil(span / self.dt_max * (1 - 1e-12)))
        for k in range(1, n + 1):
            t_next = start + span * k / n if k < n else time
            state, result = self._step_with_retries(state, t_next, path)
        self._state = state
        self._fairlead_velocity = state.velocities[-1].copy()
        self._result = result
        return result

    # ---------------------------------------------------------------- internals
    def _require_started(self) -> None:
        if self._state is None:
            raise RuntimeError("call initialise() first")

    def _step_with_retries(self, state: SimulatorState, t_next: float, path):
        """One step; on failure retried as 2, 4, ... substeps up to ``max_halvings`` times."""
        error = None
        for halving in range(self.max_halvings + 1):
            pieces = 2 ** halving
            trial = state
            try:
                for k in range(1, pieces + 1):
                    t_k = state.time + (t_next - state.time) * k / pieces if k < pieces else t_next
                    trial, result = self._newton_step(trial, t_k, path,
                                                      DAMPED_AFTER if halving else None)
                return trial, result
            except ConvergenceError as exc:
                error = exc
                if halving == 0:
                    self.stats.retried_steps += 1
        raise ConvergenceError(
            f"dynamic step to t = {t_next:.6g} s did not converge with {2 ** self.max_halvings} "
            f"substeps: largest residual {error.residual:.4g} N after {error.iterations} "
            f"iterations", iterations=error.iterations, residual=error.residual, time=t_next)

    def _newton_step(self, state: SimulatorState, t1: float, path,
                     damped_after: int | None = None):
        """Solve one generalised-alpha / Newmark step (Eq. 28-29) by Newton-Raphson, with
        damped corrections after ``damped_after`` iterations (never by default)."""
        sc = self.scheme
        dt = t1 - state.time
        y0, v0, a0 = state.positions, state.velocities, state.accelerations
        mid0 = 0.5 * (y0[:-1] + y0[1:])
        predictor = y0 + dt * v0 + dt * dt * (0.5 - sc.beta) * a0
        y1 = predictor + sc.beta * dt * dt * a0            # = y0 + dt v0 + dt^2/2 a0
        y1[0] = y0[0]
        pos_f, vel_f, acc_f = path(t1)
        y1[-1] = pos_f
        c_a = 1.0 / (sc.beta * dt * dt)
        c_v = sc.gamma / (sc.beta * dt)
        weight_f, weight_m = 1.0 - sc.alpha_f, 1.0 - sc.alpha_m

        def evaluate(y1: np.ndarray) -> _Iterate:
            a1 = c_a * (y1 - predictor)
            v1 = v0 + dt * ((1.0 - sc.gamma) * a0 + sc.gamma * a1)
            a1[0], v1[0] = 0.0, 0.0
            a1[-1], v1[-1] = acc_f, vel_f
            if sc.alpha_f:
                y_g = weight_f * y1 + sc.alpha_f * y0
                v_g = weight_f * v1 + sc.alpha_f * v0
            else:                                 # the default (rho_inf = 0) and Newmark
                y_g, v_g = y1, v1
            a_g = weight_m * a1 + sc.alpha_m * a0
            mid_disp = 0.5 * (y_g[:-1] + y_g[1:]) - mid0
            forces = dynamic_forces(self.model, self.mesh, self._mass, y_g, v_g, state.soil,
                                    mid_disp)
            self.stats.evaluations += 1
            inertia = np.einsum("nij,nj->ni", forces.mass, a_g)
            return _Iterate(y1, v1, a1, forces, (forces.total - inertia)[1:-1])

        it, previous = evaluate(y1), None
        for iteration in range(self.max_iterations + 1):
            res_max = float(np.max(np.abs(it.residual))) if len(it.residual) else 0.0
            if res_max <= self.tolerance * force_scale(self.mesh, it.forces.tension):
                forces = it.forces
                if sc.alpha_f:                    # report the loads at t1, not the alpha point
                    forces = dynamic_forces(self.model, self.mesh, self._mass, it.y, it.v,
                                            state.soil, 0.5 * (it.y[:-1] + it.y[1:]) - mid0)
                    self.stats.evaluations += 1
                soil = forces.soil if forces.soil is not None else state.soil
                new = SimulatorState(t1, it.y, it.v, it.a, soil.copy())
                self.stats.steps += 1
                return new, self._result_of(new, forces, it.a, iteration, res_max)
            if iteration == self.max_iterations or not np.isfinite(res_max):
                break
            jac = it.forces.dfdy.scaled(weight_f)
            jac += it.forces.dfdv.scaled(weight_f * c_v)
            jac.diag -= (weight_m * c_a) * it.forces.mass
            try:
                if damped_after is not None and iteration >= damped_after:
                    self.stats.factorisations += 1
                    it = damped_step(evaluate, lambda i: i.residual, it.y, it, jac,
                                     max_step=self._max_step)[1]
                    continue
                step = self._correction(jac, it.residual, it.forces, weight_f)
            except (np.linalg.LinAlgError, ValueError):
                break
            if previous is not None and _reverses(step, previous):
                step = 0.5 * step
            previous = step
            y1 = it.y.copy()
            y1[1:-1] += step
            it = evaluate(y1)
        raise ConvergenceError(f"Newton did not converge at t = {t1:.6g} s",
                               iterations=iteration, residual=res_max, time=t1)

    def _correction(self, jac: BlockTridiagonal, residual: np.ndarray, forces: DynamicForces,
                    weight: float) -> np.ndarray:
        """Newton correction of the interior nodes, solved with every segment's tension
        modelled in the state, taut or slack, that it has after the correction.

        Plain Newton models a slack segment with no stiffness, so through a snap a full step
        carries it far into tension (meganewtons on a 2 m chain segment) and the next one
        back: the iteration cycles. Here the correction is solved again with the segments
        that change state modelled in their new one (:func:`tension_model_change`), up to
        ``STATE_PASSES`` times, until the states it predicts are those it assumed (an
        active-set iteration). Measured on Case A at 6 m / 10 s: 2427 force evaluations and
        36 retried steps without it, 1564 and none with it.
        """
        correction = banded_solver(jac)(-residual)
        self.stats.factorisations += 1
        geom, tension = forces.geometry, forces.tension
        rest = self.mesh.length**2
        assumed = tension > 0.0
        for _ in range(STATE_PASSES):
            delta = geom.delta.copy()
            delta[:-1] += weight * correction
            delta[1:] -= weight * correction
            after = np.einsum("ij,ij->i", delta, delta) > rest
            if np.array_equal(after, assumed):
                break
            assumed = after
            force, dfdy = tension_model_change(self.mesh, geom, tension, assumed)
            switched = BlockTridiagonal.sum([jac, dfdy.scaled(weight)], len(geom.delta) + 1)
            correction = banded_solver(switched)(-(residual + force[1:-1]))
            self.stats.factorisations += 1
        return correction

    def _result_of(self, state: SimulatorState, forces: DynamicForces, accel: np.ndarray,
                   iterations: int, residual: float) -> LineResult:
        node_force = forces.total - np.einsum("nij,nj->ni", forces.mass, accel)
        return line_result(state.positions, forces.tension, node_force,
                           forces.embedment.fraction, self.mesh.length,
                           self.model.environment.mudline, iterations=iterations,
                           residual=residual, time=state.time,
                           velocities=state.velocities.copy())

    def _evaluate(self, state: SimulatorState) -> LineResult:
        """Result of a restored state (the loads at its positions and velocities)."""
        zero = np.zeros((self.mesh.n_segments, 3))
        forces = dynamic_forces(self.model, self.mesh, self._mass, state.positions,
                                state.velocities, state.soil, zero)
        return self._result_of(state, forces, state.accelerations, 0, 0.0)


def _reverses(step: np.ndarray, previous: np.ndarray) -> bool:
    """Whether a Newton correction undoes the previous one (cosine below -0.99).

    Where a node sits between segments at their unstretched length, Newton can jump back and
    forth between two points, each segment slack at one and taut at the other; half the
    correction lands between them (measured: the paper's Case D cut into 144 segments, with
    a damping ratio of 0.5, otherwise fails at 26.2 s of the 6 m / 10 s surge).
    """
    dot = float(np.vdot(step, previous))
    return dot < -0.99 * float(np.linalg.norm(step) * np.linalg.norm(previous))
