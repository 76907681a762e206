"""The fairlead path between communication points, shared by the FMU and its tests.

An FMI 2.0 co-simulation master gives the fairlead position only at the communication points.
Joining them by straight lines makes the fairlead velocity jump at every point, which excites
the stiff axial modes of a taut line (MoorDyn's peak tension moves by about 2% at 0.1 s
steps). The FMU moves the fairlead along a C1 path instead: on [t_(n-1), t_n] a cubic Hermite
curve (``LineSimulator.advance(t_n, p_n, velocity=v_n)``) that starts with the velocity the
previous interval ended with and ends with ``v_n`` from :func:`point_velocity`: the slope at
t_n of the quadratic through the last three points (t_(n-2), p_(n-2)), (t_(n-1), p_(n-1)),
(t_n, p_n), any spacing. It is causal (no look-ahead), exact for a quadratic motion, and
second-order accurate for a smooth one. On the first step from rest, with two points only,
``v_n`` is the chord velocity.

The module name is unique on purpose: it is imported from the FMU's resources folder, next
to other FMUs' modules in the same Python process.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

#: Points kept by a caller: the last three define the velocity at the newest one.
HISTORY = 3


def point_velocity(times: Sequence[float], points: Sequence) -> np.ndarray:
    """Fairlead velocity at the newest of the last (up to) three communication points.

    Parameters
    ----------
    times : sequence of float  [s]  increasing, oldest first; only the last three are used.
    points : sequence of (3,) array_like  [m]  fairlead positions at ``times``.

    Returns
    -------
    ndarray (3,)  [m/s]  zero for a single point, the chord velocity for two, the slope of
    the Lagrange quadratic at the newest time for three or more.
    """
    t = [float(v) for v in times[-HISTORY:]]
    p = [np.asarray(v, dtype=float) for v in points[-HISTORY:]]
    if len(t) != len(p):
        raise ValueError(f"{len(t)} times but {len(p)} points")
    if len(t) == 1:
        return np.zeros(3)
    if len(t) == 2:
        return (p[1] - p[0]) / (t[1] - t[0])
    t0, t1, t2 = t
    # derivative at t2 of the quadratic through (t0, p0), (t1, p1), (t2, p2)
    w0 = (t2 - t1) / ((t0 - t1) * (t0 - t2))
    w1 = (t2 - t0) / ((t1 - t0) * (t1 - t2))
    w2 = (2.0 * t2 - t0 - t1) / ((t2 - t0) * (t2 - t1))
    return w0 * p[0] + w1 * p[1] + w2 * p[2]
