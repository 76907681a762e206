"""Compiled rigid-body kinematics of the vessel: the motion of body points from the pose
and its first two time derivatives, the compiled counterpart of
:func:`moorline.system.kinematics.body_point_motion` (the same rotation matrices and
derivatives, Euler sequence by its axes; held to it by the tests to 1e-13)."""
from __future__ import annotations

import math

import numpy as np

from .jit import inlined, kernel


@inlined
def _product(a, b, out):
    """``out = a @ b`` for 3x3 blocks."""
    for p in range(3):
        for q in range(3):
            out[p, q] = a[p, 0] * b[0, q] + a[p, 1] * b[1, q] + a[p, 2] * b[2, q]


@kernel
def body_point_motion(pose, rate, acceleration, points, axes, out):
    """Positions, velocities and accelerations of body points ``points`` (n, 3) into
    ``out`` (3, n, 3) [m, m/s, m/s^2], for the pose (6,) and its rate and acceleration;
    ``axes`` (3,) the axis of each factor of R, left to right (0 roll, 1 pitch, 2 yaw)."""
    r = np.zeros((3, 3, 3))             # each slot's rotation and its two derivatives
    g = np.zeros((3, 3, 3))
    h = np.zeros((3, 3, 3))
    for slot in range(3):
        axis = axes[slot]
        c, s = math.cos(pose[3 + axis]), math.sin(pose[3 + axis])
        i, j = (axis + 1) % 3, (axis + 2) % 3
        r[slot, axis, axis] = 1.0
        r[slot, i, i], r[slot, i, j], r[slot, j, i], r[slot, j, j] = c, -s, s, c
        g[slot, i, i], g[slot, i, j], g[slot, j, i], g[slot, j, j] = -s, -c, c, -s
        h[slot, i, i], h[slot, i, j], h[slot, j, i], h[slot, j, j] = -c, s, -s, -c
    t1, t2 = np.empty((3, 3)), np.empty((3, 3))
    rot = np.empty((3, 3))
    d1 = np.empty((3, 3, 3))
    d2 = np.empty((3, 3, 3, 3))
    r12, r23 = np.empty((3, 3)), np.empty((3, 3))
    _product(r[0], r[1], r12)
    _product(r[1], r[2], r23)
    _product(r12, r[2], rot)
    _product(g[0], r23, d1[axes[0]])
    _product(r[0], g[1], t1)
    _product(t1, r[2], d1[axes[1]])
    _product(r12, g[2], d1[axes[2]])
    # second derivatives by slot pairs (0,0), (1,1), (2,2), (0,1), (0,2), (1,2)
    _product(h[0], r23, t2)
    d2[axes[0], axes[0]] = t2
    _product(r[0], h[1], t1)
    _product(t1, r[2], t2)
    d2[axes[1], axes[1]] = t2
    _product(r12, h[2], t2)
    d2[axes[2], axes[2]] = t2
    _product(g[0], g[1], t1)
    _product(t1, r[2], t2)
    d2[axes[0], axes[1]] = t2
    d2[axes[1], axes[0]] = t2
    _product(g[0], r[1], t1)
    _product(t1, g[2], t2)
    d2[axes[0], axes[2]] = t2
    d2[axes[2], axes[0]] = t2
    _product(r[0], g[1], t1)
    _product(t1, g[2], t2)
    d2[axes[1], axes[2]] = t2
    d2[axes[2], axes[1]] = t2
    r_dot = np.zeros((3, 3))
    r_ddot = np.zeros((3, 3))
    for a in range(3):
        for b in range(3):
            for k in range(3):
                r_dot[a, b] += rate[3 + k] * d1[k, a, b]
                r_ddot[a, b] += acceleration[3 + k] * d1[k, a, b]
            for jj in range(3):
                for k in range(3):
                    r_ddot[a, b] += rate[3 + jj] * rate[3 + k] * d2[jj, k, a, b]
    for n in range(points.shape[0]):
        for a in range(3):
            x, v, w = 0.0, 0.0, 0.0
            for b in range(3):
                x += points[n, b] * rot[a, b]
                v += points[n, b] * r_dot[a, b]
                w += points[n, b] * r_ddot[a, b]
            out[0, n, a] = pose[a] + x
            out[1, n, a] = rate[a] + v
            out[2, n, a] = acceleration[a] + w
