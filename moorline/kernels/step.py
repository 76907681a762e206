"""The compiled Newton iteration of one time step, the counterpart of
:func:`moorline.dynamics.step.newton_step` (the same iteration, decisions and work counts):
plain corrections solved as an active set of taut and slack segments, a correction that
undoes the last halved, damped corrections after ``damped_after`` iterations, and the
loads at the step's end, all in one compiled call per step (the simulator's retries with
substeps call it again).
"""
from __future__ import annotations

import math

import numpy as np

from ..dynamics.step import STATE_PASSES
from ..newton import MIN_DAMPING, REVERSAL_COSINE
from .jit import inlined, kernel, unmanaged
from .layout import DAMPED, EA, HAS_SOIL, HEAVIEST, L
from .loads import (N_COEF, add_spring_upper, dot3, dynamic_force_into, dynamic_jacobian_into,
                    node_blocks, segment_blocks, zero2, zero3)
from .lu import _back, factor_block, factor_solve, solve

# status codes of a step (step_into) and of advance_steps
CONVERGED, NOT_CONVERGED = 0, 1
# entries of ``scheme``: alpha_m, alpha_f, beta, gamma; of ``settings``:
TOL, MAX_IT, MAX_STEP, DAMPED_AFTER = range(4)


@unmanaged
def _force_scale(tension, heaviest):
    """:func:`moorline.newton.force_scale` [N]."""
    big = tension[0]
    for j in range(1, len(tension)):
        if tension[j] > big:
            big = tension[j]
    return max(big, heaviest, 1.0)


@unmanaged
def _largest(res):
    """:func:`moorline.newton.largest_residual` (nan if any entry is)."""
    big = 0.0
    for i in range(res.shape[0]):
        for p in range(3):
            a = abs(res[i, p])
            if a != a:
                return a
            if a > big:
                big = a
    return big


@unmanaged
def _norm(x):
    """Euclidean norm of an (m, 3) array."""
    s = 0.0
    for i in range(x.shape[0]):
        for p in range(3):
            s += x[i, p] * x[i, p]
    return math.sqrt(s)


@unmanaged
def _capped(step, max_step):
    """Scale the Newton correction ``step`` (m, 3) so that no node moves more than
    ``max_step`` [m] (as :func:`moorline.newton.damped_step`); return its norm after."""
    longest = 0.0
    for i in range(step.shape[0]):
        rn = math.sqrt(step[i, 0] ** 2 + step[i, 1] ** 2 + step[i, 2] ** 2)
        if rn > longest:
            longest = rn
    if longest > max_step:
        scale = max_step / longest
        for i in range(step.shape[0]):
            for p in range(3):
                step[i, p] *= scale
    return _norm(step)


#: Workspace of a step (:func:`workspace`): how many arrays of each shape it stacks.
N_W33N, N_W33S, N_W3N, N_W3S, N_W1S = 8, 12, 25, 9, 2 + N_COEF


@kernel
def workspace(n):
    """The workspace arrays of :func:`step_into` and :func:`advance_steps` for a line of
    ``n`` nodes (a simulator allocates them once and reuses them; nothing in them carries
    over from one step to the next)."""
    n_seg = n - 1
    m1 = max(n - 2, 1)
    return (np.empty((N_W33N, n, 3, 3)), np.empty((N_W33S, n_seg, 3, 3)),
            np.empty((N_W3N, n, 3)), np.empty((N_W3S, n_seg, 3)), np.empty((N_W1S, n_seg)),
            np.empty((n_seg, 2)), np.empty((m1, 3), dtype=np.int64),
            np.empty((2, n_seg), dtype=np.bool_), np.empty((5, 3, 3)), np.empty((5, 3)))


@inlined
def _pack(y, v, a, soil, state):
    """Copy a state into the packed (4 n - 1, 3) array of :func:`advance_steps`."""
    n = y.shape[0]
    for i in range(n):
        for p in range(3):
            state[i, p] = y[i, p]
            state[n + i, p] = v[i, p]
            state[2 * n + i, p] = a[i, p]
    for j in range(n - 1):
        for p in range(3):
            state[3 * n + j, p] = soil[j, p]


@unmanaged
def advance_steps(state0, times, motions, scheme, settings, seg, node, par, cz, cvel,
                  state1, node_force, tension, fraction,
                  w33n, w33s, w3n, w3s, w1s, dstrength, piv, flags, s33, s3):
    """Steps from ``times[0]`` to ``times[1]``, ... ``times[-1]`` [s], the fairlead's
    position, velocity and acceleration at the end of step k in ``motions[k]`` (3, 3):
    :func:`step_into` in a loop, one compiled call for all the steps of an ``advance``.

    ``state0`` and ``state1`` (4 n - 1, 3) pack a state: positions, velocities,
    accelerations (n rows each) and the segment soil forces (n - 1 rows). On success
    ``state1`` is the state at ``times[-1]`` and the result arrays are those of the last
    step; when a step fails, ``state1`` is the state at its start (the end of the steps
    done) and the caller takes over.

    Returns (status, steps done, iterations and largest residual of the last step tried,
    evaluations, factorisations of all the steps tried).
    """
    n = (state0.shape[0] + 1) // 4
    steps = len(times) - 1
    evaluations = 0
    factorisations = 0
    status, iterations, residual = CONVERGED, 0, 0.0
    y0, v0, a0, soil0 = state0[:n], state0[n:2 * n], state0[2 * n:3 * n], state0[3 * n:]
    done = 0
    for k in range(steps):
        if k == steps - 1:
            y1, v1, a1, soil1 = state1[:n], state1[n:2 * n], state1[2 * n:3 * n], state1[3 * n:]
        else:
            b = 3 * (k % 2)                 # alternate buffers: a step never writes its input
            y1, v1, a1 = w3n[18 + b], w3n[19 + b], w3n[20 + b]
            soil1 = w3s[4 + k % 2]
        status, iterations, residual, ev, fa = step_into(
            y0, v0, a0, soil0, times[k + 1] - times[k], motions[k], scheme, settings, seg,
            node, par, cz, cvel, y1, v1, a1, soil1, node_force, tension, fraction, w33n,
            w33s, w3n, w3s, w1s, dstrength, piv, flags, s33, s3)
        evaluations += ev
        factorisations += fa
        if status != CONVERGED:               # y0 .. soil0 are never state1's rows
            _pack(y0, v0, a0, soil0, state1)
            break
        done += 1
        y0, v0, a0, soil0 = y1, v1, a1, soil1
    return status, done, iterations, residual, evaluations, factorisations


@unmanaged
def step_into(y0, v0, a0, soil0, dt, fairlead, scheme, settings,
              seg, node, par, cz, cvel,
              y1, v1, a1, soil1, node_force, tension, fraction,
              w33n, w33s, w3n, w3s, w1s, dstrength, piv, flags, s33, s3):
    """Solve one step of length ``dt`` [s] from (y0, v0, a0, soil0); ``fairlead`` (3, 3):
    the fairlead's position, velocity and acceleration at the step's end; in the workspace
    of :func:`workspace` (a step allocates nothing).

    On success writes the end state into y1, v1, a1, soil1 and the result arrays
    (node_force = F - M a at the end, tension, embedded fraction).

    Returns (status, iterations, largest residual, evaluations, factorisations).
    """
    n = y0.shape[0]
    n_seg = n - 1
    m = n - 2
    m1 = max(m, 1)
    alpha_m, alpha_f, beta, gamma = scheme[0], scheme[1], scheme[2], scheme[3]
    tol, max_it, max_step = settings[TOL], int(settings[MAX_IT]), settings[MAX_STEP]
    damped_after = int(settings[DAMPED_AFTER])
    has_soil = par[HAS_SOIL] != 0.0
    # workspace views
    # (the Newton matrix is symmetric: its lower blocks are the upper ones, see
    # dynamic_loads_into)
    jv_d, mass, j_d, s_d, c_d = w33n[1], w33n[2], w33n[3], w33n[4], w33n[5]
    jv_u, j_u, s_u, c_u = w33s[1], w33s[2], w33s[3], w33s[4]
    blocks, mblk, vecs, coef, bed = w33s[7:11], w33s[11], w3s[6:9], w1s[2:], w3n[24]
    lu, w = w33s[5][:m1], w33s[6][:m1]
    effect = w3n[0:5]
    force, change, y_g, v_g = w3n[5], w3n[6], w3n[7], w3n[8]
    pred, y_it, y_base = w3n[10], w3n[11], w3n[12]
    res, rhs, step, prev, trial = (w3n[13][:m], w3n[14][:m], w3n[15][:m], w3n[16][:m],
                                   w3n[17][:m])
    delta, tau, mid0, mid_disp = w3s[0], w3s[1], w3s[2], w3s[3]
    length, strength = w1s[0], w1s[1]
    assumed, after = flags[0], flags[1]
    k = s33[4]
    newton = s3[4]
    piv = piv[:m1]

    c_pred = dt * dt * (0.5 - beta)
    c_start = beta * dt * dt
    for i in range(n):
        for p in range(3):
            if i > 0:
                mid0[i - 1, p] = 0.5 * (y0[i - 1, p] + y0[i, p])
            guess = y0[i, p] + dt * v0[i, p] + c_pred * a0[i, p]
            pred[i, p] = guess
            y_it[i, p] = guess + c_start * a0[i, p]
    for p in range(3):
        y_it[0, p] = y0[0, p]
        y_it[n - 1, p] = fairlead[0, p]
    c_a = 1.0 / (beta * dt * dt)
    c_v = gamma / (beta * dt)
    wf, wm = 1.0 - alpha_f, 1.0 - alpha_m

    # ---- evaluate(y_it): a1, v1, loads at the alpha point, residual
    evaluations = 0
    factorisations = 0
    iteration = 0
    res_max = scale = 0.0
    has_prev = False
    status = NOT_CONVERGED
    need_eval = True
    while True:
        if need_eval:
            res_max, scale = _evaluate(
                y_it, y0, v0, a0, soil0, pred, mid0, dt, c_a, alpha_m, alpha_f, gamma, wf,
                wm, fairlead, seg, node, par, cz, cvel, a1, v1, y_g, v_g, mid_disp, delta,
                length, tau, fraction, strength, dstrength, tension, effect, force, mass,
                soil1, res, coef, vecs, mblk, bed)
            evaluations += 1
            need_eval = False
        if res_max <= tol * scale:
            status = CONVERGED
            break
        if iteration == max_it or not math.isfinite(res_max):
            break
        # the Newton matrix wf dF/dy + wf c_v dF/dv - wm c_a M of the last evaluation,
        # built only now (the evaluation that converges needs none)
        newton[0], newton[1], newton[2] = wf, wf * c_v, wm * c_a
        if damped_after >= 0 and iteration >= damped_after:
            dynamic_jacobian_into(par, tau, coef, bed, blocks, mass, newton, j_d, j_u, jv_d,
                                  jv_u)
            # Deuflhard's natural monotonicity test (moorline.newton.damped_step)
            factorisations += 1
            _floor(j_d, s_d)
            for i in range(m):
                for p in range(3):
                    rhs[i, p] = -res[i, p]
            if not factor_solve(s_d, j_u, j_u, lu, piv, w, rhs, step, True):
                break
            size = _capped(step, max_step)
            for i in range(n):
                for p in range(3):
                    y_base[i, p] = y_it[i, p]
            lam = 1.0
            while True:
                for i in range(m):
                    for p in range(3):
                        y_it[i + 1, p] = y_base[i + 1, p] + lam * step[i, p]
                res_max, scale = _evaluate(
                    y_it, y0, v0, a0, soil0, pred, mid0, dt, c_a, alpha_m, alpha_f, gamma,
                    wf, wm, fairlead, seg, node, par, cz, cvel, a1, v1, y_g, v_g, mid_disp,
                    delta, length, tau, fraction, strength, dstrength, tension, effect,
                    force, mass, soil1, res, coef, vecs, mblk, bed)
                evaluations += 1
                for i in range(m):
                    for p in range(3):
                        rhs[i, p] = -res[i, p]
                solve(j_u, lu, piv, w, rhs, trial)
                if _norm(trial) <= (1.0 - 0.25 * lam) * size or lam <= MIN_DAMPING:
                    break
                lam = max(0.5 * lam, MIN_DAMPING)
            iteration += 1
            continue
        # plain correction, solved as an active set of taut and slack segments
        for i in range(m):
            for p in range(3):
                rhs[i, p] = -res[i, p]
        if not _newton_solve(par, tau, coef, bed, blocks, mass, newton, j_d, j_u, lu, piv, w,
                             rhs, step):
            break
        factorisations += 1
        for j in range(n_seg):
            assumed[j] = tension[j] > 0.0
        singular = False
        for _ in range(STATE_PASSES):
            same = True
            for j in range(n_seg):
                # the chord after the correction (as the alpha point moves: wf times it)
                d0, d1, d2 = delta[j, 0], delta[j, 1], delta[j, 2]
                if j < n_seg - 1:
                    d0 += wf * step[j, 0]
                    d1 += wf * step[j, 1]
                    d2 += wf * step[j, 2]
                if j > 0:
                    d0 -= wf * step[j - 1, 0]
                    d1 -= wf * step[j - 1, 1]
                    d2 -= wf * step[j - 1, 2]
                taut = dot3(d0, d1, d2, d0, d1, d2) > seg[j, L] ** 2
                after[j] = taut
                if taut != assumed[j]:
                    same = False
            if same:
                break
            for j in range(n_seg):
                assumed[j] = after[j]
            _model_change(seg, length, tau, tension, assumed, change, c_d, c_u, k)
            for i in range(n):
                for p in range(3):
                    for q in range(3):
                        s_d[i, p, q] = j_d[i, p, q] + c_d[i, p, q] * wf
            for j in range(n_seg):
                for p in range(3):
                    for q in range(3):
                        s_u[j, p, q] = j_u[j, p, q] + c_u[j, p, q] * wf
            for i in range(m):
                for p in range(3):
                    rhs[i, p] = -(res[i, p] + change[i + 1, p])
            if not factor_solve(s_d, s_u, s_u, lu, piv, w, rhs, step, False):
                singular = True
                break
            factorisations += 1
        if singular:
            break
        # a correction that undoes the last is halved (the cosine test of
        # moorline.newton; the three sums in one pass, each in _norm's order)
        reverse = False
        if has_prev:
            dot = s_step = s_prev = 0.0
            for i in range(m):
                for p in range(3):
                    dot += step[i, p] * prev[i, p]
                    s_step += step[i, p] * step[i, p]
                    s_prev += prev[i, p] * prev[i, p]
            reverse = dot < REVERSAL_COSINE * (math.sqrt(s_step) * math.sqrt(s_prev))
        for i in range(m):
            for p in range(3):
                d = 0.5 * step[i, p] if reverse else step[i, p]
                prev[i, p] = d
                y_it[i + 1, p] += d
        has_prev = True
        need_eval = True
        iteration += 1

    if status != CONVERGED:
        return status, iteration, res_max, evaluations, factorisations
    # the end state and the loads at the step's end
    for i in range(n):
        for p in range(3):
            y1[i, p] = y_it[i, p]
    if alpha_f != 0.0:
        for j in range(n_seg):
            for p in range(3):
                mid_disp[j, p] = 0.5 * (y1[j, p] + y1[j + 1, p]) - mid0[j, p]
        dynamic_force_into(y1, v1, soil0, mid_disp, seg, node, par, cz, cvel, delta,
                           length, tau, fraction, strength, dstrength, tension, effect, force,
                           mass, soil1, coef, vecs, mblk, bed)
        evaluations += 1
    if not has_soil:
        for j in range(n_seg):
            for p in range(3):
                soil1[j, p] = soil0[j, p]
    for i in range(n):
        for p in range(3):
            node_force[i, p] = force[i, p] - dot3(mass[i, p, 0], mass[i, p, 1], mass[i, p, 2],
                                                  a1[i, 0], a1[i, 1], a1[i, 2])
    return status, iteration, res_max, evaluations, factorisations


@unmanaged
def _evaluate(y1, y0, v0, a0, soil0, pred, mid0, dt, c_a, alpha_m, alpha_f, gamma, wf, wm,
              fairlead, seg, node, par, cz, cvel, a1, v1, y_g, v_g, mid_disp, delta,
              length, tau, fraction, strength, dstrength, tension, effect, force, mass, soil1,
              res, coef, vecs, mblk, bed):
    """The step's residual at end positions y1 (dynamics.step._StepProblem.evaluate), the
    loads without their Jacobians (:func:`dynamic_jacobian_into` builds them from
    ``coef`` and ``bed`` where the iteration goes on). Returns the residual's largest
    entry (:func:`moorline.newton.largest_residual`: nan if any entry is) and the force
    scale of the convergence test (:func:`moorline.newton.force_scale`).

    At alpha_f = 0 the loads are taken at the end positions themselves (y_g and v_g are
    then not written: the alpha point is the step's end)."""
    n = y1.shape[0]
    for p in range(3):
        a1[0, p] = 0.0
        v1[0, p] = 0.0
        a1[n - 1, p] = fairlead[2, p]
        v1[n - 1, p] = fairlead[1, p]
    shifted = alpha_f != 0.0
    for i in range(1, n):
        for p in range(3):
            if i < n - 1:
                acc = c_a * (y1[i, p] - pred[i, p])
                a1[i, p] = acc
                v1[i, p] = v0[i, p] + dt * ((1.0 - gamma) * a0[i, p] + gamma * acc)
            if not shifted:
                mid_disp[i - 1, p] = 0.5 * (y1[i - 1, p] + y1[i, p]) - mid0[i - 1, p]
    y_at, v_at = y1, v1
    if shifted:
        for i in range(n):
            for p in range(3):
                y_g[i, p] = wf * y1[i, p] + alpha_f * y0[i, p]
                v_g[i, p] = wf * v1[i, p] + alpha_f * v0[i, p]
                if i > 0:
                    mid_disp[i - 1, p] = 0.5 * (y_g[i - 1, p] + y_g[i, p]) - mid0[i - 1, p]
        y_at, v_at = y_g, v_g
    dynamic_force_into(y_at, v_at, soil0, mid_disp, seg, node, par, cz, cvel, delta, length,
                       tau, fraction, strength, dstrength, tension, effect, force, mass, soil1,
                       coef, vecs, mblk, bed)
    big = 0.0
    first_nan = False
    for i in range(n - 2):
        r = i + 1
        g0 = wm * a1[r, 0] + alpha_m * a0[r, 0]          # the acceleration at alpha_m
        g1 = wm * a1[r, 1] + alpha_m * a0[r, 1]
        g2 = wm * a1[r, 2] + alpha_m * a0[r, 2]
        for p in range(3):
            value = force[r, p] - dot3(mass[r, p, 0], mass[r, p, 1], mass[r, p, 2], g0, g1,
                                       g2)
            res[i, p] = value
            a = abs(value)
            if a != a:
                if not first_nan:
                    first_nan = True
                    big = a
            elif a > big and not first_nan:
                big = a
    return big, _force_scale(tension, par[HEAVIEST])


@unmanaged
def _newton_solve(par, tau, coef, bed, blocks, mass, newton, j_d, j_u, lu, piv, w, rhs, x):
    """The Newton matrix (:func:`dynamic_jacobian_into`'s, with ``newton``) into ``j_d``
    and ``j_u``, and ``x`` = its inverse times ``rhs`` (:func:`moorline.kernels.lu.
    factor_solve`'s, only W of the factors kept), block by block: the blocks of node
    k + 1 and segment k + 1 are formed just before block k is factorised, so that their
    arithmetic (throughput) runs beside the factorisation's chain of dependent operations
    (latency). The same operations as the two calls, bit for bit. Returns False if a pivot
    is zero (the matrix is then not all formed)."""
    damped = par[DAMPED] != 0.0
    has_soil = par[HAS_SOIL] != 0.0
    wf, cv, cm = newton[0], newton[1], newton[2]
    if damped:
        if has_soil:
            return _assemble_solve(tau, coef, bed, blocks, mass, wf, cv, cm, j_d, j_u, lu,
                                   piv, w, rhs, x, True, True)
        return _assemble_solve(tau, coef, bed, blocks, mass, wf, cv, cm, j_d, j_u, lu, piv,
                               w, rhs, x, True, False)
    if has_soil:
        return _assemble_solve(tau, coef, bed, blocks, mass, wf, cv, cm, j_d, j_u, lu, piv,
                               w, rhs, x, False, True)
    return _assemble_solve(tau, coef, bed, blocks, mass, wf, cv, cm, j_d, j_u, lu, piv, w,
                           rhs, x, False, False)


@inlined
def _assemble_solve(tau, coef, bed, blocks, mass, wf, cv, cm, j_d, j_u, lu, piv, w, rhs, x,
                    damped, has_soil):
    """The body of :func:`_newton_solve` for the switches given."""
    n_seg = tau.shape[0]
    m = n_seg - 1
    # the first index typed int64, not the literal 0, for which numba would compile each
    # block kernel again (eight compiles more, 2 s of a cold compile)
    first = np.int64(0)
    segment_blocks(first, tau, coef, blocks, wf, cv, j_u, j_u, damped, has_soil, True)
    node_blocks(first, n_seg, bed, blocks, mass, wf, cv, cm, j_d, j_d, damped, has_soil,
                True)
    w00 = w01 = w02 = w10 = w11 = w12 = w20 = w21 = w22 = 0.0
    x0 = x1 = x2 = 0.0
    for k in range(m):
        segment_blocks(k + 1, tau, coef, blocks, wf, cv, j_u, j_u, damped, has_soil, True)
        node_blocks(k + 1, n_seg, bed, blocks, mass, wf, cv, cm, j_d, j_d, damped, has_soil,
                    True)
        ok, w00, w01, w02, w10, w11, w12, w20, w21, w22, x0, x1, x2 = factor_block(
            k, m, j_d, j_u, j_u, lu, piv, w, rhs, x, True, False,
            w00, w01, w02, w10, w11, w12, w20, w21, w22, x0, x1, x2)
        if not ok:
            return False
    node_blocks(n_seg, n_seg, bed, blocks, mass, wf, cv, cm, j_d, j_d, damped, has_soil,
                True)
    _back(w, x)
    return True


@unmanaged
def _floor(diag, out):
    """``diag`` with the small diagonal floor of :func:`moorline.newton.factorised`."""
    big = 0.0
    for i in range(diag.shape[0]):
        for p in range(3):
            a = abs(diag[i, p, p])
            if a > big:
                big = a
    floor = 1e-9 * big
    for i in range(diag.shape[0]):
        for p in range(3):
            for q in range(3):
                out[i, p, q] = diag[i, p, q]
            if abs(diag[i, p, p]) < floor:
                out[i, p, p] -= floor


@unmanaged
def _model_change(seg, length, tau, tension, assumed, change, c_d, c_u, k):
    """Nodal force and dF/dy change of the segments modelled in the state ``assumed``
    instead of their own (:func:`moorline.forces.tension.tension_model_change`)."""
    zero2(change)
    zero3(c_d)
    zero3(c_u)
    for j in range(len(length)):
        taut = tension[j] > 0.0
        on = assumed[j] and not taut
        off = taut and not assumed[j]
        if not (on or off):
            continue
        axial = seg[j, EA] / seg[j, L]
        dc = (axial * (length[j] - seg[j, L]) if on else 0.0) - (tension[j] if off else 0.0)
        ka = (axial if on else 0.0) - (axial if off else 0.0)
        kg = tension[j] / length[j] if off else 0.0
        for p in range(3):
            change[j, p] += dc * tau[j, p]
            change[j + 1, p] -= dc * tau[j, p]
            for q in range(3):
                tt = tau[j, p] * tau[j, q]
                k[p, q] = ka * tt - kg * ((1.0 if p == q else 0.0) - tt)
        add_spring_upper(c_d, c_u, j, k)
