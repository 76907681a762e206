"""The compiled error-controlled step loop: the controller of
:mod:`moorline.dynamics.control` (the step's error estimate, accept or reject, the next
step within [dt_min, dt_max], the saved proposal and error) in one compiled call per
``advance`` along a :class:`~moorline.dynamics.paths.FairleadPath` (``advance``) or a
:class:`~moorline.motions.Surge` or :class:`~moorline.motions.Harmonic` path
(``advance_path``), each step solved by
:func:`moorline.kernels.step.step_into` in the stepper's workspace.

Bit for bit the Python controller's (``tests/test_adaptive_kernel.py``): the same IEEE
operations in the same order, which means

- the paths with ``pow`` for their powers as Python's ``s**3`` (glibc's ``pow(s, 2.0)``
  is not always ``s * s``; the exponents come in the packed path, so that LLVM cannot
  turn them into products), and libm's ``sin`` and ``cos``, as Python's ``math``;
- numpy's ``einsum('ij,ij->i')`` over rows of 3 as x and z first, then y
  (:mod:`moorline.kernels.derived`);
- ``np.mean`` as numpy's pairwise sum (blocks of 8 partial sums up to 128 entries, halves
  rounded to a multiple of 8 above) over the count.

A step whose Newton iteration fails returns to Python with the state at its start and the
proposal it was tried at; the simulator retries it with substeps
(:meth:`~moorline.dynamics.simulator.LineSimulator._step_with_retries`) and calls this
again for the rest of the span.
"""
from __future__ import annotations

import math

import numpy as np

from .jit import kernel
from .step import CONVERGED, step_into

# entries of the packed ``control``
(RTOL, ATOL, DT_MIN, SAFETY, GROW, SHRINK, K_I, K_P, DT_MAX, E_BETA, HEAVIEST,
 RETRY_EXP) = range(12)
N_CONTROL = 12
# entries of the packed ``path``: its kind, the exponents 2 and 3 (as data, so that LLVM
# cannot turn the powers into products), then by kind
KIND, TWO, THREE = 0, 1, 2
HERMITE, SURGE, HARMONIC = 0.0, 1.0, 2.0
T0, T1, P0, P1, V0, V1 = 3, 4, 5, 8, 11, 14          # FairleadPath
SPAN, OMEGA, ORIGIN, AMPLITUDE, UNIT, PHASE = 3, 4, 5, 8, 9, 12   # Surge, Harmonic
N_PATH = 17


def pack_control(control, scheme, dt_max: float, heaviest: float) -> np.ndarray:
    """The packed ``control`` of a :class:`~moorline.dynamics.control.StepControl`."""
    out = np.zeros(N_CONTROL)
    out[RTOL], out[ATOL], out[DT_MIN] = control.rtol, control.atol, control.dt_min
    out[SAFETY], out[GROW], out[SHRINK] = control.safety, control.grow, control.shrink
    out[K_I], out[K_P], out[DT_MAX] = control.k_i, control.k_p, dt_max
    out[E_BETA] = abs(scheme.beta - 1.0 / 6.0)
    out[HEAVIEST] = heaviest
    out[RETRY_EXP] = -1.0 / 3.0
    return out


def pack_path(path) -> np.ndarray | None:
    """The packed ``path`` of a :class:`~moorline.dynamics.paths.FairleadPath` or of a
    :class:`~moorline.motions.MotionPath` of a :class:`~moorline.motions.Surge` or
    :class:`~moorline.motions.Harmonic` (None for any other path: it runs the Python
    controller)."""
    from ..dynamics.paths import FairleadPath
    from ..motions import Harmonic, MotionPath, Surge
    out = np.zeros(N_PATH)
    out[TWO], out[THREE] = 2.0, 3.0
    if type(path) is FairleadPath:
        out[KIND], out[T0], out[T1] = HERMITE, path.t0, path.t1
        for start, rows in zip((P0, P1, V0, V1), path._rows):
            out[start:start + 3] = rows
        return out
    if type(path) is not MotionPath or type(path.motion) not in (Surge, Harmonic):
        return None
    motion = path.motion
    out[SPAN] = motion.ramp_periods * motion.period
    out[OMEGA] = 2 * np.pi / motion.period
    out[ORIGIN:ORIGIN + 3] = path._origin
    if type(motion) is Surge:
        out[KIND], out[AMPLITUDE] = SURGE, motion.amplitude
        out[UNIT:UNIT + 3] = motion._unit
    else:
        out[KIND] = HARMONIC
        out[UNIT:UNIT + 3] = motion.amplitude
        out[PHASE:PHASE + 3] = motion.phase
    return out


@kernel
def fairlead_motion(path, t, motion):
    """The packed ``path`` at ``t`` [s] into ``motion`` (3, 3): position, velocity and
    acceleration, as the path's own ``__call__``."""
    if path[KIND] == HERMITE:
        hermite(path, t, motion)
        return
    # moorline.motions.smooth_ramp
    span, two, three = path[SPAN], path[TWO], path[THREE]
    if span <= 0 or t >= span:
        r, dr, ddr = 1.0, 0.0, 0.0
    else:
        s = _pymax(t, 0.0) / span
        r, dr, ddr = 3 * s ** two - 2 * s ** three, 6 * s * (1 - s) / span, \
            (6 - 12 * s) / span ** two
    omega = path[OMEGA]
    if path[KIND] == SURGE:
        x, v, a = _sine(path[AMPLITUDE], omega, 0.0, t, r, dr, ddr)
        for p in range(3):
            e = path[UNIT + p]
            motion[0, p] = path[ORIGIN + p] + x * e
            motion[1, p] = v * e
            motion[2, p] = a * e
        return
    for p in range(3):
        x, v, a = _sine(path[UNIT + p], omega, path[PHASE + p], t, r, dr, ddr)
        motion[0, p] = path[ORIGIN + p] + x
        motion[1, p] = v
        motion[2, p] = a


@kernel
def _sine(amplitude, omega, phase, t, r, dr, ddr):
    """:func:`moorline.motions._sine`."""
    sn, cs = math.sin(omega * t + phase), math.cos(omega * t + phase)
    return (amplitude * r * sn, amplitude * (dr * sn + r * omega * cs),
            amplitude * (ddr * sn + 2 * dr * omega * cs - r * omega * omega * sn))


@kernel
def hermite(path, t, motion):
    """``FairleadPath(...)(t)`` into ``motion`` (3, 3): position, velocity, acceleration."""
    two, three = path[TWO], path[THREE]
    h = path[T1] - path[T0]
    s = (t - path[T0]) / h
    s2, s3 = s ** two, s ** three
    h00, h10, h01, h11 = 2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2
    d00, d10, d01, d11 = 6 * s2 - 6 * s, 3 * s2 - 4 * s + 1, -6 * s2 + 6 * s, 3 * s2 - 2 * s
    a00, a10, a01, a11 = 12 * s - 6, 6 * s - 4, -12 * s + 6, 6 * s - 2
    h2 = h ** two
    for p in range(3):
        p0, p1, v0, v1 = path[P0 + p], path[P1 + p], path[V0 + p], path[V1 + p]
        m0, m1 = v0 * h, v1 * h
        motion[0, p] = h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1
        motion[1, p] = (d00 * p0 + d10 * m0 + d01 * p1 + d11 * m1) / h
        motion[2, p] = (a00 * p0 + a10 * m0 + a01 * p1 + a11 * m1) / h2


@kernel
def _block_sum(a, lo, n):
    """numpy's pairwise sum of ``a[lo:lo + n]`` for n <= 128: one by one below 8 entries,
    else eight partial sums combined as a tree, then the rest one by one."""
    if n < 8:
        res = -0.0
        for i in range(n):
            res += a[lo + i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - n % 8:
        k = lo + i
        r0 += a[k]
        r1 += a[k + 1]
        r2 += a[k + 2]
        r3 += a[k + 3]
        r4 += a[k + 4]
        r5 += a[k + 5]
        r6 += a[k + 6]
        r7 += a[k + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@kernel
def pairwise_sum(a, lo, n):
    """numpy's pairwise sum of ``a[lo:lo + n]`` (``np.add.reduce`` of a contiguous
    float64 array, whose ``np.mean`` is this over n): above 128 entries the sum of the
    halves, the first rounded down to a multiple of 8. Its recursion is walked with a
    stack here (numba's disk cache of a recursive kernel crashes when loaded)."""
    if n <= 128:
        return _block_sum(a, lo, n)
    los, ns = np.empty(64, dtype=np.int64), np.empty(64, dtype=np.int64)
    left, right_next = np.empty(64), np.zeros(64, dtype=np.bool_)
    sp = 0
    los[0], ns[0] = lo, n
    while True:
        m = ns[sp]
        if m > 128 and not right_next[sp]:          # split: the first half first
            half = m // 2
            half -= half % 8
            los[sp + 1], ns[sp + 1], right_next[sp + 1] = los[sp], half, False
            sp += 1
            continue
        v = _block_sum(a, los[sp], m)
        sp -= 1
        while sp >= 0 and right_next[sp]:            # both halves done
            v = left[sp] + v
            sp -= 1
        if sp < 0:
            return v
        left[sp], right_next[sp] = v, True          # the first half done: the second
        m = ns[sp]
        half = m // 2
        half -= half % 8
        los[sp + 1], ns[sp + 1], right_next[sp + 1] = los[sp] + half, m - half, False
        sp += 1


@kernel
def step_error(control, axial, dt, y1, a0, a1, tension, squares):
    """:meth:`StepControl.error` of a step of ``dt`` [s] ending at positions ``y1`` with
    accelerations ``a0`` -> ``a1`` and segment tensions ``tension``; ``squares``
    (n_seg,) workspace."""
    n_seg = y1.shape[0] - 1
    c = control[E_BETA] * dt * dt
    for j in range(n_seg):
        dx = y1[j + 1, 0] - y1[j, 0]
        dy = y1[j + 1, 1] - y1[j, 1]
        dz = y1[j + 1, 2] - y1[j, 2]
        ex = c * (a1[j + 1, 0] - a0[j + 1, 0]) - c * (a1[j, 0] - a0[j, 0])
        ey = c * (a1[j + 1, 1] - a0[j + 1, 1]) - c * (a1[j, 1] - a0[j, 1])
        ez = c * (a1[j + 1, 2] - a0[j + 1, 2]) - c * (a1[j, 2] - a0[j, 2])
        length = math.sqrt((dx * dx + dz * dz) + dy * dy)
        stretch = ((ex * dx + ez * dz) + ey * dy) / max(length, 1e-300)
        v = axial[j] * stretch
        squares[j] = v * v
    e_t = math.sqrt((0.0 + pairwise_sum(squares, 0, n_seg)) / n_seg)
    scale = tension[0]
    for j in range(1, n_seg):
        if tension[j] > scale:
            scale = tension[j]
    if control[HEAVIEST] > scale:
        scale = control[HEAVIEST]
    if 1.0 > scale:
        scale = 1.0
    return e_t / (control[RTOL] * scale + control[ATOL])


@kernel
def _pymax(a, b):
    """Python's ``max(a, b)`` of two floats."""
    return b if b > a else a


@kernel
def _pymin(a, b):
    """Python's ``min(a, b)`` of two floats."""
    return b if b < a else a


@kernel
def next_step(control, dt, error, previous):
    """:meth:`StepControl.next_step`."""
    error = _pymax(error, 1e-10)
    factor = (control[SAFETY] * error ** -(control[K_I] + control[K_P])
              * _pymax(previous, 1e-10) ** control[K_P])
    return dt * _pymin(control[GROW], _pymax(control[SHRINK], factor))


@kernel
def retry_step(control, dt, error):
    """:meth:`StepControl.retry_step`."""
    return dt * _pymax(control[SHRINK], control[SAFETY] * error ** control[RETRY_EXP])


@kernel
def controlled_steps(state0, t_start, time, step0, error0, proposal, path, control, axial,
                     scheme, settings, seg, node, par, cz, cvel, bufs, node_force, tension,
                     fraction, squares, motion,
                     w33n, w33s, w3n, w3s, w1s, dstrength, piv, flags, s33, s3):
    """Error-controlled steps from ``state0`` (packed as in
    :func:`moorline.kernels.step.advance_steps`) at ``t_start`` to ``time`` [s], the
    fairlead on the packed ``path`` (:func:`pack_path`): the loop of
    :func:`moorline.dynamics.control.controlled_steps`, starting with the step
    ``proposal`` [s], ``step0`` and ``error0`` the state's saved proposal and error.

    ``bufs`` (2, 4 n - 1, 3): the states, the one reached being ``bufs[index]``; the
    result arrays are those of its last step.

    Returns (status, index, time reached, its saved proposal and error, the proposal
    for the next step, accepted steps, rejected steps, the shortest accepted step (0:
    none), evaluations, factorisations, iterations and largest residual of the last step
    tried). When a step fails (status not CONVERGED) the time reached is its start.
    """
    rows = state0.shape[0]
    n = (rows + 1) // 4
    for i in range(rows):
        for p in range(3):
            bufs[0, i, p] = state0[i, p]
    cur = 0
    t = t_start
    dt_max, dt_min = control[DT_MAX], control[DT_MIN]
    accepted, rejected = 0, 0
    smallest = 0.0
    evaluations, factorisations = 0, 0
    iterations, residual = 0, 0.0
    while True:
        proposal = _pymin(proposal, dt_max)
        remaining = time - t
        pieces = max(1, math.ceil(remaining / proposal * (1 - 1e-12)))
        t_next = time if pieces == 1 else t + remaining / pieces
        dt = t_next - t
        fairlead_motion(path, t_next, motion)
        x, y = bufs[cur], bufs[1 - cur]
        status, iterations, residual, ev, fa = step_into(
            x[:n], x[n:2 * n], x[2 * n:3 * n], x[3 * n:], dt, motion, scheme, settings,
            seg, node, par, cz, cvel, y[:n], y[n:2 * n], y[2 * n:3 * n], y[3 * n:],
            node_force, tension, fraction, w33n, w33s, w3n, w3s, w1s, dstrength, piv,
            flags, s33, s3)
        evaluations += ev
        factorisations += fa
        if status != CONVERGED:
            return (status, cur, t, step0, error0, proposal, accepted, rejected, smallest,
                    evaluations, factorisations, iterations, residual)
        error = step_error(control, axial, dt, y[:n], x[2 * n:3 * n], y[2 * n:3 * n],
                           tension, squares)
        if error > 1.0 and dt > dt_min * (1 + 1e-9):
            rejected += 1
            proposal = _pymax(retry_step(control, dt, error), dt_min)
            continue
        accepted += 1
        if smallest == 0.0 or dt < smallest:
            smallest = dt
        following = next_step(control, dt, error, error0)
        if pieces == 1 and dt < proposal:      # cut short by the end of the call
            following = _pymax(following, proposal) if following >= dt else following
        step0 = _pymax(_pymin(following, dt_max), dt_min)
        error0 = _pymax(error, 1e-4)
        cur = 1 - cur
        t = t_next
        if pieces == 1:
            return (status, cur, t, step0, error0, step0, accepted, rejected, smallest,
                    evaluations, factorisations, iterations, residual)
        proposal = step0
