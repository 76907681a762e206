"""Input timing: where the FMU's position inputs go over one communication step.

An FMI 2.0 master sets the inputs, then calls ``doStep(t, h)``. The FMU needs the path of
its position inputs over [t, t + h]; this module gives the path's end (position and
velocity at t + h) from the master's past values, for the two timings of the parameter
``input_timing``:

``"standard"`` (default, FMI 2.0): the inputs set before ``doStep(t, h)`` are the values at
    t. The end point is extrapolated causally: the quadratic through the last three
    communication points (any spacing), evaluated with its slope at t + h
    (:func:`extrapolate`); a straight line with two points, a constant with one. When the
    master also connects the velocity inputs, the extrapolation is
    p + v h + a h^2 / 2 with a from the last two velocities. The model moves from where it is
    now with its present velocity to that end point along a cubic Hermite curve: the path is
    C1 (no jump in position or velocity), and its distance from the master's values is the
    extrapolation error, about h^3 |p'''| (no drift: each step aims at the extrapolation of
    the master's own values, not of the model's path).
``"end_of_step"``: the inputs set before ``doStep(t, h)`` are the values at t + h (masters
    that pass the next step's positions). The end velocity is the slope at t + h of the
    quadratic through the last three points (:func:`point_velocity`).

Measured figures for both are in the README's FMU section.
"""
from __future__ import annotations

from operator import itemgetter
from typing import Sequence

import numpy as np

STANDARD = "standard"
END_OF_STEP = "end_of_step"
TIMINGS = (STANDARD, END_OF_STEP)
#: Communication points a history keeps: three define a quadratic.
HISTORY = 3
#: Times closer than this [s] are the same communication point (a retried step).
SAME_TIME = 1e-12


def _lagrange(times: Sequence[float], points: Sequence, t: float):
    """Value and slope at ``t`` of the polynomial through the last (up to) three points."""
    ts = [float(v) for v in times[-HISTORY:]]
    ps = [[float(c) for c in v] for v in points[-HISTORY:]]
    if len(ts) != len(ps) or not ts:
        raise ValueError(f"{len(ts)} times but {len(ps)} points")
    value, slope = _lagrange_floats(ts, ps, t)
    return np.array(value), np.array(slope)


def _lagrange_floats(ts: list, ps: list, t: float) -> tuple[list, list]:
    """:func:`_lagrange` on one to three times and points already in Python floats (plain
    floats per component: this runs once per communication step)."""
    if len(ts) == 1:
        return list(ps[0]), [0.0] * len(ps[0])
    if len(ts) == 2:
        d = ts[1] - ts[0]
        slope = [(b - a) / d for a, b in zip(*ps)]
        return [b + s * (t - ts[1]) for b, s in zip(ps[1], slope)], slope
    t0, t1, t2 = ts
    d0, d1, d2 = (t0 - t1) * (t0 - t2), (t1 - t0) * (t1 - t2), (t2 - t0) * (t2 - t1)
    e0, e1, e2, tt = t - t0, t - t1, t - t2, 2 * t     # each difference computed once
    v0, v1, v2 = e1 * e2 / d0, e0 * e2 / d1, e0 * e1 / d2
    s0, s1, s2 = (tt - t1 - t2) / d0, (tt - t0 - t2) / d1, (tt - t0 - t1) / d2
    value, slope = [], []
    for a, b, c in zip(*ps):      # a loop, not two comprehensions: half the time for 3
        value.append(a * v0 + b * v1 + c * v2)
        slope.append(a * s0 + b * s1 + c * s2)
    return value, slope


def point_velocity(times: Sequence[float], points: Sequence) -> np.ndarray:
    """Velocity at the newest of the last (up to) three points.

    Parameters
    ----------
    times : sequence of float  [s]  increasing, oldest first; only the last three are used.
    points : sequence of array_like  [m]  positions at ``times``.

    Returns
    -------
    ndarray  [m/s]  zero for a single point, the chord velocity for two, the slope of the
    quadratic through the last three at the newest time otherwise (exact for a quadratic).
    """
    return _lagrange(times, points, float(times[-1]))[1]


def extrapolate(times: Sequence[float], points: Sequence, t: float):
    """Position and velocity at ``t`` of the quadratic through the last three points.

    Returns
    -------
    (ndarray, ndarray)  [m], [m/s]; a straight line through two points, a constant for one.
    """
    return _lagrange(times, points, float(t))


class InputHistory:
    """The master's last position (and velocity) inputs at the communication points.

    Parameters
    ----------
    timing : "standard" or "end_of_step" (see the module).
    """

    def __init__(self, timing: str = STANDARD):
        if timing not in TIMINGS:
            raise ValueError(f"input_timing {timing!r} is not one of {TIMINGS}")
        self.timing = timing
        self._late = timing == END_OF_STEP
        self.entries: list[tuple[float, list[float], list[float] | None]] = []
        #: a step was committed since :meth:`start`
        self.stepped = False

    def start(self, time: float, position) -> None:
        """The initial point: the model at rest at ``position`` at ``time``."""
        self.entries = [(float(time), [float(v) for v in position], None)]
        self.stepped = False

    def retime(self, time: float) -> None:
        """Move a history of one point (nothing stepped yet) to another start time."""
        _, p, v = self.entries[-1]
        self.entries = [(float(time), p, v)]

    def step_end(self, t0: float, h: float, position, velocity=None):
        """The path's end for ``doStep(t0, h)`` with the inputs ``position`` (and
        ``velocity``, when the master sets it), and the history to keep if the step succeeds.

        Returns
        -------
        target : list of float  [m]  where the model is to be at t0 + h.
        velocity : list of float  [m/s]  its velocity there.
        entries : list  the history after the step (give it to :meth:`commit`).
        """
        p = list(map(float, position))
        t1 = t0 + h
        late = self._late
        at = t1 if late else t0
        limit = at - SAME_TIME
        if velocity is None and not late:
            # the usual step (standard timing, positions only, a time after the history's):
            # the quadratic through the last two points and this one, what the loop below
            # gives when HISTORY is 3 and the kept times ascend
            old = self.entries
            if len(old) >= 2 and old[-2][0] < old[-1][0] < limit:
                a, b = old[-2], old[-1]
                target, end_velocity = _lagrange_floats([a[0], b[0], at], [a[1], b[1], p], t1)
                return target, end_velocity, [a, b, (at, p, None)]
        v = None if velocity is None else list(map(float, velocity))
        entries = []
        for entry in self.entries:
            if entry[0] < limit:
                entries.append(entry)
        entries.append((at, p, v))
        del entries[:-HISTORY]
        if late and v is not None:
            return p, v, entries
        if late:
            _, slope = _lagrange_floats(*_times_and_points(entries), t1)
            return p, slope, entries
        if v is None:
            target, end_velocity = _lagrange_floats(*_times_and_points(entries), t1)
            return target, end_velocity, entries
        previous = entries[-2] if len(entries) > 1 and entries[-2][2] is not None else None
        if previous is None:
            acceleration = [0.0] * len(v)
        else:
            dt = t0 - previous[0]
            acceleration = [(a - b) / dt for a, b in zip(v, previous[2])]
        return ([x + u * h + 0.5 * a * h * h for x, u, a in zip(p, v, acceleration)],
                [u + a * h for u, a in zip(v, acceleration)], entries)

    def commit(self, entries, stepped: bool = True) -> None:
        """Keep ``entries`` (from :meth:`step_end`: a fresh list, kept as it is)."""
        self.entries = entries
        self.stepped = stepped


_time_of, _point_of = itemgetter(0), itemgetter(1)


def _times_and_points(entries) -> tuple[list, list]:
    """The times and the positions of history entries."""
    return list(map(_time_of, entries)), list(map(_point_of, entries))
