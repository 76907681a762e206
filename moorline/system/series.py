"""Time series of a mooring-system simulation: the columns, the run loop, statistics."""
from __future__ import annotations

import csv
import time as _clock
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..errors import ConfigError, ConvergenceError
from ..window import last_window
from .results import SystemResult
from .statics import DOFS

#: Per-line columns, with FMI structured names ``line[i].<name>`` (i from 1).
LINE_COLUMNS = ("fairlead_tension", "anchor_tension", "tdp_x", "tdp_y")
_LINE_READ = {"fairlead_tension": lambda l: l.fairlead_tension,
              "anchor_tension": lambda l: l.anchor_tension,
              "tdp_x": lambda l: float(l.tdp[0]), "tdp_y": lambda l: float(l.tdp[1])}


def series_columns(n_lines: int) -> tuple[str, ...]:
    """CSV columns (SI): time, the pose, force and moment (global axes, about the reference
    point), then :data:`LINE_COLUMNS` of every line."""
    return ("time", *DOFS, "force_x", "force_y", "force_z", "moment_x", "moment_y",
            "moment_z", *(f"line[{i + 1}].{name}" for i in range(n_lines)
                          for name in LINE_COLUMNS))


def series_row(result: SystemResult) -> list[float]:
    """One row of :func:`series_columns` from a result."""
    row = [result.time, *result.pose.tolist(), *result.force.tolist(), *result.moment.tolist()]
    for line in result.lines:
        row += [float(_LINE_READ[name](line)) for name in LINE_COLUMNS]
    return row


@dataclass
class SystemSeries:
    """Rows of :func:`series_columns`, the wall time of the loop, and a failure if any."""

    columns: tuple[str, ...]
    rows: list = field(default_factory=list)
    wall_time: float = 0.0
    failure: ConvergenceError | ConfigError | None = None
    failure_time: float | None = None

    def column(self, name: str) -> np.ndarray:
        k = self.columns.index(name)
        return np.array([row[k] for row in self.rows])

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second of the loop."""
        span = self.rows[-1][0] - self.rows[0][0] if self.rows else 0.0
        return span / self.wall_time if self.wall_time > 0 else float("inf")

    def stats(self, window: float) -> dict:
        """Max/min/mean over the last ``window`` seconds [SI]: ``lines`` (each line's
        fairlead and anchor tension, by column name), ``force`` and ``moment`` (per axis)."""
        t = self.column("time")
        last = last_window(t, window)

        def summary(name):
            v = self.column(name)[last]
            return {"max": float(v.max()), "min": float(v.min()), "mean": float(v.mean())}

        lines = {name: summary(name) for name in self.columns
                 if name.startswith("line[") and name.endswith("tension")}
        return {"lines": lines, "force": [summary(f"force_{a}") for a in "xyz"],
                "moment": [summary(f"moment_{a}") for a in "xyz"]}

    def write_csv(self, path) -> None:
        with open(path, "w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(self.columns)
            writer.writerows(self.rows)


def run_motion(sim, path, duration: float, dt: float, *,
               on_result: Callable[[SystemResult], None] | None = None) -> SystemSeries:
    """Drive an initialised :class:`~moorline.system.simulator.SystemSimulator` along
    ``path`` for ``duration`` [s], recording every ``dt`` [s]; a solver failure or a pose
    out of reach ends the series early and is kept in ``failure``. ``on_result`` is called
    with every recorded result, the start's first (a sweep's per-line statistics)."""
    if not (dt > 0 and duration > 0):
        raise ConfigError("dt" if not dt > 0 else "duration", dt if not dt > 0 else duration,
                          "must be > 0")
    start = sim.result
    series = SystemSeries(series_columns(len(start.lines)), [series_row(start)])
    record = on_result if on_result is not None else (lambda result: None)
    record(start)
    n = max(1, int(round(duration / dt)))
    t0 = _clock.perf_counter()
    t = start.time
    try:
        for k in range(1, n + 1):
            t = start.time + k * dt
            result = sim.advance_path(t, path)
            series.rows.append(series_row(result))
            record(result)
    except (ConvergenceError, ConfigError) as exc:
        series.failure, series.failure_time = exc, t
    series.wall_time = _clock.perf_counter() - t0
    return series


def plot_series(series: SystemSeries, path, title: str) -> None:
    """Force on the vessel and the fairlead tensions against time (matplotlib, imported
    here; an Agg figure of :func:`moorline.plots._figure`, pyplot untouched)."""
    from ..plots import _figure

    fig = _figure()
    fig.set_size_inches(8.0, 6.0)
    top, bottom = fig.subplots(2, 1, sharex=True)
    t = series.column("time")
    for axis in "xyz":
        top.plot(t, series.column(f"force_{axis}") / 1e3, label=f"F{axis}")
    top.set_ylabel("force on vessel [kN]")
    top.legend()
    for name in series.columns:
        if name.endswith(".fairlead_tension"):
            bottom.plot(t, series.column(name) / 1e3, label=name.split(".")[0])
    bottom.set_ylabel("fairlead tension [kN]")
    bottom.set_xlabel("time [s]")
    bottom.legend()
    top.set_title(title)
    fig.savefig(path, dpi=120)
