"""The compiled entries of :meth:`moorline.dynamics.LineSimulator.advance_path` and
:meth:`~moorline.dynamics.LineSimulator.advance` with equal internal steps: the ends of
the steps, the fairlead's motion at each (:mod:`moorline.kernels.paths`: a packed path,
or the cubic Hermite path from the state's fairlead to a target), the end point's reach
check, the steps (:func:`moorline.kernels.step.advance_steps`) and the copies the call's
result shows, in one compiled call with few arrays (a numba call costs ~60 ns per array
it is given).

Its arrays: ``state0`` the packed state (as ``advance_steps``), ``fixed`` the line, its
scheme, settings and reach in one float array (:func:`pack_fixed`), ``out``
(:func:`out_rows` of n nodes, 3): the state at the end (4 n - 1 rows, as ``advance_steps``
packs one), then the result's copies of the positions and velocities (n rows each), the
node forces F - M a (n rows), the fairlead force, the anchor force, the touchdown point
and the line's force there (one row each, :func:`moorline.kernels.derived.tdp_into`);
``lines`` (4, n - 1): the segment tension, embedded fraction, the result's copy of the
tension and the segment lengths at the end; ``scratch`` (:func:`scratch_for`) for the step
ends and motions; the stepper's workspace (:func:`moorline.kernels.step.workspace`). The
entries allocate nothing, so they are compiled without numba's reference counting
(:func:`moorline.kernels.jit.unmanaged`: their call from Python costs half as much per
array).

A call that cannot be made here (the end point out of reach or not finite, a velocity not
finite, the end time not after the start) returns :data:`REFUSED` having written nothing:
the simulator's Python path then says what is wrong, as before. A step that does not
converge returns NOT_CONVERGED with ``out``'s state at its start, as ``advance_steps``.
"""
from __future__ import annotations

import math

import numpy as np

from .derived import embedded_lengths, tdp_into
from .jit import inlined, spliced, unmanaged
from .layout import MUDLINE, L
from .loads import norm3
from .paths import (HERMITE, KIND, N_PATH, P1, THREE, TWO, V1, fairlead_motion,
                    fill_hermite, hermite_template, within_reach)
from .step import CONVERGED, advance_steps

#: Status of a call the simulator's Python path must make instead (nothing written), and
#: of a call whose ``scratch`` is too short for its steps (nothing written: the steps
#: needed in place of the steps done).
REFUSED, MORE_STEPS = -1, -2
#: Header entries of ``fixed``: the node count and the lengths of its blocks.
NODES, SEG_COLS, N_SCHEME, N_SETTINGS, N_PARS, N_CURRENT = range(6)
N_HEADER = 6
#: After the header: the exponents 2 and 3 (as data, :mod:`.paths`), the reach
#: (:func:`moorline.kernels.paths.reach_of`), then the scheme, the settings, seg, node,
#: par, cz, cvel.
EXPONENTS, REACH = N_HEADER, N_HEADER + 2
N_REACH = 5


def pack_fixed(line, scheme: np.ndarray, settings: np.ndarray, reach) -> np.ndarray:
    """``fixed`` of a line's kernel arrays ``line`` (seg, node, par, cz, cvel: a
    :class:`~moorline.kernels.line.KernelLine`'s), its packed scheme and settings
    (:meth:`~moorline.kernels.dynamics.CompiledStepper._pack`) and its reach row
    (:func:`moorline.kernels.paths.reach_of`)."""
    seg, node, par, cz, cvel = line
    header = [len(node), seg.shape[1], len(scheme), len(settings), len(par), len(cz)]
    return np.concatenate([np.array(header, dtype=float), [2.0, 3.0], reach, scheme,
                           settings, seg.ravel(), node.ravel(), par, cz, cvel.ravel()])


def out_rows(n: int) -> int:
    """Rows of ``out`` for a line of ``n`` nodes."""
    return 7 * n + 3


#: Rows of ``lines``.
LINE_ROWS = 4


@unmanaged
def _unpack(fixed):
    """The arrays of ``fixed`` (views)."""
    n = int(fixed[NODES])
    cols, n_scheme, n_settings = int(fixed[SEG_COLS]), int(fixed[N_SCHEME]), int(fixed[N_SETTINGS])
    n_par, m = int(fixed[N_PARS]), int(fixed[N_CURRENT])
    o = REACH + N_REACH
    scheme = fixed[o:o + n_scheme]
    o += n_scheme
    settings = fixed[o:o + n_settings]
    o += n_settings
    seg = fixed[o:o + (n - 1) * cols].reshape((n - 1, cols))
    o += (n - 1) * cols
    node = fixed[o:o + 3 * n].reshape((n, 3))
    o += 3 * n
    par = fixed[o:o + n_par]
    o += n_par
    cz = fixed[o:o + m]
    o += m
    cvel = fixed[o:o + 3 * m].reshape((m, 3))
    return scheme, settings, fixed[REACH:REACH + N_REACH], seg, node, par, cz, cvel


@unmanaged
def _times(start, time, dt_max, times):
    """The ends of the equal steps from ``start`` to ``time`` no longer than ``dt_max``
    (as :meth:`LineSimulator._equal_steps`) into ``times[:steps + 1]``; the number of
    steps, or minus it when ``times`` is too short for them (nothing written)."""
    span = time - start
    steps = max(1, int(math.ceil(span / dt_max * (1 - 1e-12))))
    if steps + 1 > times.shape[0]:
        return -steps
    for k in range(steps):
        times[k] = start + span * k / steps
    times[steps] = time
    return steps


@unmanaged
def _scratch(scratch):
    """The views of ``scratch`` (:func:`scratch_for`): a packed path, the step ends and the
    fairlead's motions."""
    cap = (scratch.shape[0] - N_PATH - 1) // 10
    o = N_PATH + cap + 1
    return scratch[:N_PATH], scratch[N_PATH:o], scratch[o:o + 9 * cap].reshape((cap, 3, 3))


def scratch_for(steps: int) -> np.ndarray:
    """The ``scratch`` of the entries for calls of up to ``steps`` steps (a call of more
    returns :data:`MORE_STEPS` and the steps it needs, having written nothing)."""
    return np.zeros(N_PATH + 1 + 10 * steps)


@unmanaged
def along_path(state0, start, time, dt_max, path, fixed, out, lines, scratch,
               w33n, w33s, w3n, w3s, w1s, dstrength, piv, flags, s33, s3):
    """The equal steps from ``start`` to ``time`` [s], no longer than ``dt_max``, the
    fairlead on the packed ``path``; (status, steps done, iterations and residual of the
    last step tried, evaluations, factorisations, and on success the fairlead, anchor and
    touchdown point tensions [N], the magnitudes of their forces as
    :func:`moorline.results._magnitude` computes them, and the embedded stretched and
    unstretched lengths [m], :func:`moorline.kernels.derived.embedded_lengths`)."""
    if not (time > start and time - start < math.inf):
        return _unfinished(REFUSED, 0, 0, 0.0, 0, 0)
    _, times, motions = _scratch(scratch)
    steps = _times(start, time, dt_max, times)
    if steps < 0:
        return _unfinished(MORE_STEPS, -steps, 0, 0.0, 0, 0)
    for k in range(steps):
        fairlead_motion(path, times[k + 1], motions[k])
    end = motions[steps - 1, 0]
    return _steps(state0, times[:steps + 1], motions[:steps], fixed, out, lines, w33n, w33s,
                  w3n, w3s, w1s, dstrength, piv, flags, s33, s3, end[0], end[1], end[2])


@unmanaged
def to_point(state0, start, time, dt_max, x, y, z, vx, vy, vz, linear, fixed, out, lines,
             scratch, w33n, w33s, w3n, w3s, w1s, dstrength, piv, flags, s33, s3):
    """:func:`along_path` with the fairlead moving from the state's fairlead (its
    position and velocity) to (x, y, z) [m] with the velocity (vx, vy, vz) [m/s] at
    ``time`` along the cubic Hermite path of
    :class:`~moorline.dynamics.paths.FairleadPath`, or, when ``linear``, along the chord
    (:meth:`FairleadPath.linear`)."""
    if not (time > start and time - start < math.inf):
        return _unfinished(REFUSED, 0, 0, 0.0, 0, 0)
    n = (state0.shape[0] + 1) // 4
    if not linear and not (math.isfinite(vx) and math.isfinite(vy) and math.isfinite(vz)):
        return _unfinished(REFUSED, 0, 0, 0.0, 0, 0)
    path, times, motions = _scratch(scratch)
    steps = _times(start, time, dt_max, times)
    if steps < 0:
        return _unfinished(MORE_STEPS, -steps, 0, 0.0, 0, 0)
    path[KIND] = HERMITE
    path[TWO], path[THREE] = fixed[EXPONENTS], fixed[EXPONENTS + 1]
    path[P1], path[P1 + 1], path[P1 + 2] = x, y, z
    path[V1], path[V1 + 1], path[V1 + 2] = vx, vy, vz
    fill_hermite(path, start, time, state0[n - 1], path[P1:P1 + 3], state0[2 * n - 1],
                 path[V1:V1 + 3], linear)
    for k in range(steps):
        fairlead_motion(path, times[k + 1], motions[k])
    # the target is checked (LineSimulator.advance), not the path's end (the same point
    # where everything is finite)
    return _steps(state0, times[:steps + 1], motions[:steps], fixed, out, lines, w33n, w33s,
                  w3n, w3s, w1s, dstrength, piv, flags, s33, s3, x, y, z)


@inlined
def _unfinished(status, done, iterations, residual, evaluations, factorisations):
    """The outcome of a call that did not reach its end: its first six entries, and no
    tensions or embedded lengths (zeros)."""
    return (status, done, iterations, residual, evaluations, factorisations, 0.0, 0.0, 0.0,
            0.0, 0.0)


@spliced
def _steps(state0, times, motions, fixed, out, lines, w33n, w33s, w3n, w3s, w1s,
           dstrength, piv, flags, s33, s3, x, y, z):
    """The reach check of the end point (x, y, z) [m], the steps, and on success the
    result's copies, end tensions, touchdown point and embedded lengths (the segment
    lengths at the end positions are the last evaluation's:
    :func:`moorline.kernels.step.step_into`)."""
    n = (state0.shape[0] + 1) // 4
    scheme, settings, reach, seg, node, par, cz, cvel = _unpack(fixed)
    if not within_reach(reach, fixed[EXPONENTS], x, y, z):
        return _unfinished(REFUSED, 0, 0, 0.0, 0, 0)
    r = 4 * n - 1
    node_force = out[r + 2 * n:r + 3 * n]
    status, done, iterations, residual, evaluations, factorisations = advance_steps(
        state0, times, motions, scheme, settings, seg, node, par, cz, cvel, out[:r],
        node_force, lines[0], lines[1], w33n, w33s, w3n, w3s, w1s, dstrength, piv, flags,
        s33, s3)
    if status != CONVERGED:
        return _unfinished(status, done, iterations, residual, evaluations, factorisations)
    for i in range(n):
        for p in range(3):
            out[r + i, p] = out[i, p]
            out[r + n + i, p] = out[n + i, p]
    for p in range(3):
        out[r + 3 * n, p] = node_force[n - 1, p]
        out[r + 3 * n + 1, p] = node_force[0, p]
    length = w1s[0]                 # the loads' segment lengths at the end positions
    for j in range(n - 1):
        lines[2, j] = lines[0, j]
        lines[3, j] = length[j]
    tdp_into(out[:n], lines[0], node_force, lines[3], par[MUDLINE], out[r + 3 * n + 2],
             out[r + 3 * n + 3])
    stretched, unstretched = embedded_lengths(lines[3], lines[1], seg[:, L])
    return (status, done, iterations, residual, evaluations, factorisations,
            norm3(node_force[n - 1]), norm3(node_force[0]), norm3(out[r + 3 * n + 3]),
            stretched, unstretched)


def warm(line, workspace) -> None:
    """Load (or compile) both entries for calls from Python: one call each on the kernel
    arrays ``line`` (seg, node, par, cz, cvel) in ``workspace``, whose end time is not
    after its start (they return at once)."""
    n = len(line[1])
    fixed = pack_fixed(line, np.zeros(4), np.zeros(4), [0.0] * N_REACH)
    state, out = np.zeros((4 * n - 1, 3)), np.empty((out_rows(n), 3))
    lines = np.empty((LINE_ROWS, n - 1))
    scratch = scratch_for(1)
    along_path(state, 0.0, 0.0, 0.1, hermite_template(), fixed, out, lines, scratch,
               *workspace)
    to_point(state, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, True, fixed, out, lines,
             scratch, *workspace)
