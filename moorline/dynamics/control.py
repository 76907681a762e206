"""Error control of the internal time step: a local truncation error estimate of one
generalised-alpha / Newmark step and a PI controller that picks the next step from it.

The estimate is Zienkiewicz & Xie's (1991) for the Newmark family: Taylor-expanding the
position update ``y1 = y0 + dt v0 + dt^2 ((1/2 - beta) a0 + beta a1)`` against the exact
motion gives the local error of the node positions (the difference between the scheme's
solution and the second-order predictor ``y0 + dt v0 + dt^2 a0 / 2``, up to the factor)

    e_y = (beta - 1/6) dt^2 (a1 - a0)                       [m]

What a mooring designer checks is the tension, and through a snap a node position error of
a tenth of a millimetre is tens of kilonewtons in a stiff chain while a metre of rigid
drift is nothing. So the position error is measured where it matters: as the error of every
segment's stretch along its tangent, ``(e_y[j+1] - e_y[j]) . tau_j``, in the tension it
makes (EA_j / L_j times it, [N]). The step's scaled error is the root mean square of these
over the segments against ``rtol * T_scale + atol``, ``T_scale`` the largest tension at the
step's end (at least the heaviest segment's weight, as the Newton tolerance,
:func:`moorline.newton.force_scale`); <= 1 accepts the step.

Why not the largest segment's error, and why no velocity term (both measured on the paper's
Case A at 6 m / 10 s, rtol 1e-2): the largest is set by a few seabed nodes whose
accelerations jump at contact, and takes 18 000 steps instead of 8 000 for the same
fairlead extremes; the velocity estimate ``(gamma - 1/2) dt (a1 - a0)`` is first order
with generalised-alpha's gamma (1.5 at rho_inf = 0) although the scheme is second order,
and doubled the steps again for no change in the extremes.

What the estimate does not catch (measured, README "Performance"): the snap of a slack
chain. On the slack chain of tests/data under 5 m heave the snap is taken in 3 ms steps at
rtol 1e-3 (scaled errors 0.1-0.2) and its peak is 17 % low: the peak depends on the whole
slack phase before it, and neither Newmark, other norms, a bound from the taut segments'
frequency, step doubling, a node position estimate, nor event location (a step in which a
segment goes taut rejected down to 0.5-2 ms) changed that reliably. The peak is itself a
draw: runs perturbed by 1e-12 spread by 1 % at fixed 0.3125 ms steps; at 1 ms they are
4 % low on average and spread by 2 % (benchmarks/snap_sensitivity.py).

:func:`controlled_steps` is the loop; :mod:`moorline.kernels.adaptive` is the same loop
compiled, bit for bit, for the paths it knows.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import ConfigError, ConvergenceError
from ..mesh import Mesh
from ..newton import force_scale
from .schemes import Scheme

#: Default relative tolerance of the step error (see the module). Chosen by measurement on
#: the catenary deck of tests/data (4 m / 14 s surge): fairlead tension max / min of the last
#: period 0.01 % / 0.13 % from the dt -> 0 reference at rtol 1e-2, 0.11 % / 1.9 % at 1e-1
#: (tests/test_adaptive.py); benchmarks/work_precision.py has the other decks.
DEFAULT_RTOL = 1e-2
#: Default absolute tolerance of the tension error [N].
DEFAULT_ATOL = 1e3
#: Default shortest internal step [s] (a step this short is accepted whatever its error).
DEFAULT_DT_MIN = 1e-4


@dataclass(frozen=True)
class StepControl:
    """The tolerances and the controller of the adaptive internal step.

    Attributes
    ----------
    rtol : relative tolerance of the step's error.
    atol : [N]  absolute tolerance of the segment tension error.
    dt_min : [s]  shortest step; a step this short is accepted whatever its error.
    safety : factor on the step the error asks for.
    grow, shrink : largest and smallest factor from one step to the next.
    k_i, k_p : PI controller exponents (Gustafsson 1991, for the dt^3 local error:
        0.3 / 3 and 0.4 / 3).
    """

    rtol: float = DEFAULT_RTOL
    atol: float = DEFAULT_ATOL
    dt_min: float = DEFAULT_DT_MIN
    safety: float = 0.9
    grow: float = 4.0
    shrink: float = 0.2
    k_i: float = 0.1
    k_p: float = 0.4 / 3.0

    def __post_init__(self):
        for name in ("rtol", "atol", "dt_min"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ConfigError(name, value, "must be a positive number")

    def error(self, scheme: Scheme, mesh: Mesh, start, end, tension: np.ndarray) -> float:
        """The scaled error of one step (<= 1: accept it); see the module.

        Parameters
        ----------
        scheme : Scheme  the integration scheme (its beta).
        mesh : Mesh  the line's segments (EA / L).
        start, end : SimulatorState  at the step's start and end.
        tension : ndarray (n_seg,)  [N]  the segment tensions at the step's end.
        """
        dt = end.time - start.time
        e_y = abs(scheme.beta - 1.0 / 6.0) * dt * dt * (end.accelerations - start.accelerations)
        delta = end.positions[1:] - end.positions[:-1]
        length = np.sqrt(np.einsum("ij,ij->i", delta, delta))
        stretch = np.einsum("ij,ij->i", e_y[1:] - e_y[:-1], delta) / np.maximum(length, 1e-300)
        e_t = math.sqrt(float(np.mean((mesh.axial_stiffness / mesh.length * stretch) ** 2)))
        return e_t / (self.rtol * force_scale(mesh, tension) + self.atol)

    def next_step(self, dt: float, error: float, previous: float) -> float:
        """The step [s] after an accepted one of ``dt`` with scaled error ``error``,
        ``previous`` the error of the accepted step before it (PI control)."""
        error = max(error, 1e-10)
        factor = self.safety * error ** -(self.k_i + self.k_p) * max(previous, 1e-10) ** self.k_p
        return dt * min(self.grow, max(self.shrink, factor))

    def retry_step(self, dt: float, error: float) -> float:
        """The step [s] to retry a rejected one of ``dt`` with scaled error ``error`` > 1."""
        return dt * max(self.shrink, self.safety * error ** (-1.0 / 3.0))


def controlled_steps(sim, state, time: float, path, compiled=None):
    """The steps of ``sim`` (a :class:`~moorline.dynamics.simulator.LineSimulator`) from
    ``state`` to ``time`` chosen by its error control: each tried at the proposed length
    (the remaining span cut in equal pieces no longer than it), accepted when its scaled
    error is at most 1 (or it is ``dt_min`` long), else tried again shorter. The proposal
    and the last error carry over in the state.

    With ``compiled`` (the call's path, where the compiled steps serve it: the numba
    backend, no step overridden) and that path one the kernel follows
    (:func:`moorline.kernels.paths.pack_path`: a FairleadPath, a Surge or a Harmonic),
    the loop runs compiled (:func:`moorline.kernels.adaptive.controlled_steps`, bit for
    bit this one) up to the end or to a step whose Newton iteration fails; that step is
    retried here with substeps and the compiled loop goes on after it.

    Returns the final state, (tension, node force, embedded fraction, iterations,
    residual) of the last step, and whether those arrays are fresh (written by nobody
    later).
    """
    control, stats = sim.control, sim.stats
    proposal = state.step if state.step > 0.0 else sim.dt_max
    run = _CompiledLoop.of(sim, compiled) if compiled is not None else None
    while True:
        failed = None
        if run is not None:
            state, proposal, last, failed = run(state, time, proposal)
            if failed is None:
                return state, last, True
        proposal = min(proposal, sim.dt_max)
        remaining = time - state.time
        pieces = max(1, math.ceil(remaining / proposal * (1 - 1e-12)))
        t_next = time if pieces == 1 else state.time + remaining / pieces
        dt = t_next - state.time
        if failed is not None:
            failed = ConvergenceError(f"Newton did not converge at t = {t_next:.6g} s",
                                      iterations=failed[0], residual=failed[1], time=t_next)
        trial, outcome, substeps = sim._step_with_retries(state, t_next, path, failed)
        error = control.error(sim.scheme, sim.mesh, state, trial, outcome.tension)
        if error > 1.0 and dt > control.dt_min * (1 + 1e-9):
            stats.rejected_steps += 1
            proposal = max(control.retry_step(dt, error), control.dt_min)
            continue
        stats.took(dt / substeps, substeps)
        following = control.next_step(dt, error, state.error)
        if pieces == 1 and dt < proposal:      # cut short by the end of the call
            following = max(following, proposal) if following >= dt else following
        state = replace(trial, step=max(min(following, sim.dt_max), control.dt_min),
                        error=max(error, 1e-4))
        if pieces == 1:
            return state, (outcome.tension, outcome.node_force, outcome.embedded_fraction,
                           outcome.iterations, outcome.residual), False
        proposal = state.step


class _CompiledLoop:
    """One ``advance``'s calls of :func:`moorline.kernels.adaptive.controlled_steps`
    (packed once per advance: the path, the control, the axial stiffnesses)."""

    @classmethod
    def of(cls, sim, path) -> "_CompiledLoop | None":
        """The loop along ``path``, None if the kernel does not follow it."""
        from ..kernels.paths import pack_path
        packed = pack_path(path)
        return None if packed is None else cls(sim, packed)

    def __init__(self, sim, path: np.ndarray):
        from ..kernels import adaptive
        self.sim = sim
        self.stepper = sim._step
        # packed once per simulator, again if what they come from is rebound
        sources = (sim.control, sim.scheme, sim.mesh)
        packed = getattr(sim, "_adaptive_packed", None)
        if (packed is None or packed[0][1] != sim.dt_max
                or any(a is not b for a, b in zip(packed[0][0], sources))):
            mesh = sim.mesh
            control = adaptive.pack_control(sim.control, sim.scheme, sim.dt_max,
                                            mesh.heaviest_segment_weight)
            packed = ((sources, sim.dt_max), control,
                      np.ascontiguousarray(mesh.axial_stiffness / mesh.length),
                      np.empty(mesh.n_segments), np.empty((3, 3)))
            sim._adaptive_packed = packed
        _, self.control, self.axial, self.squares, self.motion = packed
        self.path = path
        self.kernel = adaptive.controlled_steps

    def __call__(self, state, time: float, proposal: float):
        """Compiled steps from ``state``: (the state reached, the proposal there, the last
        step's (tension, node force, fraction, iterations, residual) when ``time`` is
        reached, else None, and (iterations, residual) of the step that failed, else
        None)."""
        sim, stepper = self.sim, self.stepper
        n = stepper.nodes
        coefficients, settings = stepper._pack(sim.scheme, sim._settings[0])
        line = stepper.line
        bufs = np.empty((2, 4 * n - 1, 3))
        node_force, lines = np.empty((n, 3)), np.empty((2, n - 1))
        (status, index, t, step, error, proposal, accepted, rejected, smallest, evaluations,
         factorisations, iterations, residual) = self.kernel(
            stepper.packed_state(state), state.time, time, state.step, state.error, proposal,
            self.path, self.control, self.axial, coefficients, settings, line.seg, line.node,
            line.par, line.cz, line.cvel, bufs, node_force, lines[0], lines[1], self.squares,
            self.motion, *stepper._workspace)
        stats = sim.stats
        stats.evaluations += evaluations
        stats.factorisations += factorisations
        stats.rejected_steps += rejected
        if accepted:
            stats.took(smallest, accepted)
        if accepted:
            state = stepper.unpacked(t, bufs[index], step, error)
        if status == 0:
            return state, proposal, (lines[0], node_force, lines[1], iterations, residual), None
        return state, proposal, None, (iterations, residual)
