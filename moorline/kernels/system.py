"""The compiled advance of every line of a mooring system in one call: the fairlead
motions from the vessel's pose (:func:`moorline.kernels.kinematics.body_point_motion`) or
from each fairlead's Hermite path, each line's equal steps
(:func:`moorline.kernels.step.advance_steps`, each line in its own rows of the packed
arrays) and the vessel's force, the counterpart of
:meth:`moorline.system.simulator.SystemSimulator.advance_path` and ``advance`` over the
lines' :class:`~moorline.dynamics.LineSimulator` (the same operations in the same order:
bit for bit the same states, results and work counts).

It does only what cannot fail: when a line's end point leaves its reach (or is not finite)
or a step does not converge it stops and says so, having written nothing but its own
fresh output arrays, and the caller takes the step-by-step path of the line simulators
(their checks, retries with substeps and errors) from the same start.

Packed arrays (line i of ``n_i`` nodes; ``nodes`` (N + 1,) the cumulative node counts):
the state rows ``4 nodes[i] - i`` to ``4 nodes[i + 1] - i - 1`` (positions, velocities,
accelerations, soil forces, as ``advance_steps`` packs one line), the node rows
``nodes[i]`` to ``nodes[i + 1]``, the segment rows ``nodes[i] - i`` to
``nodes[i + 1] - i - 1``, the current profile rows ``currents[i]`` to ``currents[i + 1]``; ``scheme`` and ``settings`` (N, 4) each line's
as ``advance_steps`` takes them.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .cache import SHIPPED
from .derived import embedded_lengths, tdp_into
from .jit import kernel, spliced
from .kinematics import body_point_motion
from .layout import MUDLINE, L
from .loads import norm3
from .paths import TWO, fill_hermite, hermite, hermite_template, within_reach
from .step import CONVERGED, advance_steps, workspace

#: Status of a call: every line stepped to the end; a line's end point out of its reach
#: (or not finite); a line's step that did not converge (the caller takes over).
DONE, OUT_OF_REACH, NOT_CONVERGED = 0, 1, 2
#: ``reach`` (per line): the rows of :func:`moorline.kernels.paths.reach_of`.
#: Columns of ``work`` (per line): steps done, iterations and residual of the last step,
#: evaluations and factorisations of all its steps, and on success the fairlead, anchor and
#: touchdown point tensions [N] (:func:`moorline.kernels.loads.norm3` of their forces) and
#: the embedded stretched and unstretched lengths [m]
#: (:func:`moorline.kernels.derived.embedded_lengths`).
(DONE_STEPS, ITERATIONS, RESIDUAL, EVALUATIONS, FACTORISATIONS, FAIRLEAD_TENSION,
 ANCHOR_TENSION, TDP_TENSION, EMBEDDED, EMBEDDED_UNSTRETCHED) = range(10)
N_WORK = 10
#: Rows of ``lines``: the segment tension, embedded fraction and length at the end.
LINE_ROWS = 3


@kernel
def advance_along_poses(state0, times, poses, points, axes, nodes, currents, seg, node,
                        par, cz, cvel, scheme, settings, reach, path, state1, node_force,
                        lines, tdp, work, force, moment):
    """Every line's equal steps from ``times[0]`` to ``times[1]``, ... ``times[-1]`` [s],
    its fairlead the body point ``points[i]`` (body frame) of the pose, rate and
    acceleration ``poses[k]`` (3, 6) at the end of step k (the kinematics' Euler
    ``axes``); ``path`` a packed Hermite path (:func:`moorline.kernels.paths.hermite_template`:
    its exponents) as workspace.

    On success (:data:`DONE`)
    ``state1`` holds the lines' states at ``times[-1]``, ``node_force`` (F - M a) and
    ``lines`` (:data:`LINE_ROWS`) those of each line's last step, ``tdp`` (N, 2, 3) each
    line's touchdown point and the force there (:func:`moorline.kernels.derived.tdp_into`),
    ``work`` each line's work, ``force`` (3,) the sum of the fairlead forces (line by line, as numpy's
    sum over the lines) and ``moment`` (3,) their moment about the reference point (the
    pose's position at ``times[-1]``), as :func:`moorline.system.results.moment_of`.
    The status (:data:`DONE`, :data:`OUT_OF_REACH`,
    :data:`NOT_CONVERGED`).
    """
    steps = times.shape[0] - 1
    motions = np.empty((steps, 3, points.shape[0], 3))
    for k in range(steps):
        body_point_motion(poses[k, 0], poses[k, 1], poses[k, 2], points, axes, motions[k])
    origin = poses[steps - 1, 0, :3]
    return _advance_lines(state0, times, motions, origin, nodes, currents, seg, node, par,
                          cz, cvel, scheme, settings, reach, path[TWO], state1, node_force,
                          lines, tdp, work, force, moment)


@kernel
def advance_to_pose(state0, times, pose, rate, linear, points, axes, nodes, currents, seg,
                    node, par, cz, cvel, scheme, settings, reach, path, state1, node_force,
                    lines, tdp, work, force, moment):
    """:func:`advance_along_poses` with each fairlead moving from its last position and
    velocity (the state's) to the body point at ``pose`` (6,) with its velocity at the
    pose's ``rate`` (6,), along the cubic Hermite path of
    :class:`moorline.dynamics.paths.FairleadPath`; when ``linear``, along the chord
    (:meth:`FairleadPath.linear`: the rate unused but for the points' velocities
    reported)."""
    n_lines = points.shape[0]
    steps = times.shape[0] - 1
    end = np.empty((3, n_lines, 3))
    motions = np.empty((steps, 3, n_lines, 3))
    body_point_motion(pose, rate, np.zeros(6), points, axes, end)
    for i in range(n_lines):            # as the line simulator's check of the velocity
        for p in range(3):
            if not math.isfinite(end[1, i, p]):
                return OUT_OF_REACH
    t0, t1 = times[0], times[steps]
    origin = pose[:3]
    motion = np.empty((3, 3))
    for i in range(n_lines):
        n = nodes[i + 1] - nodes[i]
        r0 = 4 * nodes[i] - i
        tip, speed = r0 + n - 1, r0 + 2 * n - 1          # the fairlead's rows
        fill_hermite(path, t0, t1, state0[tip], end[0, i], state0[speed], end[1, i], linear)
        for k in range(steps):
            hermite(path, times[k + 1], motion)
            for p in range(3):
                for q in range(3):
                    motions[k, p, i, q] = motion[p, q]
    return _advance_lines(state0, times, motions, origin, nodes, currents, seg, node, par,
                          cz, cvel, scheme, settings, reach, path[TWO], state1, node_force,
                          lines, tdp, work, force, moment)


@spliced
def _advance_lines(state0, times, motions, origin, nodes, currents, seg, node, par, cz,
                   cvel, scheme, settings, reach, two, state1, node_force, lines, tdp, work,
                   force, moment):
    """The lines' steps along ``motions`` (steps, 3, N, 3), for both entries; ``origin``
    (3,) the vessel's reference point at the end; ``two`` the exponent 2 (as data, for
    :func:`moorline.kernels.paths.within_reach`)."""
    n_lines = nodes.shape[0] - 1
    steps = times.shape[0] - 1
    last = steps - 1
    for i in range(n_lines):                      # every end point checked before a step
        if not within_reach(reach[i], two, motions[last, 0, i, 0], motions[last, 0, i, 1],
                            motions[last, 0, i, 2]):
            return OUT_OF_REACH
    motion = np.empty((steps, 3, 3))
    sums = np.zeros(6)
    n = nodes[1] - nodes[0]
    w33n, w33s, w3n, w3s, w1s, dstrength, piv, flags, s33, s3 = workspace(n)
    for i in range(n_lines):
        a, b = nodes[i], nodes[i + 1]
        if b - a != n:                            # a workspace per line length met
            n = b - a
            w33n, w33s, w3n, w3s, w1s, dstrength, piv, flags, s33, s3 = workspace(n)
        for k in range(steps):
            for p in range(3):
                for q in range(3):
                    motion[k, p, q] = motions[k, p, i, q]
        r0, r1, s0, s1 = 4 * a - i, 4 * b - i - 1, a - i, b - i - 1
        c0, c1 = currents[i], currents[i + 1]
        status, done, iterations, residual, evaluations, factorisations = advance_steps(
            state0[r0:r1], times, motion, scheme[i], settings[i], seg[s0:s1], node[a:b], par[i],
            cz[c0:c1], cvel[c0:c1], state1[r0:r1], node_force[a:b], lines[0, s0:s1],
            lines[1, s0:s1], w33n, w33s, w3n, w3s, w1s, dstrength, piv, flags, s33, s3)
        work[i, DONE_STEPS] = done
        work[i, ITERATIONS] = iterations
        work[i, RESIDUAL] = residual
        work[i, EVALUATIONS] = evaluations
        work[i, FACTORISATIONS] = factorisations
        if status != CONVERGED:
            return NOT_CONVERGED
        work[i, FAIRLEAD_TENSION] = norm3(node_force[b - 1])
        work[i, ANCHOR_TENSION] = norm3(node_force[a])
        length = w1s[0]             # the loads' segment lengths at the end positions
        for j in range(s1 - s0):
            lines[2, s0 + j] = length[j]
        tdp_into(state1[r0:r0 + b - a], lines[0, s0:s1], node_force[a:b], lines[2, s0:s1],
                 par[i, MUDLINE], tdp[i, 0], tdp[i, 1])
        work[i, TDP_TENSION] = norm3(tdp[i, 1])
        work[i, EMBEDDED], work[i, EMBEDDED_UNSTRETCHED] = embedded_lengths(
            lines[2, s0:s1], lines[1, s0:s1], seg[s0:s1, L])
        for p in range(3):           # numpy's order: the first line's, then each added
            force[p] = node_force[b - 1, p] if i == 0 else force[p] + node_force[b - 1, p]
        # the moment about the reference point, sum_i a_i x f_i, in the order of
        # moorline.system.results.moment_of
        tip = r0 + b - a - 1
        a0, a1, a2 = (state1[tip, 0] - origin[0], state1[tip, 1] - origin[1],
                      state1[tip, 2] - origin[2])
        f0, f1, f2 = node_force[b - 1, 0], node_force[b - 1, 1], node_force[b - 1, 2]
        sums[0] += a1 * f2
        sums[1] += a2 * f1
        sums[2] += a2 * f0
        sums[3] += a0 * f2
        sums[4] += a0 * f1
        sums[5] += a1 * f0
    moment[0], moment[1], moment[2] = sums[0] - sums[1], sums[2] - sums[3], sums[4] - sums[5]
    return DONE


def warm() -> None:
    """Load (or compile) both entries for calls from Python (the types of every system's
    call): one call each on a toy line whose pose is not finite, so that it returns at
    once, having stepped nothing."""
    n, nan = 4, np.full(6, np.nan)
    par = np.zeros((1, 16))
    state, times = np.zeros((4 * n - 1, 3)), np.array([0.0, 1.0])
    nodes, currents = np.array([0, n]), np.array([0, 1])
    lines = (np.zeros((1, 3)), np.array([2, 1, 0]), nodes, currents, np.ones((n - 1, 8)),
             np.ones((n, 3)), par, np.zeros(1), np.zeros((1, 3)), np.zeros((1, 4)),
             np.zeros((1, 4)), np.zeros((1, 5)), hermite_template())
    outputs = (np.empty((4 * n - 1, 3)), np.empty((n, 3)), np.empty((LINE_ROWS, n - 1)),
               np.empty((1, 2, 3)), np.empty((1, N_WORK)), np.empty(3), np.empty(3))
    advance_along_poses(state, times, np.full((1, 3, 6), np.nan), *lines, *outputs)
    advance_to_pose(state, times, nan, nan.copy(), True, *lines, *outputs)


def usable(kernels: Path | None = None) -> bool:
    """Whether a simulator may use these kernels, loading (or compiling) them when it is
    made: everywhere but in a copy of the package that ships a kernel cache (an FMU's,
    :mod:`moorline.kernels.cache`) without them, where they would compile at every
    instantiation (a system's line simulators then step one line at a time, as before).
    ``kernels``: the kernels' folder (default this one's)."""
    folder = Path(__file__).resolve().parent if kernels is None else Path(kernels)
    shipped = folder / SHIPPED
    return not shipped.is_dir() or any(shipped.glob("system.*.nbi"))
