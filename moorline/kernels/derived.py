"""Compiled derived fields of a line result: the segment lengths and the touchdown point
(TDP) with the line's internal force there, the compiled counterpart of
:func:`moorline.results._derived_numpy` (the same IEEE operations in the same order: held
to it bit for bit by tests/test_results_derived.py), and the embedded lengths
(:func:`embedded_lengths`, :func:`moorline.results._embedded`'s sums).

A result uses :func:`line_tdp` once :func:`moorline.kernels.cache.warm` has compiled (or
loaded) it, never compiling it in a step; the compiled advance computes the touchdown point
of its results with :func:`tdp_into`.
"""
from __future__ import annotations

import math

import numpy as np

from .jit import inlined, kernel

#: Non-empty once :func:`moorline.kernels.cache.warm` has compiled (or loaded) the kernel.
WARM: list[bool] = []


@kernel
def line_tdp(positions, tension, node_force, mudline):
    """Segment lengths (n_seg,) [m], TDP position (3,) [m] and the internal force there
    (3,) [N] (toward the fairlead) of a solved state (:func:`tdp_into`)."""
    n = positions.shape[0]
    length = np.empty(n - 1)
    for i in range(n - 1):
        dx = positions[i + 1, 0] - positions[i, 0]
        dy = positions[i + 1, 1] - positions[i, 1]
        dz = positions[i + 1, 2] - positions[i, 2]
        # numpy's einsum('ij,ij->i') over rows of 3 sums x and z first (two SIMD lanes,
        # then the tail): the same order here, so the lengths are its bit for bit (and
        # those of the loads' geometry, moorline.kernels.loads.geometry)
        length[i] = math.sqrt((dx * dx + dz * dz) + dy * dy)
    tdp, force = np.empty(3), np.empty(3)
    tdp_into(positions, tension, node_force, length, mudline, tdp, force)
    return length, tdp, force


@inlined
def tdp_into(positions, tension, node_force, length, mudline, tdp, force):
    """The TDP position (3,) [m] and the internal force there (3,) [N] (toward the
    fairlead) of a solved state with segment lengths ``length``, into ``tdp`` and
    ``force``: on the last segment j with z[j] <= mudline < z[j + 1], interpolated
    linearly, else the padeye. (Also the compiled advance's, at the end of its steps:
    :mod:`moorline.kernels.advance`.)"""
    n = positions.shape[0]
    j = -1
    for i in range(n - 2, -1, -1):
        if positions[i, 2] <= mudline < positions[i + 1, 2]:
            j = i
            break
    if j < 0:
        for c in range(3):
            tdp[c], force[c] = positions[0, c], node_force[0, c]
        return
    t = (mudline - positions[j, 2]) / (positions[j + 1, 2] - positions[j, 2])
    s = 1 - t
    for c in range(3):
        tdp[c] = s * positions[j, c] + t * positions[j + 1, c]
        force[c] = (s * _node_tension(positions, tension, node_force, length, j, c)
                    + t * _node_tension(positions, tension, node_force, length, j + 1, c))


@inlined
def embedded_lengths(length, fraction, unstretched):
    """The embedded stretched and unstretched lengths [m] of segments of lengths
    ``length`` and ``unstretched`` and embedded fractions ``fraction``: the sums in order
    of the products, as :func:`moorline.results._embedded` computes them, bit for bit."""
    stretched = unstretched_sum = 0.0
    for j in range(length.shape[0]):
        stretched += length[j] * fraction[j]
        unstretched_sum += unstretched[j] * fraction[j]
    return stretched, unstretched_sum


@inlined
def _node_tension(positions, tension, node_force, length, k, c):
    """Component c of the internal force at node k: the reaction at an end, inside the mean
    of its two segments' tension vectors, ``0.5 (T_a d_a / l_a + T_b d_b / l_b)``."""
    last = positions.shape[0] - 1
    if k == 0:
        return node_force[0, c]
    if k == last:
        return -node_force[last, c]
    da = positions[k, c] - positions[k - 1, c]
    db = positions[k + 1, c] - positions[k, c]
    return 0.5 * (tension[k - 1] * (da / length[k - 1]) + tension[k] * (db / length[k]))
