"""The stepping API a co-simulation master drives (Section 3.2, Xiong et al. 2016).

A :class:`LineSimulator` starts from the static equilibrium and advances the line from t to
t + dt given the fairlead position at t + dt, with internal steps no longer than ``dt_max``,
chosen by local error control (:mod:`moorline.dynamics.control`) or, with
``adaptive=False``, equal; each internal step is solved by Newton-Raphson on the
block-banded system (Eq. 28-29).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import ConfigError, ConvergenceError
from ..forces.assembly import LineForces
from ..forces.fluid import FluidKinematics
from ..kernels.assembly import CompiledLineForces, line_forces
from ..mesh import Mesh, discretise
from ..model import LineModel
from ..newton import MAX_STEP, TOLERANCE
from ..results import LineResult, line_result
from ..statics import solve_static
from .control import (DEFAULT_ATOL, DEFAULT_DT_MIN, DEFAULT_RTOL, StepControl,
                      controlled_steps)
from .paths import FairleadPath
from .schemes import Scheme, make_scheme
from .state import SimulatorState
from .step import StepSettings, newton_step

#: Default longest internal step [s].
DEFAULT_DT_MAX = 0.1
#: Whether the internal steps are error-controlled by default (:mod:`.control`).
DEFAULT_ADAPTIVE = False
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


@dataclass
class SolverStats:
    """Work done since :meth:`LineSimulator.initialise` (as SciPy's ``nfev`` and ``nlu``).

    Attributes
    ----------
    steps : accepted internal time steps.
    evaluations : force evaluations (one per Newton iteration and one more per step tried,
        and with ``alpha_f`` > 0 one to report the loads at the end of the step).
    factorisations : banded LU factorisations of the Newton matrix.
    retried_steps : steps whose Newton iteration failed and were retried with substeps.
    rejected_steps : steps that converged but failed the error control and were tried
        again shorter (their work is in ``evaluations`` and ``factorisations``).
    smallest_step : [s]  the shortest accepted step (0 before the first).
    """

    steps: int = 0
    evaluations: int = 0
    factorisations: int = 0
    retried_steps: int = 0
    rejected_steps: int = 0
    smallest_step: float = 0.0

    def took(self, dt: float, pieces: int = 1) -> None:
        """Count ``pieces`` accepted steps of ``dt`` [s]."""
        self.steps += pieces
        if self.smallest_step == 0.0 or dt < self.smallest_step:
            self.smallest_step = dt

    def __add__(self, other: "SolverStats") -> "SolverStats":
        """The work of two simulators together (the smallest step of both)."""
        small = [s for s in (self.smallest_step, other.smallest_step) if s > 0.0]
        return SolverStats(self.steps + other.steps, self.evaluations + other.evaluations,
                           self.factorisations + other.factorisations,
                           self.retried_steps + other.retried_steps,
                           self.rejected_steps + other.rejected_steps,
                           min(small) if small else 0.0)


class LineSimulator:
    """Time-domain simulation of one line with a prescribed fairlead motion.

    Parameters
    ----------
    model : LineModel
    dt_max : float  [s]  longest internal time step.
    adaptive : bool  choose every internal step by local error control (default False:
        equal steps of at most ``dt_max`` per call).
    rtol : float  relative tolerance of the error control (:class:`~.control.StepControl`).
    atol : float  [N]  its absolute tolerance on the segment tension error.
    dt_min : float  [s]  the shortest step it takes.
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
    backend : str  "auto" (default: the compiled kernels of :mod:`moorline.kernels` when
        numba imports, else the numpy reference with one warning), "numba" or "numpy".
        Both give the same solver work and results to rounding (the tests hold them to
        1e-9).
    kinematics : FluidKinematics, optional  the water's motion at segment midpoints and
        time (:mod:`moorline.forces.fluid`); defaults to the model's steady current. Other
        kinematics (waves) run on the numpy backend.

    Attributes
    ----------
    stats : SolverStats  the work done since the last :meth:`initialise` (not part of the
        state: :meth:`set_state` leaves it counting).
    """

    def __init__(self, model: LineModel, *, dt_max: float = DEFAULT_DT_MAX,
                 adaptive: bool = DEFAULT_ADAPTIVE, rtol: float = DEFAULT_RTOL,
                 atol: float = DEFAULT_ATOL, dt_min: float = DEFAULT_DT_MIN,
                 scheme: str = DEFAULT_SCHEME, rho_inf: float = DEFAULT_RHO_INF,
                 tolerance: float = TOLERANCE, max_iterations: int = 25,
                 max_halvings: int = 6, mesh: Mesh | None = None, backend: str = "auto",
                 kinematics: FluidKinematics | None = None):
        if not (isinstance(dt_max, (int, float)) and math.isfinite(dt_max) and dt_max > 0):
            raise ConfigError("dt_max", dt_max, "must be a positive number of seconds")
        if not (isinstance(tolerance, (int, float)) and 0 < tolerance < 1):
            raise ConfigError("tolerance", tolerance, "must be in (0, 1)")
        self.model = model
        self.mesh = discretise(model) if mesh is None else mesh
        self.dt_max = float(dt_max)
        if not isinstance(adaptive, (bool, np.bool_)):
            raise ConfigError("adaptive", adaptive, "must be true or false")
        self.adaptive = bool(adaptive)
        self.control = StepControl(rtol=rtol, atol=atol, dt_min=min(dt_min, self.dt_max))
        self.scheme: Scheme = make_scheme(scheme, rho_inf)
        self.tolerance = float(tolerance)
        self.max_iterations = int(max_iterations)
        self.max_halvings = int(max_halvings)
        self.forces: LineForces = line_forces(model, self.mesh, backend, kinematics)
        self.backend = "numba" if isinstance(self.forces, CompiledLineForces) else "numpy"
        if self.backend == "numba":
            from ..kernels.cache import warm
            from ..kernels.dynamics import CompiledAdvance, CompiledStepper
            warm()              # compile (or load) here, not in the first step
            self._step = CompiledStepper(self.forces.line)
            self._compiled = CompiledAdvance(self._step, model)
        else:
            self._step = functools.partial(newton_step, self.forces)
            self._compiled = None
        self._max_step = MAX_STEP * float(np.min(self.mesh.length))
        plain = StepSettings(self.tolerance, self.max_iterations, self._max_step)
        self._settings = (plain, replace(plain, damped_after=DAMPED_AFTER))
        self._unstretched = self.mesh.length.copy()       # shared by the results
        self._unstretched.flags.writeable = False
        self._mudline = float(model.environment.mudline)
        self._state: SimulatorState | None = None
        self._result: LineResult | None = None
        self.stats = SolverStats()
        if self._compiled is not None:
            self._compiled.prepare(self)        # here, not in the first step

    # ---------------------------------------------------------------- public API
    def initialise(self, fairlead=None, *, time: float = 0.0) -> LineResult:
        """Start at rest from the static equilibrium with the fairlead at ``fairlead``."""
        static = solve_static(self.model, fairlead, mesh=self.mesh, tolerance=self.tolerance,
                              backend=self.backend)
        forces = self.forces.static(static.positions, float(time))
        zeros = np.zeros_like(static.positions)
        soil = forces.soil if forces.soil is not None else np.zeros((self.mesh.n_segments, 3))
        # the rows the compiled steps take (no packing in the first step)
        self._state = SimulatorState.on_rows(float(time), np.concatenate(
            (static.positions, zeros, zeros, soil)))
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
        self._result = self._evaluate(self._state)
        return self._result

    def advance(self, time: float, fairlead, velocity=None) -> LineResult:
        """Advance to ``time`` with the fairlead arriving at ``fairlead``.

        The fairlead moves linearly from its last position, or, when ``velocity`` [m/s] at
        ``time`` is given, along the cubic Hermite path matching the velocity of the previous
        call's end and ``velocity`` at this one's.
        """
        # the numba backend's equal steps in one compiled call (CompiledAdvance); what it
        # does not take (other inputs, errors, adaptive steps) goes the Python way below
        state = self._state
        compiled = self._compiled
        if (compiled is not None and state is not None and type(time) is float
                and not self.adaptive and type(self)._newton_step is _NEWTON_STEP):
            target = _xyz(fairlead)
            end_velocity = target if velocity is None else _xyz(velocity)
            if target is not None and end_velocity is not None:
                result = compiled.to_point(self, state, time, target, end_velocity,
                                           velocity is None)
                if result is not None:
                    return result
        state = self.state
        target = self.model.check_fairlead(fairlead, "fairlead")
        if not (math.isfinite(time) and time > state.time):
            raise ValueError(f"time {time!r} must be finite and later than {state.time!r}")
        if velocity is None:
            path = FairleadPath.linear(state.time, float(time), state.positions[-1], target)
        else:
            v1 = np.asarray(velocity, dtype=float)
            if v1.shape != (3,) or not all(map(math.isfinite, v1.tolist())):
                raise ValueError(f"velocity {velocity!r} must be three finite numbers")
            path = FairleadPath(state.time, float(time), state.positions[-1], target,
                                state.velocities[-1].copy(), v1)
        time = float(time)
        return self._follow(time, path, path(time))     # its end is the checked target

    def advance_path(self, time: float, path) -> LineResult:
        """Advance to ``time`` with the fairlead following ``path(t) -> (position, velocity,
        acceleration)``, in equal internal steps no longer than ``dt_max``.

        Raises
        ------
        ConfigError  if the path's end point is out of the line's reach.
        ConvergenceError  if a step fails (see the class).
        """
        state = self._state                     # the compiled call, as in advance()
        compiled = self._compiled
        if (compiled is not None and state is not None and type(time) is float
                and not self.adaptive and type(self)._newton_step is _NEWTON_STEP):
            result = compiled.along(self, state, time, path)
            if result is not None:
                return result
        self._require_started()
        end = path(time)
        self.model.check_fairlead(end[0], "fairlead")
        return self._follow(time, path, end)

    # ---------------------------------------------------------------- internals
    def _follow(self, time: float, path, end) -> LineResult:
        """:meth:`advance_path` with the path's end point ``end = path(time)`` checked."""
        state = self._state
        at = functools.partial(_memo, path, time, end)     # the end point evaluated once
        owned = False
        if self.adaptive:
            compiled = self.backend == "numba" and type(self)._newton_step is _NEWTON_STEP
            state, last, owned = controlled_steps(self, state, time, at,
                                                  path if compiled else None)
        elif self.backend == "numba" and type(self)._newton_step is _NEWTON_STEP:
            state, last = self._compiled_steps(state, time, at, end)
            owned = True
        else:
            start, span = state.time, time - state.time
            n = max(1, math.ceil(span / self.dt_max * (1 - 1e-12)))
            for k in range(1, n + 1):
                t_next = start + span * k / n if k < n else time
                state, outcome, pieces = self._step_with_retries(state, t_next, at)
                self.stats.took(span / n / pieces, pieces)
            last = (outcome.tension, outcome.node_force, outcome.embedded_fraction,
                    outcome.iterations, outcome.residual)
        return self._adopt(state, *last, owned=owned)

    def _adopt(self, state: SimulatorState, tension: np.ndarray, node_force: np.ndarray,
               fraction: np.ndarray, iterations: int, residual: float,
               owned: bool = False) -> LineResult:
        """Make ``state`` the simulator's, with the result of its last step's (tension,
        node force, embedded fraction, iterations, residual) (:meth:`_result_of`); the
        result. (The end of every call that stepped: a system's compiled advance of all
        its lines, :mod:`moorline.system.compiled`, ends each line's call here too.)"""
        self._state = state
        self._result = self._result_of(state, tension, node_force, fraction, iterations,
                                       residual, owned=owned)
        return self._result

    def _install(self, state: SimulatorState, result: LineResult) -> None:
        """Make ``state`` and its ``result`` the simulator's (the end of a system's
        compiled call, which made both: :mod:`moorline.system.compiled`)."""
        self._state, self._result = state, result

    def _require_started(self) -> None:
        if self._state is None:
            raise RuntimeError("call initialise() first")

    def _compiled_steps(self, state: SimulatorState, time: float, path, end):
        """The equal steps of :meth:`advance_path` in one compiled call
        (:meth:`moorline.kernels.dynamics.CompiledStepper.advance`); a step that fails there
        is retried by :meth:`_step_with_retries` and the compiled call goes on after it,
        so that states, results and work counts are those of the step-by-step loop, bit
        for bit. The final state and (tension, node force, embedded fraction, iterations,
        residual) of the last step."""
        times, motions = self._equal_steps(state.time, time, path, end)
        return self._compiled_from(state, times, motions, path)

    def _equal_steps(self, start: float, time: float, path, end):
        """The ends of the equal steps from ``start`` to ``time`` no longer than
        ``dt_max`` (a list, ``time`` last) and the fairlead's motion (n, 3, 3) at each
        (``end`` at ``time``)."""
        span = time - start
        n = max(1, math.ceil(span / self.dt_max * (1 - 1e-12)))
        times = [start + span * k / n for k in range(n)]
        times.append(time)
        motions = np.empty((n, 3, 3))
        for k in range(n):
            motion = path(times[k + 1]) if k < n - 1 else end
            motions[k, 0], motions[k, 1], motions[k, 2] = motion
        return times, motions

    def _compiled_from(self, state: SimulatorState, times: list, motions: np.ndarray,
                       path, tried: tuple | None = None):
        """The loop of :meth:`_compiled_steps` from ``state`` over the steps to
        ``times[1:]`` along ``motions`` (``path`` for the retries); ``tried``: the outcome
        of its first compiled call, made already (as
        :meth:`moorline.kernels.dynamics.CompiledStepper.advance` returns it, its work not
        counted yet)."""
        n = len(times) - 1
        span = times[-1] - state.time
        stats, stepper, first = self.stats, self._step, 0
        while True:
            if tried is None:
                tried = stepper.advance(self.scheme, state, times[first:], motions[first:],
                                        self._settings[0])
            (converged, done, state, iterations, residual, evaluations, factorisations,
             node_force, tension, fraction) = tried
            tried = None
            stats.evaluations += evaluations
            stats.factorisations += factorisations
            if done:
                stats.took(span / n, done)
            if converged:
                return state, (tension, node_force, fraction, iterations, residual)
            failed = first + done + 1          # the step to times[failed] failed
            state, outcome, pieces = self._step_with_retries(
                state, times[failed], path,
                ConvergenceError(f"Newton did not converge at t = {times[failed]:.6g} s",
                                 iterations=iterations, residual=residual,
                                 time=times[failed]))
            stats.took(span / n / pieces, pieces)
            if failed == n:
                return state, (outcome.tension, outcome.node_force,
                               outcome.embedded_fraction, outcome.iterations,
                               outcome.residual)
            first = failed

    def _after_failure(self, state: SimulatorState, time: float, path, end,
                       packed: np.ndarray, outcome) -> LineResult:
        """The end of a call of :class:`~moorline.kernels.dynamics.CompiledAdvance` from
        ``state`` to ``time`` along ``path`` (``end`` its value at ``time``) whose step
        did not converge: ``packed`` the state at that step's start, ``outcome`` the
        call's (status, steps done, iterations, residual, evaluations, factorisations,
        ...).
        The step is retried and the steps after it made as :meth:`_compiled_steps` does."""
        _, done, iterations, residual, evaluations, factorisations = outcome[:6]
        at = functools.partial(_memo, path, time, end)
        times, motions = self._equal_steps(state.time, time, at, end)
        reached = self._step.unpacked(times[done], packed, state.step, state.error)
        state, last = self._compiled_from(
            state, times, motions, at, (False, done, reached, iterations, residual,
                                        evaluations, factorisations, None, None, None))
        return self._adopt(state, *last, owned=True)

    def _step_with_retries(self, state: SimulatorState, t_next: float, path,
                           failed: ConvergenceError | None = None):
        """One step; on failure retried as 2, 4, ... substeps up to ``max_halvings`` times.
        The new state, the last substep's outcome and the number of substeps. ``failed``:
        the failure of the first try, made already (its work counted)."""
        error = failed
        if failed is not None:
            self.stats.retried_steps += 1
        for halving in range(0 if failed is None else 1, self.max_halvings + 1):
            pieces = 2 ** halving
            trial = state
            try:
                for k in range(1, pieces + 1):
                    t_k = state.time + (t_next - state.time) * k / pieces if k < pieces else t_next
                    trial, outcome = self._newton_step(trial, t_k, path,
                                                       DAMPED_AFTER if halving else None)
                return replace(trial, step=state.step, error=state.error), outcome, pieces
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
        """Solve one step to ``t1`` (:func:`moorline.dynamics.step.newton_step`), count its
        work, and raise ConvergenceError if it failed; the new state and the StepOutcome."""
        settings = self._settings[damped_after is not None]
        if damped_after is not None and settings.damped_after != damped_after:
            settings = replace(settings, damped_after=damped_after)
        out = self._step(self.scheme, state, t1, path(t1), settings)
        self.stats.evaluations += out.evaluations
        self.stats.factorisations += out.factorisations
        if not out.converged:
            raise ConvergenceError(f"Newton did not converge at t = {t1:.6g} s",
                                   iterations=out.iterations, residual=out.residual, time=t1)
        return out.state, out

    def _result_of(self, state: SimulatorState, tension: np.ndarray, node_force: np.ndarray,
                   fraction: np.ndarray, iterations: int, residual: float,
                   owned: bool = False) -> LineResult:
        """The result of a solved state; ``owned``: the state and the arrays are fresh
        from the compiled advance, written by nobody later (no copies for the result's
        derived fields, :func:`moorline.results.line_result`)."""
        return line_result(state.positions, tension, node_force, fraction, self._unstretched,
                           self._mudline, owned=owned, iterations=iterations,
                           residual=residual, time=state.time,
                           velocities=state.velocities.copy())

    def _evaluate(self, state: SimulatorState) -> LineResult:
        """Result of a restored state (the loads at its positions and velocities)."""
        zero = np.zeros((self.mesh.n_segments, 3))
        forces = self.forces.dynamic(state.positions, state.velocities, state.soil, zero,
                                     state.time)
        node_force = forces.total - np.einsum("nij,nj->ni", forces.mass, state.accelerations)
        return self._result_of(state, forces.tension, node_force, forces.embedment.fraction,
                               0, 0.0)


#: The step of :class:`LineSimulator` (a subclass or test that replaces it gets every
#: step through its own instead of the compiled advance).
_NEWTON_STEP = LineSimulator._newton_step


def _xyz(value) -> list | tuple | None:
    """``value`` as three floats where it is a list or tuple of three floats or a float
    array of shape (3,) (what the compiled advance takes as it is); None for anything
    else (the Python path converts and checks it)."""
    kind = type(value)
    if kind is list or kind is tuple:
        if len(value) == 3:
            x, y, z = value
            if type(x) is float and type(y) is float and type(z) is float:
                return value
        return None
    if kind is np.ndarray and value.shape == (3,) and value.dtype == np.float64:
        return value.tolist()
    return None


def _memo(path, time: float, end, t: float):
    """``path(t)``, with its value at ``time`` known (``end``)."""
    return end if t == time else path(t)
