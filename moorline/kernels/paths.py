"""The compiled fairlead paths: a :class:`~moorline.dynamics.paths.FairleadPath` (cubic
Hermite), and a :class:`~moorline.motions.MotionPath` of a :class:`~moorline.motions.Surge`
or :class:`~moorline.motions.Harmonic`, packed into one float array (:func:`pack_path`)
and evaluated by :func:`fairlead_motion`; and the fairlead's reach check
(:meth:`moorline.model.LineModel.check_fairlead`, :func:`within_reach`). The one compiled
Hermite of the package: the equal steps (:mod:`moorline.kernels.advance`), the error
control (:mod:`moorline.kernels.adaptive`) and the system's lines
(:mod:`moorline.kernels.system`) all evaluate it here.

Bit for bit the Python paths (``tests/test_adaptive_kernel.py``): the same IEEE operations
in the same order, with ``pow`` for their powers as Python's ``s**3`` (glibc's
``pow(s, 2.0)`` is not always ``s * s``; the exponents come in the packed path, so that
LLVM cannot turn them into products), and libm's ``sin`` and ``cos``, as Python's
``math``.
"""
from __future__ import annotations

import math

import numpy as np

from .jit import kernel

# entries of the packed ``path``: its kind, the exponents 2 and 3 (as data, so that LLVM
# cannot turn the powers into products), then by kind
KIND, TWO, THREE = 0, 1, 2
HERMITE, SURGE, HARMONIC = 0.0, 1.0, 2.0
T0, T1, P0, P1, V0, V1 = 3, 4, 5, 8, 11, 14          # FairleadPath
SPAN, OMEGA, ORIGIN, AMPLITUDE, UNIT, PHASE = 3, 4, 5, 8, 9, 12   # Surge, Harmonic
N_PATH = 17
# columns of a line's ``reach`` (:func:`reach_of`): the padeye, the longest chord [m],
# the mudline [m]
AX, AY, AZ, REACH, MUDLINE = range(5)


def hermite_template() -> np.ndarray:
    """A packed Hermite path with its exponents and nothing else (a kernel fills in the
    times, points and velocities)."""
    out = np.zeros(N_PATH)
    out[KIND], out[TWO], out[THREE] = HERMITE, 2.0, 3.0
    return out


def pack_path(path) -> np.ndarray | None:
    """The packed ``path`` of a :class:`~moorline.dynamics.paths.FairleadPath` or of a
    :class:`~moorline.motions.MotionPath` of a :class:`~moorline.motions.Surge` or
    :class:`~moorline.motions.Harmonic` (None for any other path: it is evaluated in
    Python)."""
    from ..dynamics.paths import FairleadPath
    from ..motions import Harmonic, MotionPath, Surge
    if type(path) is FairleadPath:
        out = hermite_template()
        out[T0], out[T1] = path.t0, path.t1
        for start, rows in zip((P0, P1, V0, V1), path._rows):
            out[start:start + 3] = rows
        return out
    if type(path) is not MotionPath or type(path.motion) not in (Surge, Harmonic):
        return None
    out = hermite_template()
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


def reach_of(model) -> list[float]:
    """A line's ``reach`` row (:data:`AX` ...): what :meth:`LineModel.check_fairlead`
    checks a point against, as it computes it."""
    from ..model import MAX_CHORD_STRAIN
    return [*model.anchor.tolist(), model.length * (1.0 + MAX_CHORD_STRAIN),
            float(model.environment.mudline)]


@kernel
def pymax(a, b):
    """Python's ``max(a, b)`` of two floats."""
    return b if b > a else a


@kernel
def pymin(a, b):
    """Python's ``min(a, b)`` of two floats."""
    return b if b < a else a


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
        s = pymax(t, 0.0) / span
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
def fill_hermite(path, t0, t1, p0, p1, v0, v1, linear):
    """Make the packed Hermite ``path`` (exponents set) the one of
    :class:`~moorline.dynamics.paths.FairleadPath` from (t0, p0, v0) to (t1, p1, v1)
    (3-vectors), or, when ``linear``, of :meth:`FairleadPath.linear` (the velocities
    ``(p1 - p0) / (t1 - t0)``, as numpy's)."""
    path[T0], path[T1] = t0, t1
    for p in range(3):
        path[P0 + p], path[P1 + p] = p0[p], p1[p]
        if linear:
            v = (p1[p] - p0[p]) / (t1 - t0)
            path[V0 + p], path[V1 + p] = v, v
        else:
            path[V0 + p], path[V1 + p] = v0[p], v1[p]


@kernel
def within_reach(reach, two, x, y, z):
    """Whether :meth:`moorline.model.LineModel.check_fairlead` passes the point
    (x, y, z) [m]: finite, above the mudline, within reach of the padeye, not on it
    (the same operations: the chord with ``pow`` as Python's ``**``, ``two`` being 2)."""
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
        return False
    if z <= reach[MUDLINE]:
        return False
    chord = math.sqrt((x - reach[AX]) ** two + (y - reach[AY]) ** two + (z - reach[AZ]) ** two)
    return not (chord > reach[REACH] or chord < 1e-6)
