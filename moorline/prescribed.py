"""Prescribed fairlead motions (the paper's forced surge, Section 5.2) and their time series."""
from __future__ import annotations

import csv
import math
import time as _clock
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .errors import ConfigError, ConvergenceError
from .fmu.line import LINE_CHANNELS
from .results import LineResult

#: Columns of a time series, in CSV order (SI units): time, then the line's channels that a
#: result has a value for (declared once, in :data:`moorline.fmu.line.LINE_CHANNELS`).
COLUMNS = ("time", *LINE_CHANNELS.recorded_names)


@dataclass(frozen=True)
class Surge:
    """``x(t) = x0 + r(t) a sin(2 pi t / T) e`` with the smooth ramp ``r = 3s^2 - 2s^3``,
    ``s = t / (R T)`` clipped to [0, 1] (R = ``ramp_periods``; R = 0: no ramp).

    Attributes
    ----------
    amplitude : [m]  a.
    period : [s]  T.
    ramp_periods : R.
    direction : unit vector e (default x).
    """

    amplitude: float
    period: float
    ramp_periods: float = 1.0
    direction: tuple = (1.0, 0.0, 0.0)

    def __post_init__(self):
        for name in ("amplitude", "period", "ramp_periods"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value)):
                raise ConfigError(name, value, "must be a finite number")
        if self.period <= 0:
            raise ConfigError("period", self.period, "must be > 0 s")
        if self.ramp_periods < 0:
            raise ConfigError("ramp_periods", self.ramp_periods, "must be >= 0")

    def ramp(self, t: float) -> tuple[float, float, float]:
        """r and its first two time derivatives."""
        span = self.ramp_periods * self.period
        if span <= 0 or t >= span:
            return 1.0, 0.0, 0.0
        s = max(t, 0.0) / span
        return 3 * s**2 - 2 * s**3, 6 * s * (1 - s) / span, (6 - 12 * s) / span**2

    def path(self, x0: np.ndarray) -> Callable[[float], tuple]:
        """``path(t) -> (position, velocity, acceleration)`` of the fairlead, exact."""
        e = np.asarray(self.direction, dtype=float)
        e = e / np.linalg.norm(e)
        w = 2 * np.pi / self.period
        a = self.amplitude

        def at(t: float):
            r, dr, ddr = self.ramp(t)
            sn, cs = math.sin(w * t), math.cos(w * t)
            x = a * r * sn
            v = a * (dr * sn + r * w * cs)
            acc = a * (ddr * sn + 2 * dr * w * cs - r * w * w * sn)
            return x0 + x * e, v * e, acc * e

        return at


def result_row(res: LineResult) -> list[float]:
    """One time-series row (see :data:`COLUMNS`) of a result."""
    return [res.time, *LINE_CHANNELS.recorded_values(res)]


@dataclass
class TimeSeries:
    """Rows of :data:`COLUMNS`, the wall time of the time loop, and a failure if any: the
    solver's ConvergenceError, or the ConfigError of a fairlead driven out of reach, with
    ``failure_time`` the time of the step that failed [s]."""

    rows: list = field(default_factory=list)
    wall_time: float = 0.0
    failure: ConvergenceError | ConfigError | None = None
    failure_time: float | None = None

    def column(self, name: str) -> np.ndarray:
        return np.array([row[COLUMNS.index(name)] for row in self.rows])

    def last_period_stats(self, period: float) -> dict:
        """Max/min/mean of the tensions and max/min of TDP x over the last ``period`` [SI]."""
        t = self.column("time")
        last = t >= t[-1] - period - 1e-9
        stats = {}
        for name in ("fairlead_tension", "anchor_tension"):
            v = self.column(name)[last]
            stats[name] = {"max": float(v.max()), "min": float(v.min()), "mean": float(v.mean())}
        tdp = self.column("tdp_x")[last]
        stats["tdp_x"] = {"max": float(tdp.max()), "min": float(tdp.min())}
        return stats

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second of the time loop."""
        span = self.rows[-1][0] - self.rows[0][0] if self.rows else 0.0
        return span / self.wall_time if self.wall_time > 0 else float("inf")

    def write_csv(self, path) -> None:
        with open(path, "w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(COLUMNS)
            writer.writerows(self.rows)


def run_surge(sim, surge: Surge, periods: float, dt: float,
              progress: Callable[[int], None] | None = None) -> TimeSeries:
    """Drive an initialised :class:`~moorline.dynamics.LineSimulator` along ``surge`` for
    ``periods`` periods, recording every ``dt`` [s]; a solver failure ends the series early
    and is kept in ``TimeSeries.failure``; so does a fairlead driven out of the line's reach."""
    if not (dt > 0 and periods > 0):
        raise ConfigError("dt" if not dt > 0 else "periods", dt if not dt > 0 else periods,
                          "must be > 0")
    start = sim.result
    path = surge.path(start.positions[-1].copy())
    series = TimeSeries(rows=[result_row(start)])
    n = int(round(periods * surge.period / dt))
    t0 = _clock.perf_counter()
    try:
        for k in range(1, n + 1):
            t = start.time + k * dt
            series.rows.append(result_row(sim.advance_path(t, path)))
            if progress is not None:
                progress(1)
    except (ConvergenceError, ConfigError) as exc:
        series.failure, series.failure_time = exc, t
    series.wall_time = _clock.perf_counter() - t0
    return series


def stats_table(stats: dict) -> str:
    """The text table of ``moorline simulate``'s statistics.

    Parameters
    ----------
    stats : dict  :meth:`TimeSeries.last_period_stats` [SI], ``real_time_factor`` and,
        optionally, ``solver``: the :class:`~moorline.dynamics.SolverStats` as a dict.

    Returns
    -------
    str  max/min/mean fairlead and anchor tension [kN], the TDP x range [m], the
    real-time factor and the solver's work, one line each.
    """
    lines = [f"{'':<18}{'max kN':>10}{'min kN':>10}{'mean kN':>10}"]
    for name in ("fairlead_tension", "anchor_tension"):
        s = stats[name]
        lines.append(f"{name:<18}{s['max'] / 1e3:10.1f}{s['min'] / 1e3:10.1f}"
                     f"{s['mean'] / 1e3:10.1f}")
    lines.append(f"TDP x             {stats['tdp_x']['min']:.2f} .. {stats['tdp_x']['max']:.2f} m")
    lines.append(f"real-time factor  {stats['real_time_factor']:.1f}")
    if "solver" in stats:
        work = stats["solver"]
        lines.append(f"solver            {work['steps']} steps, "
                     f"{work['evaluations'] / max(work['steps'], 1):.1f} force evaluations "
                     f"per step, {work['retried_steps']} retried")
    return "\n".join(lines)
