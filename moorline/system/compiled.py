"""One compiled call for every line of a :class:`~moorline.system.simulator.SystemSimulator`
call (:mod:`moorline.kernels.system`): the fast path of ``advance_path`` and ``advance``.

:class:`CompiledLines` packs the lines' kernel arrays once, steps all lines in one call,
and hands each :class:`~moorline.dynamics.LineSimulator` its new state, result and work
counts as its own compiled advance would have (the same values, bit for bit: the same
kernels in the same order). Where the call cannot finish (a line's end point out of
reach, a step that does not converge) it changes nothing and says so: the simulator then
takes the step-by-step path of the line simulators from the same start (their checks,
retries, errors and the roll-back), as if this path did not exist.

It applies where every line runs the numba backend's equal steps with the simulator's own
step (:meth:`applies`); the states it makes are views of one packed array per call, fresh
each call (no later call writes into it), as the line simulators' own.
"""
from __future__ import annotations

import math

import numpy as np

from ..dynamics.simulator import LineSimulator
from ..dynamics.state import SimulatorState
from ..results import compiled_result

#: The line simulators' own step: a line simulator that steps otherwise (a subclass or a
#: test replacing it) takes the step-by-step path (as its own compiled advance does).
_NEWTON_STEP = LineSimulator._newton_step


class CompiledLines:
    """The packed arrays and the compiled advance of the lines ``sims`` (each a numba
    :class:`LineSimulator`), their body points ``points`` (n, 3) and Euler ``axes``."""

    def __init__(self, sims, points: np.ndarray, axes: np.ndarray):
        from ..kernels import system as kernels
        from ..kernels.line import kernel_array
        from ..kernels.paths import hermite_template, reach_of
        self._kernels = kernels
        self.sims = tuple(sims)
        counts = [sim.mesh.n_nodes for sim in self.sims]
        self.nodes = np.concatenate(([0], np.cumsum(counts))).astype(np.int64)
        # each line's rows: of its state (positions, velocities, accelerations and soil
        # forces), of its nodes and of its segments
        self._views = []
        for i, (sim, a, b) in enumerate(zip(self.sims, self.nodes[:-1].tolist(),
                                            self.nodes[1:].tolist())):
            r, m = 4 * a - i, b - a
            self._views.append((sim, (slice(r, r + 4 * m - 1), slice(r, r + m),
                                      slice(r + m, r + 2 * m), slice(a, b),
                                      slice(a - i, b - i - 1), i, sim._unstretched,
                                      sim._mudline)))
        lines = [sim.forces.line for sim in self.sims]
        self.seg = kernel_array(np.concatenate([line.seg for line in lines]))
        self.node = kernel_array(np.concatenate([line.node for line in lines]))
        self.par = kernel_array(np.stack([line.par for line in lines]))
        self.cz = kernel_array(np.concatenate([line.cz for line in lines]))
        self.cvel = kernel_array(np.concatenate([line.cvel for line in lines]))
        self.currents = np.concatenate(([0], np.cumsum([len(line.cz) for line in lines]))
                                       ).astype(np.int64)
        self.reach = kernel_array([reach_of(sim.model) for sim in self.sims])
        self.path = hermite_template()          # the kernels' Hermite path, per line
        self.points = kernel_array(points)
        self.axes = np.ascontiguousarray(axes, dtype=np.int64)
        self._schemes = tuple((sim.scheme, sim._settings[0]) for sim in self.sims)
        packed = [sim._step._pack(scheme, settings)
                  for sim, (scheme, settings) in zip(self.sims, self._schemes)]
        self.scheme = kernel_array(np.stack([p[0] for p in packed]))
        self.settings = kernel_array(np.stack([p[1] for p in packed]))
        self.n_rows = 4 * int(self.nodes[-1]) - len(self.sims)
        self.n_segments = int(self.nodes[-1]) - len(self.sims)
        self._shapes = ((self.n_rows, 3), (int(self.nodes[-1]), 3),
                        (kernels.LINE_ROWS, self.n_segments), (len(self.sims), 2, 3))
        self._work = np.empty((len(self.sims), kernels.N_WORK))
        self._made: tuple = ()                  # the states of the last call and their array
        self._packed: np.ndarray | None = None

    def applies(self) -> bool:
        """Whether every line steps as its compiled advance would: numba, equal steps, the
        simulator's own step, scheme and settings, one longest step (the lines may be
        changed after)."""
        dt_max = self.sims[0].dt_max
        for sim, (scheme, settings) in zip(self.sims, self._schemes):
            if (sim.adaptive or sim.backend != "numba" or type(sim)._newton_step
                    is not _NEWTON_STEP or sim.scheme is not scheme
                    or sim._settings[0] is not settings or sim.dt_max != dt_max):
                return False
        return True

    # ---------------------------------------------------------------- calls
    def along(self, time, path):
        """The lines advanced to ``time`` along the pose path ``path`` (as each line's
        ``advance_path`` along its body point's path); the vessel force (3,) and the
        path's (pose, rate, acceleration) at ``time``, or None (nothing changed) where
        the call cannot finish here."""
        times, span, n = self._times(time)
        try:
            poses = np.array([path(t) for t in times[1:]], dtype=float)
        except (TypeError, ValueError):
            return None                     # the lines' path says what is wrong
        if poses.shape != (n, 3, 6):
            return None
        out = self._advance_along(self._state0(), np.array(times), poses)
        loads = self._commit(out, time, span, n)
        return None if loads is None else (*loads, poses[-1])

    def to(self, time: float, pose: np.ndarray, rate: np.ndarray, linear: bool):
        """The lines advanced to ``time`` with the vessel arriving at ``pose`` (as each
        line's ``advance`` to its body point, with its velocity at ``rate`` unless
        ``linear``); the vessel force and moment (3,) each, or None as
        :meth:`along`."""
        times, span, n = self._times(time)
        out = self._advance_to(self._state0(), np.array(times), pose, rate, linear)
        return self._commit(out, time, span, n)

    # ---------------------------------------------------------------- internals
    def _times(self, time):
        """The ends of the equal steps (as the line simulators' compiled advance)."""
        start = self.sims[0]._state.time
        span = time - start
        n = max(1, math.ceil(span / self.sims[0].dt_max * (1 - 1e-12)))
        times = [start + span * k / n for k in range(n)]
        times.append(time)
        return times, span, n

    def _state0(self) -> np.ndarray:
        """The lines' states packed (the array of the last call when they are its
        states)."""
        states = [sim._state for sim in self.sims]
        made = self._made
        if made and all(a is b for a, b in zip(states, made)):
            return self._packed
        return np.concatenate([np.concatenate((s.positions, s.velocities, s.accelerations,
                                               s.soil)) for s in states])

    def _outputs(self):
        """The arrays a call writes: fresh, but for the work counts (read at once)."""
        return (np.empty(self._shapes[0]), np.empty(self._shapes[1]),
                np.empty(self._shapes[2]), np.empty(self._shapes[3]), self._work, np.empty(3),
                np.empty(3))

    def _advance_along(self, state0, times, poses):
        out = self._outputs()
        status = self._kernels.advance_along_poses(
            state0, times, poses, self.points, self.axes, self.nodes, self.currents,
            self.seg, self.node, self.par, self.cz, self.cvel, self.scheme, self.settings,
            self.reach, self.path, *out)
        return out if status == self._kernels.DONE else None

    def _advance_to(self, state0, times, pose, rate, linear):
        out = self._outputs()
        status = self._kernels.advance_to_pose(
            state0, times, pose, rate, linear, self.points, self.axes, self.nodes,
            self.currents, self.seg, self.node, self.par, self.cz, self.cvel, self.scheme,
            self.settings, self.reach, self.path, *out)
        return out if status == self._kernels.DONE else None

    def _commit(self, out, time, span, n):
        """Hand each line its state, result and work (as its own compiled advance does,
        :meth:`moorline.kernels.dynamics.CompiledAdvance._adopt`: the state on its rows
        of the packed array, the result's arrays made when first read, its end tensions
        the kernel's); the vessel force."""
        if out is None:
            return None
        packed, node_force, lines, tdp, work, force, moment = out
        dt = span / n
        made = []
        for (sim, rows), (_, iterations, residual, evaluations, factorisations, fairlead,
                          anchor, touchdown, embedded, unstretched) in zip(self._views,
                                                                           work.tolist()):
            old = sim._state
            state = SimulatorState.on_rows(time, packed[rows[0]], old.step, old.error)
            stats = sim.stats
            stats.evaluations += int(evaluations)
            stats.factorisations += int(factorisations)
            stats.took(dt, n)
            sim._install(state, compiled_result((_line_views, packed, node_force, lines, tdp,
                                                 rows), int(iterations), residual, time,
                                                fairlead, anchor, touchdown, embedded,
                                                unstretched))
            made.append(state)
        self._made, self._packed = tuple(made), packed
        return force, moment


def _line_views(packed: np.ndarray, node_force: np.ndarray, lines: np.ndarray,
                tdp: np.ndarray, rows: tuple):
    """The arrays of a line's result of :meth:`CompiledLines._commit` from the call's
    outputs, as :func:`moorline.results.line_result` (``owned``) makes them: copies of
    the shown ones (positions, velocities, segment tension, fairlead and anchor force; the
    call's arrays are written by nobody later), the touchdown point, the force there and
    the segment lengths the call computed, and the arguments of
    :func:`moorline.results._derived` on the call's own rows."""
    _, positions, velocities, nodes, segments, i, unstretched, mudline = rows
    y, tension, force = packed[positions], lines[0, segments], node_force[nodes]
    return ({"positions": y.copy(), "velocities": packed[velocities].copy(),
             "segment_tension": tension.copy(), "fairlead_force": force[-1].copy(),
             "anchor_force": force[0].copy(), "tdp_position": tdp[i, 0],
             "tdp_force": tdp[i, 1], "_length": lines[2, segments]},
            (y, tension, force, lines[1, segments], unstretched, mudline))


def compiled_lines(sims, points, order: str) -> CompiledLines | None:
    """The compiled advance of the line simulators ``sims`` (loaded, or compiled, here,
    once per process), or None unless every line runs the numba backend and the kernels
    are usable here (:func:`moorline.kernels.system.usable`)."""
    if not all(sim.backend == "numba" for sim in sims):
        return None
    from ..kernels import system as kernels
    if not _WARM:
        if not kernels.usable():
            return None
        kernels.warm()
        _WARM.append(True)
    from .kinematics import _AXES
    return CompiledLines(sims, points, _AXES[order])


#: Non-empty once this process has loaded (or compiled) the kernels.
_WARM: list[bool] = []
