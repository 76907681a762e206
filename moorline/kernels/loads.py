"""Compiled loads and Jacobians of the line (numba), the same arithmetic as the numpy
reference in :mod:`moorline.forces` (Eq. 2-25 and 30-31, Xiong et al. 2016).

Every function works on the packed arrays of :class:`moorline.kernels.line.KernelLine`
(``seg``, ``node``, ``par``, the current profile ``cz``, ``cvel``) and writes into
preallocated outputs, so that a Newton iteration allocates nothing. Block-tridiagonal
Jacobians are three arrays: ``diag`` (n_nodes, 3, 3), ``upper`` and ``lower`` (n_seg, 3, 3)
as :class:`moorline.banded.BlockTridiagonal`. No fastmath: the results are deterministic
and a restored state replays bit for bit.
"""
from __future__ import annotations

import math

import numpy as np

from ..forces.seabed import DAMPING_ONSET as SEABED_ONSET
from ..forces.soil import VERTICAL_GUARD
from ..forces.tension import DAMPING_ONSET as TENSION_ONSET
from .jit import inlined, kernel, unmanaged
from .layout import (AREA, BED_C, BED_K, CAN, CAT, CDN, CDT, DAMP, DAMPED, DIAM, E_N, E_T, EA,
                     HAS_CAT, HAS_CURRENT, HAS_SOIL, MASS, MUDLINE, NC, NC_DYNAMIC, RHO, SLIP,
                     SU0, SU_K, WEIGHT, L)


@unmanaged
def dot3(a0, a1, a2, b0, b1, b2):
    """``a . b`` summed as numpy's einsum sums three terms, ``(a0 b0 + a2 b2) + a1 b1``
    (so that the kernels reproduce the reference bit for bit)."""
    return (a0 * b0 + a2 * b2) + a1 * b1


@unmanaged
def norm3(v):
    """The length of the 3-vector ``v``, ``sqrt(dot3(v, v))``: a line end's tension as
    :func:`moorline.results._magnitude` computes it, bit for bit."""
    return math.sqrt(dot3(v[0], v[1], v[2], v[0], v[1], v[2]))


@unmanaged
def geometry(y, delta, length, tau):
    """Chords ``delta``, lengths and unit tangents of every segment (SegmentGeometry)."""
    for j in range(len(length)):
        dx = y[j + 1, 0] - y[j, 0]
        dy = y[j + 1, 1] - y[j, 1]
        dz = y[j + 1, 2] - y[j, 2]
        delta[j, 0], delta[j, 1], delta[j, 2] = dx, dy, dz
        ln = math.sqrt(dot3(dx, dy, dz, dx, dy, dz))
        length[j] = ln
        tau[j, 0], tau[j, 1], tau[j, 2] = dx / ln, dy / ln, dz / ln


@unmanaged
def embedment(y, seg, par, fraction, strength, dstrength):
    """Embedded fraction, integrated shear strength I [Pa m] and dI/dz of the two end nodes
    of every segment (:func:`moorline.forces.soil.embedment`)."""
    n_seg = len(fraction)
    mud = par[MUDLINE]
    any_below = False
    if par[HAS_SOIL] != 0.0:
        for i in range(n_seg + 1):
            if mud - y[i, 2] > 0.0:
                any_below = True
                break
    if not any_below:
        for j in range(n_seg):
            fraction[j] = 0.0
            strength[j] = 0.0
            dstrength[j, 0] = 0.0
            dstrength[j, 1] = 0.0
        return
    k = par[SU_K]
    for j in range(n_seg):
        s_a = mud - y[j, 2]
        s_b = mud - y[j + 1, 2]
        hi = max(s_a, s_b)
        lo = min(s_a, s_b)
        crossing = hi > 0.0 and lo < 0.0
        inv_span = 1.0 / (hi - lo) if crossing else 0.0
        if crossing:
            frac = hi * inv_span
        else:
            frac = 1.0 if lo >= 0.0 else 0.0
        ln = seg[j, L]
        mean_su = par[SU0] + 0.5 * k * (max(hi, 0.0) + max(lo, 0.0))
        fraction[j] = frac
        strength[j] = ln * frac * mean_su
        inv2 = inv_span * inv_span
        d_hi = ln * (-lo * inv2 * mean_su + frac * 0.5 * k * (1.0 if hi > 0.0 else 0.0))
        d_lo = ln * (hi * inv2 * mean_su + frac * 0.5 * k * (1.0 if lo > 0.0 else 0.0))
        if s_a >= s_b:
            dstrength[j, 0], dstrength[j, 1] = -d_hi, -d_lo
        else:
            dstrength[j, 0], dstrength[j, 1] = -d_lo, -d_hi


@inlined
def add_spring(diag, upper, lower, j, k):
    """Add the blocks of a segment pulling its nodes along k: (-k, k, k, -k) (as
    :func:`moorline.forces.tension._spring_blocks`)."""
    for p in range(3):
        for q in range(3):
            diag[j, p, q] -= k[p, q]
            diag[j + 1, p, q] -= k[p, q]
            upper[j, p, q] += k[p, q]
            lower[j, p, q] += k[p, q]


@inlined
def _pull(j, t, axial, length, tau, tt, pr, k, effect, diag, upper, lower):
    """Segment j's tension t: its nodal forces (Eq. 3) into ``effect[0]`` and its stiffness
    ``K = axial tau tau^T + (T/l)(I - tau tau^T)`` (Eq. 15-17) into the blocks; leaves
    ``tau tau^T`` in ``tt`` and ``I - tau tau^T`` in ``pr``."""
    geo = t / length[j]
    for p in range(3):
        for q in range(3):
            tt[p, q] = tau[j, p] * tau[j, q]
            pr[p, q] = (1.0 if p == q else 0.0) - tt[p, q]
            k[p, q] = axial * tt[p, q] + geo * pr[p, q]
    add_spring(diag, upper, lower, j, k)
    for p in range(3):
        effect[0, j, p] += t * tau[j, p]
        effect[0, j + 1, p] -= t * tau[j, p]


@inlined
def _add_lumped(diag, upper, lower, j, ga, gb):
    """Add the blocks of a segment force G lumped half on each end node, given dG/dy_a and
    dG/dy_b (:func:`moorline.forces.lumped_blocks`)."""
    for p in range(3):
        for q in range(3):
            diag[j, p, q] += 0.5 * ga[p, q]
            diag[j + 1, p, q] += 0.5 * gb[p, q]
            upper[j, p, q] += 0.5 * gb[p, q]
            lower[j, p, q] += 0.5 * ga[p, q]


@inlined
def _accumulate(total, term):
    """``total += term`` for (n, 3, 3) blocks (one effect's diagonal added whole, so that
    the sum is the reference's sum of effects, bit for bit)."""
    for i in range(total.shape[0]):
        for p in range(3):
            for q in range(3):
                total[i, p, q] += term[i, p, q]


@inlined
def _current(cz, cvel, z):
    """Current velocity at height z by linear interpolation (Current.at): numpy.interp's
    arithmetic (numba's copy of it: the same bracket, slope and fallbacks) for the three
    components of a strictly increasing profile, without the arrays numba's ``np.interp``
    allocates per call."""
    n = len(cz)
    if n == 1 or z != z:
        return (cvel[0, 0], cvel[0, 1], cvel[0, 2]) if n == 1 else (z, z, z)
    if z > cz[n - 1]:
        return cvel[n - 1, 0], cvel[n - 1, 1], cvel[n - 1, 2]
    if z < cz[0]:
        return cvel[0, 0], cvel[0, 1], cvel[0, 2]
    lo, hi = 0, n                       # the last j with cz[j] <= z
    while lo < hi:
        mid = lo + ((hi - lo) >> 1)
        if z >= cz[mid]:
            lo = mid + 1
        else:
            hi = mid
    j = lo - 1
    if j == n - 1 or cz[j] == z:
        return cvel[j, 0], cvel[j, 1], cvel[j, 2]
    return (_lerp(cz, cvel, j, z, 0), _lerp(cz, cvel, j, z, 1), _lerp(cz, cvel, j, z, 2))


@inlined
def _lerp(cz, cvel, j, z, p):
    """Component p of the profile between points j and j + 1 at z (numpy.interp's slope
    form, with its fallback where that gives nan)."""
    slope = (cvel[j + 1, p] - cvel[j, p]) / (cz[j + 1] - cz[j])
    r = slope * (z - cz[j]) + cvel[j, p]
    if r != r:
        r = slope * (z - cz[j + 1]) + cvel[j + 1, p]
        if r != r and cvel[j, p] == cvel[j + 1, p]:
            r = cvel[j, p]
    return r


@inlined
def _contact(node, par, i, pen, vz, damped):
    """Penalty contact of node i with a rigid mudline at penetration pen > 0
    (:func:`moorline.forces.seabed.seabed_load`), with its damping (fading in over
    SEABED_ONSET) when ``damped``, vz the node's vertical velocity: the vertical force,
    its dF/dz and dF/dvz."""
    stiff = par[BED_K] * node[i, AREA]
    if not damped:
        return stiff * pen, -stiff, 0.0
    onset = min(max(pen / SEABED_ONSET, 0.0), 1.0)
    damping = par[BED_C] * node[i, AREA] * onset
    dz = -stiff
    if pen < SEABED_ONSET:
        dz = dz + par[BED_C] * node[i, AREA] * vz / SEABED_ONSET
    return stiff * pen - damping * vz, dz, -damping


@inlined
def zero3(a):
    """``a[:, :, :] = 0`` for a C-contiguous (m, 3, 3) or (m, n, 3) array, as a plain loop
    (numba's slice assignment walks the array element by element, 5x slower)."""
    for i in range(a.shape[0]):
        for p in range(a.shape[1]):
            for q in range(a.shape[2]):
                a[i, p, q] = 0.0


@inlined
def zero2(a):
    """``a[:, :] = 0`` as a plain loop (see :func:`zero3`)."""
    for i in range(a.shape[0]):
        for p in range(a.shape[1]):
            a[i, p] = 0.0


@inlined
def add_spring_upper(diag, upper, j, k):
    """:func:`add_spring` for a symmetric matrix kept as its diagonal and upper blocks
    (the lower ones equal the upper: every block the dynamics add is symmetric)."""
    for p in range(3):
        for q in range(3):
            diag[j, p, q] -= k[p, q]
            diag[j + 1, p, q] -= k[p, q]
            upper[j, p, q] += k[p, q]


@inlined
def _copy3(source, target):
    for i in range(source.shape[0]):
        for p in range(3):
            for q in range(3):
                target[i, p, q] = source[i, p, q]


#: Rows of the per-segment coefficients (``coef`` (N_COEF, n_seg)) that
#: :func:`dynamic_loads_into` leaves for :func:`dynamic_jacobian_into`: the tension's
#: axial and geometric stiffness and its damping, the drag's normal coefficient, relative
#: normal speed (and its safe divisor), normal velocity and tangential coefficient, the
#: sliders' tangential and normal stiffness, whether the normal one slides, and the
#: sliding direction.
(C_AXIAL, C_GEO, C_DAMP, C_CN, C_SPEED, C_SAFE, C_VN, _, _, C_CT, C_KT, C_KN, C_SLIDING,
 C_RADIAL, _, _) = range(16)
N_COEF = 16


@kernel
def dynamic_loads(y, v, soil0, mid_disp, seg, node, par, cz, cvel,
                  delta, length, tau, fraction, strength, dstrength,
                  tension, effect, force, jy_d, jy_u, jy_l, jv_d, jv_u, jv_l, mass, soil1):
    """Every load of Eq. 26 at positions ``y`` and velocities ``v`` (LineForces.dynamic).

    Outputs: the geometry and embedment; ``tension`` (n_seg,); ``effect`` (5, n_nodes, 3)
    the nodal force of the tension, weight, drag, soil and seabed; ``force`` their total;
    dF/dy in ``jy_*``, dF/dv in ``jv_*``; ``mass`` (n_nodes, 3, 3); ``soil1`` the
    return-mapped segment soil forces (the slider state, zero without soil).
    (:func:`dynamic_loads_into` and :func:`dynamic_jacobian_into` with their scratch
    arrays allocated here; the lower blocks are copies of the upper ones.)
    """
    n = len(y)
    coef, vecs = np.empty((N_COEF, n - 1)), np.empty((3, n - 1, 3))
    blocks, bed = np.empty((5, n - 1, 3, 3)), np.empty((n, 3))
    dynamic_loads_into(y, v, soil0, mid_disp, seg, node, par, cz, cvel, delta, length, tau,
                       fraction, strength, dstrength, tension, effect, force, mass, soil1,
                       coef, vecs, blocks[4], bed)
    dynamic_jacobian_into(par, tau, coef, bed, blocks, mass, np.empty(0), jy_d, jy_u, jv_d,
                          jv_u)
    _copy3(jy_u, jy_l)
    _copy3(jv_u, jv_l)


@unmanaged
def dynamic_loads_into(y, v, soil0, mid_disp, seg, node, par, cz, cvel,
                       delta, length, tau, fraction, strength, dstrength,
                       tension, effect, force, mass, soil1, coef, vecs, mblk, bed):
    """The loads of :func:`dynamic_loads` without their Jacobians, in given arrays (a
    Newton step allocates nothing), and what :func:`dynamic_jacobian_into` needs for the
    Jacobians at the same point: ``coef`` (N_COEF, n_seg), ``bed`` (n_nodes, 3) (the
    seabed's dF/dy, dF/dv and whether the node touches); scratch ``vecs`` (3, n_seg, 3)
    and ``mblk`` (n_seg, 3, 3).

    One pass over the segments computes each one's tension, drag, added mass and soil
    force, and sums node j's share right after segment j's, once, in the order (and so
    with the sums, bit for bit) of an effect-by-effect assembly into zeroed arrays: the
    segment before the node, then the segment after it.
    """
    _loads(y, v, soil0, mid_disp, seg, node, par, cz, cvel, delta, length, tau, fraction,
           strength, dstrength, tension, effect, force, mass, soil1, coef, vecs, mblk, bed,
           True)


@unmanaged
def dynamic_force_into(y, v, soil0, mid_disp, seg, node, par, cz, cvel,
                       delta, length, tau, fraction, strength, dstrength,
                       tension, effect, force, mass, soil1, coef, vecs, mblk, bed):
    """:func:`dynamic_loads_into` without the force of each effect (``effect`` is left
    alone; ``force``, their sum, is the same to the bit): a time step's evaluation."""
    _loads(y, v, soil0, mid_disp, seg, node, par, cz, cvel, delta, length, tau, fraction,
           strength, dstrength, tension, effect, force, mass, soil1, coef, vecs, mblk, bed,
           False)


@inlined
def _loads(y, v, soil0, mid_disp, seg, node, par, cz, cvel, delta, length, tau, fraction,
           strength, dstrength, tension, effect, force, mass, soil1, coef, vecs, mblk, bed,
           by_effect):
    """The body of :func:`dynamic_loads_into` (``by_effect``: write ``effect``)."""

    n_seg = len(length)
    n = n_seg + 1
    geometry(y, delta, length, tau)
    embedment(y, seg, par, fraction, strength, dstrength)
    damped = par[DAMPED] != 0.0
    rho = par[RHO]
    has_soil = par[HAS_SOIL] != 0.0
    has_current = par[HAS_CURRENT] != 0.0
    has_cat = par[HAS_CAT] != 0.0
    slip = par[SLIP]
    u0 = u1 = u2 = 0.0
    for j in range(n_seg):
        t0, t1, t2 = tau[j, 0], tau[j, 1], tau[j, 2]
        # tension (Eq. 2-3, 15-17): its nodal forces and K = axial tau tau^T + (T/l) pr
        ln, ea, c = seg[j, L], seg[j, EA], seg[j, DAMP]
        strain = length[j] / ln - 1.0
        t = ea * max(strain, 0.0)
        rate = 0.0
        onset = 0.0
        if damped:
            rate = dot3(v[j + 1, 0] - v[j, 0], v[j + 1, 1] - v[j, 1], v[j + 1, 2] - v[j, 2],
                        t0, t1, t2) / ln
            onset = min(max(strain / TENSION_ONSET, 0.0), 1.0)
            t = max(t + c * rate * onset, 0.0)
        tension[j] = t
        active = strain > 0.0 and t > 0.0
        fading = active and strain < TENSION_ONSET
        axial = (ea if active else 0.0) / ln
        if damped:
            axial += (c * rate / TENSION_ONSET if fading else 0.0) / ln
            coef[C_DAMP, j] = (onset if active else 0.0) * c / ln
        coef[C_AXIAL, j] = axial
        coef[C_GEO, j] = t / length[j]
        vecs[0, j, 0], vecs[0, j, 1], vecs[0, j, 2] = t * t0, t * t1, t * t2
        # drag (Eq. 5) and added mass (Eq. 7)
        wet = 1.0 - fraction[j]
        if has_current:
            u0, u1, u2 = _current(cz, cvel, 0.5 * (y[j, 2] + y[j + 1, 2]))
        w0 = u0 - 0.5 * (v[j, 0] + v[j + 1, 0])
        w1 = u1 - 0.5 * (v[j, 1] + v[j + 1, 1])
        w2 = u2 - 0.5 * (v[j, 2] + v[j + 1, 2])
        vt = dot3(w0, w1, w2, t0, t1, t2)
        n0, n1, n2 = w0 - vt * t0, w1 - vt * t1, w2 - vt * t2
        speed = math.sqrt(dot3(n0, n1, n2, n0, n1, n2))
        q_ = 0.5 * rho * seg[j, DIAM] * seg[j, L] * wet
        cn, ct = q_ * seg[j, CDN], q_ * seg[j, CDT]
        avt = abs(vt)
        a_n, a_t = cn * speed, ct * avt * vt
        vecs[1, j, 0] = 0.5 * (a_n * n0 + a_t * t0)
        vecs[1, j, 1] = 0.5 * (a_n * n1 + a_t * t1)
        vecs[1, j, 2] = 0.5 * (a_n * n2 + a_t * t2)
        coef[C_CN, j], coef[C_SPEED, j] = cn, speed
        coef[C_SAFE, j] = speed if speed > 0 else 1.0
        coef[C_VN, j], coef[C_VN + 1, j], coef[C_VN + 2, j] = n0, n1, n2
        coef[C_CT, j] = 2.0 * ct * avt
        half_vol = 0.5 * rho * np.pi * seg[j, DIAM] ** 2 / 4.0 * seg[j, L] * wet
        an, at = half_vol * seg[j, CAN], half_vol * seg[j, CAT]
        for p in range(3):
            for q in range(p, 3):                 # symmetric to the bit
                tt = tau[j, p] * tau[j, q]
                m = an * ((1.0 if p == q else 0.0) - tt)
                if has_cat:
                    m += at * tt
                mblk[j, p, q] = mblk[j, q, p] = m
        if has_soil:
            # elastic-perfectly-plastic sliders (Eq. 30-31)
            cap_t = par[E_T] * seg[j, DIAM] * strength[j]
            cap_n = par[E_N] * par[NC_DYNAMIC] * seg[j, DIAM] * strength[j]
            k_t, k_n = cap_t / slip, cap_n / slip
            d0, d1, d2 = mid_disp[j, 0], mid_disp[j, 1], mid_disp[j, 2]
            trial_t = dot3(soil0[j, 0] - k_t * d0, soil0[j, 1] - k_t * d1,
                           soil0[j, 2] - k_t * d2, t0, t1, t2)
            r0 = soil0[j, 0] - k_n * d0
            r1 = soil0[j, 1] - k_n * d1
            r2 = soil0[j, 2] - k_n * d2
            # tn = (I - tau tau^T) r, each row summed as dot3
            tn0 = dot3(1.0 - t0 * t0, 0.0 - t0 * t1, 0.0 - t0 * t2, r0, r1, r2)
            tn1 = dot3(0.0 - t1 * t0, 1.0 - t1 * t1, 0.0 - t1 * t2, r0, r1, r2)
            tn2 = dot3(0.0 - t2 * t0, 0.0 - t2 * t1, 1.0 - t2 * t2, r0, r1, r2)
            f_t = min(max(trial_t, -cap_t), cap_t)
            norm_n = math.sqrt(dot3(tn0, tn1, tn2, tn0, tn1, tn2))
            sliding = norm_n > cap_n
            safe = norm_n if norm_n > 0 else 1.0
            scale = cap_n / safe if sliding else 1.0
            stick = 1.0 if abs(trial_t) < cap_t else 0.0
            s0 = f_t * t0 + scale * tn0
            s1 = f_t * t1 + scale * tn1
            s2 = f_t * t2 + scale * tn2
            soil1[j, 0], soil1[j, 1], soil1[j, 2] = s0, s1, s2
            vecs[2, j, 0], vecs[2, j, 1], vecs[2, j, 2] = 0.5 * s0, 0.5 * s1, 0.5 * s2
            coef[C_KT, j], coef[C_KN, j] = stick * k_t, scale * k_n
            coef[C_SLIDING, j] = 1.0 if sliding else 0.0
            if sliding:
                coef[C_RADIAL, j] = tn0 / safe
                coef[C_RADIAL + 1, j] = tn1 / safe
                coef[C_RADIAL + 2, j] = tn2 / safe
        _node_sums(j, n_seg, y, v, node, par, vecs, mblk, has_soil, by_effect, effect,
                   mass, force, bed)
    _node_sums(n_seg, n_seg, y, v, node, par, vecs, mblk, has_soil, by_effect, effect, mass,
               force, bed)
    if not has_soil:
        zero2(soil1)


@inlined
def _node_sums(i, n_seg, y, v, node, par, vecs, mblk, has_soil, by_effect, effect, mass,
               force, bed):
    """Node i's share of the segment before it, then of the one after it (as sums into
    zeroed arrays), its weight and (without soil) its seabed contact: its force, each
    effect's (when ``by_effect``), its mass, and in ``bed`` the contact's derivatives."""
    before, after = i > 0, i < n_seg
    # penalty contact with a rigid mudline, damped (moorline.forces.seabed)
    bz = 0.0
    bed[i, 2] = 0.0
    if not has_soil:
        pen = par[MUDLINE] - y[i, 2]
        if pen > 0.0:
            bz, bed[i, 0], bed[i, 1] = _contact(node, par, i, pen, v[i, 2], True)
            bed[i, 2] = 1.0
    weight = -node[i, WEIGHT]
    for p in range(3):
        e0 = e2 = e3 = 0.0
        if before:
            e0 = 0.0 - vecs[0, i - 1, p]
            e2 = 0.0 + vecs[1, i - 1, p]
            if has_soil:
                e3 = 0.0 + vecs[2, i - 1, p]
        if after:
            e0 = e0 + vecs[0, i, p]
            e2 = e2 + vecs[1, i, p]
            if has_soil:
                e3 = e3 + vecs[2, i, p]
        e1 = weight if p == 2 else 0.0
        e4 = bz if p == 2 else 0.0
        if by_effect:
            effect[0, i, p], effect[1, i, p], effect[2, i, p] = e0, e1, e2
            effect[3, i, p], effect[4, i, p] = e3, e4
        force[i, p] = (((e0 + e1) + e2) + e3) + e4
        for q in range(p, 3):
            m = 0.0
            if before:
                m = 0.0 + mblk[i - 1, p, q]
            if after:
                m = m + mblk[i, p, q]
            mass[i, p, q] = mass[i, q, p] = m
        mass[i, p, p] += node[i, MASS]


@unmanaged
def dynamic_jacobian_into(par, tau, coef, bed, blocks, mass, newton, jy_d, jy_u, jv_d,
                          jv_u):
    """dF/dy and dF/dv (their diagonal and upper blocks: both are symmetric) at the point
    of the last :func:`dynamic_loads_into` (its ``tau``, ``coef``, ``bed`` and ``mass``);
    scratch ``blocks`` (>= 4, n_seg, 3, 3).

    With ``newton`` = (w_f, c_v, c_m) (a Newton step's), the Newton matrix
    ``w_f dF/dy + c_v dF/dv - c_m M`` instead, into ``jy_d`` and ``jy_u`` (``jv_*`` are
    left alone); with an empty ``newton``, dF/dy and dF/dv.

    Each segment's blocks: the tension's stiffness K (Eq. 15-17) and damping, the drag's
    dF/dv (Eq. 5) and the sliders' stiffness (Eq. 30-31, lumped half on each end node);
    each node sums its share once, in the order of the effect-by-effect assembly
    (tension, then the drag into dF/dv and the soil into dF/dy; the seabed last), in the
    same pass: node j right after segment j (the segment before it is in ``blocks``).
    Every block is symmetric to the bit (products and sums of tau_p tau_q = tau_q tau_p):
    the entries p <= q are computed (``blocks`` keeps only those) and mirrored.
    """
    damped = par[DAMPED] != 0.0
    has_soil = par[HAS_SOIL] != 0.0
    if newton.shape[0] != 3:
        _jacobian(tau, coef, bed, blocks, mass, 0.0, 0.0, 0.0, jy_d, jy_u, jv_d, jv_u,
                  damped, has_soil, False)
        return
    wf, cv, cm = newton[0], newton[1], newton[2]
    # the Newton matrix: the body compiled for each (damped, has_soil), its branches on
    # them folded (a fifth of its time)
    if damped:
        if has_soil:
            _jacobian(tau, coef, bed, blocks, mass, wf, cv, cm, jy_d, jy_u, jv_d, jv_u,
                      True, True, True)
        else:
            _jacobian(tau, coef, bed, blocks, mass, wf, cv, cm, jy_d, jy_u, jv_d, jv_u,
                      True, False, True)
    elif has_soil:
        _jacobian(tau, coef, bed, blocks, mass, wf, cv, cm, jy_d, jy_u, jv_d, jv_u,
                  False, True, True)
    else:
        _jacobian(tau, coef, bed, blocks, mass, wf, cv, cm, jy_d, jy_u, jv_d, jv_u,
                  False, False, True)


@inlined
def _jacobian(tau, coef, bed, blocks, mass, wf, cv, cm, jy_d, jy_u, jv_d, jv_u, damped,
              has_soil, combine):
    """The body of :func:`dynamic_jacobian_into`, with its switches as arguments."""
    n_seg = tau.shape[0]
    for j in range(n_seg + 1):
        if j < n_seg:
            segment_blocks(j, tau, coef, blocks, wf, cv, jy_u, jv_u, damped, has_soil,
                           combine)
        node_blocks(j, n_seg, bed, blocks, mass, wf, cv, cm, jy_d, jv_d, damped, has_soil,
                    combine)


@inlined
def segment_blocks(j, tau, coef, blocks, wf, cv, jy_u, jv_u, damped, has_soil, combine):
    """Segment j's blocks of :func:`dynamic_jacobian_into`: its upper blocks, and its
    share of its nodes' (the entries p <= q) in ``blocks``."""
    axial, geo, cc = coef[C_AXIAL, j], coef[C_GEO, j], coef[C_DAMP, j]
    cn, speed, safe = coef[C_CN, j], coef[C_SPEED, j], coef[C_SAFE, j]
    c2 = coef[C_CT, j]
    k_t, k_n = coef[C_KT, j], coef[C_KN, j]
    sliding = coef[C_SLIDING, j] != 0.0
    for p in range(3):
        vp = coef[C_VN + p, j]
        for q in range(p, 3):
            tt = tau[j, p] * tau[j, q]
            pr = (1.0 if p == q else 0.0) - tt
            ky = axial * tt + geo * pr
            d = -0.25 * (cn * (speed * pr + vp * coef[C_VN + q, j] / safe) + c2 * tt)
            blocks[0, j, p, q] = ky
            blocks[2, j, p, q] = d
            if damped:
                kv = cc * tt
                blocks[1, j, p, q] = kv
                d = (0.0 + kv) + d
            else:
                d = 0.0 + d
            ky = 0.0 + ky
            if has_soil:
                radial = (coef[C_RADIAL + p, j] * coef[C_RADIAL + q, j] if sliding
                          else 0.0)
                hk = 0.5 * (0.5 * (-k_t * tt - k_n * (pr - radial)))
                blocks[3, j, p, q] = hk
                ky = ky + hk
            if combine:
                jy_u[j, p, q] = jy_u[j, q, p] = ky * wf + d * cv
            else:
                jy_u[j, p, q] = jy_u[j, q, p] = ky
                jv_u[j, p, q] = jv_u[j, q, p] = d


@inlined
def node_blocks(i, n_seg, bed, blocks, mass, wf, cv, cm, jy_d, jv_d, damped, has_soil,
                combine):
    """Node i's diagonal blocks of :func:`dynamic_jacobian_into` from the shares in
    ``blocks`` of the segments before and after it (both formed)."""
    before, after = i > 0, i < n_seg
    contact = bed[i, 2] != 0.0
    for p in range(3):
        for q in range(p, 3):
            ky = kv = d = hk = 0.0
            if before:
                ky = 0.0 - blocks[0, i - 1, p, q]
                d = 0.0 + blocks[2, i - 1, p, q]
                if damped:
                    kv = 0.0 - blocks[1, i - 1, p, q]
                if has_soil:
                    hk = 0.0 + blocks[3, i - 1, p, q]
            if after:
                ky = ky - blocks[0, i, p, q]
                d = d + blocks[2, i, p, q]
                if damped:
                    kv = kv - blocks[1, i, p, q]
                if has_soil:
                    hk = hk + blocks[3, i, p, q]
            if has_soil:
                ky = ky + hk
            kv = kv + d
            if contact and p == 2 and q == 2:
                ky += bed[i, 0]
                kv += bed[i, 1]
            if combine:
                jy_d[i, p, q] = jy_d[i, q, p] = ky * wf + kv * cv - cm * mass[i, p, q]
            else:
                jy_d[i, p, q] = jy_d[i, q, p] = ky
                jv_d[i, p, q] = jv_d[i, q, p] = kv


@kernel
def static_loads(y, seg, node, par, cz, cvel, delta, length, tau, fraction, strength,
                 dstrength, tension, effect, force, j_d, j_u, j_l, soil):
    """Every static load at ``y`` (LineForces.static) and dF/dy in ``j_*`` (Eq. 15-25).

    ``effect`` (5, n_nodes, 3): the tension, weight, current drag, soil and seabed forces;
    ``soil`` the segment soil forces (zero without soil).
    """
    n_seg = len(length)
    n = n_seg + 1
    geometry(y, delta, length, tau)
    embedment(y, seg, par, fraction, strength, dstrength)
    effect[:, :, :] = 0.0
    j_d[:, :, :] = 0.0
    j_u[:, :, :] = 0.0
    j_l[:, :, :] = 0.0
    soil[:, :] = 0.0
    tmp = np.zeros((n, 3, 3))
    k = np.empty((3, 3))
    ka = np.empty((3, 3))
    tt = np.empty((3, 3))
    pr = np.empty((3, 3))
    u = np.zeros(3)
    vn = np.empty(3)
    nrm = np.empty(3)
    dn = np.empty((3, 3))
    dstr = np.empty(3)
    dten = np.empty(3)
    gt = np.empty(3)
    for j in range(n_seg):
        ln, ea = seg[j, L], seg[j, EA]
        strain = length[j] / ln - 1.0
        t = ea * max(strain, 0.0)
        tension[j] = t
        active = strain > 0.0 and t > 0.0
        axial = (ea if active else 0.0) / ln
        if not active:
            axial = ea / ln          # the slack tangent (tension_load's slack_tangent)
        _pull(j, t, axial, length, tau, tt, pr, k, effect, j_d, j_u, j_l)
    for i in range(n):
        effect[1, i, 2] = -node[i, WEIGHT]
    if par[HAS_CURRENT] != 0.0:
        rho = par[RHO]
        for j in range(n_seg):
            u[0], u[1], u[2] = _current(cz, cvel, 0.5 * (y[j, 2] + y[j + 1, 2]))
            vt = dot3(u[0], u[1], u[2], tau[j, 0], tau[j, 1], tau[j, 2])
            for p in range(3):
                vn[p] = u[p] - vt * tau[j, p]
            speed = math.sqrt(dot3(vn[0], vn[1], vn[2], vn[0], vn[1], vn[2]))
            q_ = 0.5 * rho * seg[j, DIAM] * seg[j, L] * (1.0 - fraction[j])
            cn, ct = q_ * seg[j, CDN], q_ * seg[j, CDT]
            for p in range(3):
                f = (cn * speed) * vn[p] + (ct * abs(vt) * vt) * tau[j, p]
                effect[2, j, p] += 0.5 * f
                effect[2, j + 1, p] += 0.5 * f
    if par[HAS_SOIL] != 0.0:
        # Eq. 18-25: friction C tanh(T/C) toward the padeye, bearing along the normal
        g2 = VERTICAL_GUARD * VERTICAL_GUARD
        for j in range(n_seg):
            a = par[E_T] * seg[j, DIAM]
            b = par[E_N] * par[NC] * seg[j, DIAM]
            tz = tau[j, 2]
            r = math.sqrt(1.0 - tz * tz + g2)
            for p in range(3):
                nrm[p] = ((1.0 if p == 2 else 0.0) - tz * tau[j, p]) / r
            for p in range(3):
                up = (1.0 if p == 2 else 0.0) - tz * tau[j, p]
                for q in range(3):
                    du = -(tau[j, p] * (1.0 if q == 2 else 0.0) + tz * (1.0 if p == q else 0.0))
                    dn[p, q] = du / r + (up * (tz / r ** 3)) * (1.0 if q == 2 else 0.0)
            cap = a * strength[j]
            t = tension[j]
            if cap > 0:
                ratio = t / cap
                th = math.tanh(ratio)
                sech2 = 1.0 - th ** 2
            else:
                ratio = t / 1.0
                th = 0.0
                sech2 = 0.0
            friction = cap * th
            df_dcap = th - ratio * sech2
            bearing = b * strength[j]
            # dT/dy_b of the segment (tension_gradient)
            taut = length[j] > seg[j, L]
            gk = seg[j, EA] / seg[j, L] if taut else 0.0
            for p in range(3):
                gt[p] = gk * tau[j, p]
                soil[j, p] = -friction * tau[j, p] + bearing * nrm[p]
                effect[3, j, p] += 0.5 * soil[j, p]
                effect[3, j + 1, p] += 0.5 * soil[j, p]
                dstr[p] = -(a * df_dcap) * tau[j, p] + b * nrm[p]
                dten[p] = -sech2 * tau[j, p]
            for p in range(3):
                for q in range(3):
                    tt[p, q] = tau[j, p] * tau[j, q]
                    pr[p, q] = ((1.0 if p == q else 0.0) - tt[p, q]) / length[j]
            for p in range(3):
                for q in range(3):
                    chain = dot3(dn[p, 0], dn[p, 1], dn[p, 2], pr[0, q], pr[1, q], pr[2, q])
                    d_dir = -friction * pr[p, q] + bearing * chain
                    ez = 1.0 if q == 2 else 0.0
                    k[p, q] = (dstr[p] * (dstrength[j, 1] * ez) + dten[p] * gt[q]) + d_dir
                    ka[p, q] = (dstr[p] * (dstrength[j, 0] * ez) - dten[p] * gt[q]) - d_dir
            _add_lumped(tmp, j_u, j_l, j, ka, k)
        _accumulate(j_d, tmp)
    else:
        mud = par[MUDLINE]
        for i in range(n):
            pen = mud - y[i, 2]
            if pen > 0.0:
                effect[4, i, 2], dz, _ = _contact(node, par, i, pen, 0.0, False)
                j_d[i, 2, 2] += dz
    for i in range(n):
        for p in range(3):
            force[i, p] = (((effect[0, i, p] + effect[1, i, p]) + effect[3, i, p])
                           + effect[4, i, p]) + effect[2, i, p]
