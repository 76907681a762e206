"""The compiled error-controlled step loop: the controller of
:mod:`moorline.dynamics.control` (the step's error estimate, accept or reject, the next
step within [dt_min, dt_max], the saved proposal and error) in one compiled call per
``advance`` along a :class:`~moorline.dynamics.paths.FairleadPath` (``advance``) or a
:class:`~moorline.motions.Surge` or :class:`~moorline.motions.Harmonic` path
(``advance_path``), each step solved by
:func:`moorline.kernels.step.step_into` in the stepper's workspace.

Bit for bit the Python controller's (``tests/test_adaptive_kernel.py``): the same IEEE
operations in the same order, which means

- the paths of :mod:`moorline.kernels.paths` (packed by its ``pack_path``);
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
from .paths import fairlead_motion
from .paths import pymax as _pymax
from .paths import pymin as _pymin
from .step import CONVERGED, step_into

# entries of the packed ``control``
(RTOL, ATOL, DT_MIN, SAFETY, GROW, SHRINK, K_I, K_P, DT_MAX, E_BETA, HEAVIEST,
 RETRY_EXP) = range(12)
N_CONTROL = 12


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
