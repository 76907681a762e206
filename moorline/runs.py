"""Load cases: one prescribed-motion run of one line, as values that pickle.

The API, in three objects::

    from moorline.motions import Surge
    from moorline.runs import LoadCase, SolverOptions, run_case

    case = LoadCase(line="xiong2016-A", motion=Surge(amplitude=6.0, period=10.0),
                    duration=40.0, output_dt=0.05, solver=SolverOptions(dt_max=0.1))
    result = run_case(case)                  # -> CaseResult
    result.statistics["fairlead_tension"]["max"]      # [N], over the last window
    result.series.column("tdp_x")            # the time series, one column per channel
    result.solver.evaluations                # the solver's work
    case.case_id, case.parameters()          # stable id and flat parameters (for sweeps)

- :class:`LoadCase` (frozen): the line (a bundled case name, a configuration file path or
  a :class:`~moorline.model.LineModel`), the fairlead motion (:mod:`moorline.motions`), the
  duration and output step [s], the solver options (:class:`SolverOptions`), how the
  simulator is told the motion (``fairlead_path``) and the window of the statistics.
  ``case_id`` is a hash of ``parameters()``, the same in every process and session.
- :func:`run_case` solves the statics with the fairlead where the motion starts, then
  advances the line to every output time. A solver failure or a fairlead driven out of reach
  mid-run does not raise: the result keeps the series up to the failure and the error
  (``result.failure``). An invalid case raises :class:`~moorline.errors.ConfigError` and
  failing statics raise :class:`~moorline.errors.ConvergenceError`, before any step.
- :class:`CaseResult` (frozen): the case, the :class:`TimeSeries`, the statistics of the
  last window (None after a failure) and the :class:`~moorline.dynamics.SolverStats`.

Everything here pickles to equal objects, so cases can be run on worker processes.
"""
from __future__ import annotations

import csv
import hashlib
import json
import math
import time as _clock
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import numpy as np

from .errors import ConfigError, ConvergenceError, equal_values
from .fmu.line import LINE_CHANNELS
from .model import LineModel
from .motions import MOTIONS, Harmonic, MotionTable, Surge
from .results import LineResult
from .window import last_window

if TYPE_CHECKING:
    from .dynamics import SolverStats

#: Columns of a line's time series, in CSV order (SI units): time, then the line's channels
#: that a result has a value for (declared once, in :data:`moorline.fmu.line.LINE_CHANNELS`).
COLUMNS = ("time", *LINE_CHANNELS.recorded_names)

#: How the simulator is told the motion (:attr:`LoadCase.fairlead_path`).
FAIRLEAD_PATHS = {
    "exact": "the motion itself at every internal step",
    "hermite": "position and velocity at the output times only, a cubic Hermite curve in "
               "between (what a co-simulation master gives)",
    "linear": "positions at the output times only, straight lines in between",
}

#: Channels whose statistics a series reports when it has them: max/min/mean, or max/min.
_STATISTICS = {"fairlead_tension": ("max", "min", "mean"), "anchor_tension": ("max", "min", "mean"),
               "tdp_x": ("max", "min")}


def result_row(res: LineResult) -> list[float]:
    """One time-series row (see :data:`COLUMNS`) of a result."""
    return [res.time, *LINE_CHANNELS.recorded_values(res)]


@dataclass(frozen=True, eq=False)
class TimeSeries:
    """Samples of named channels at increasing times: the record of every run (moorline's,
    MoorDyn's in the cross-check, the FMU's through a host).

    Attributes
    ----------
    rows : ndarray (n, len(columns))  [SI]  one row per time; read-only.
    columns : tuple of str  the channel of each column, ``time`` first (default
        :data:`COLUMNS`).
    wall_time : float  [s]  wall-clock time of the time loop (statics excluded).
    failure : ConvergenceError or ConfigError or None  what stopped the run early: the
        solver's error, or the ConfigError of a fairlead driven out of reach.
    failure_time : float or None  [s]  the time of the step that failed.
    """

    rows: np.ndarray
    columns: tuple = COLUMNS
    wall_time: float = 0.0
    failure: ConvergenceError | ConfigError | None = None
    failure_time: float | None = None

    def __post_init__(self):
        columns = tuple(self.columns)
        rows = np.array(self.rows, dtype=float).reshape(-1, len(columns))
        rows.flags.writeable = False
        object.__setattr__(self, "rows", rows)
        object.__setattr__(self, "columns", columns)

    def __len__(self) -> int:
        return len(self.rows)

    def column(self, name: str) -> np.ndarray:
        """The samples of channel ``name`` [SI]."""
        try:
            return self.rows[:, self.columns.index(name)]
        except ValueError:
            raise KeyError(f"no column {name!r}; the series has {', '.join(self.columns)}") \
                from None

    def last_period_stats(self, period: float) -> dict:
        """Statistics over the samples of the last ``period`` [s], both ends included:
        max/min/mean of the tensions and max/min of TDP x, for the channels present [SI]."""
        t = self.column("time")
        last = last_window(t, period)
        return {name: {stat: float(getattr(np, stat)(self.column(name)[last])) for stat in stats}
                for name, stats in _STATISTICS.items() if name in self.columns}

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second of the time loop."""
        span = float(self.rows[-1, 0] - self.rows[0, 0]) if len(self.rows) else 0.0
        return span / self.wall_time if self.wall_time > 0 else float("inf")

    def write_csv(self, path: str | Path) -> None:
        """Write the columns and rows as CSV (SI units)."""
        with open(path, "w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(self.columns)
            writer.writerows(self.rows.tolist())

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return (self.columns == other.columns and self.rows.shape == other.rows.shape
                and np.array_equal(self.rows, other.rows, equal_nan=True)
                and self.wall_time == other.wall_time and self.failure == other.failure
                and self.failure_time == other.failure_time)

    def __hash__(self) -> int:
        return hash((self.columns, self.rows.tobytes(), self.wall_time))

    def __reduce__(self):
        return type(self), (self.rows, self.columns, self.wall_time, self.failure,
                            self.failure_time)


@dataclass(frozen=True)
class SolverOptions:
    """Keyword arguments of :class:`~moorline.dynamics.LineSimulator` for a case; None
    leaves the simulator's default (so a case does not restate, or freeze, the defaults).

    Attributes
    ----------
    dt_max : float  [s]  longest internal step.
    scheme : str  "generalized-alpha" or "newmark".
    rho_inf : float  spectral radius at infinite frequency (generalised-alpha).
    tolerance : float  relative Newton tolerance.
    max_iterations : int  Newton iterations per step before a retry.
    max_halvings : int  retries of a failed step, each with half the step.
    adaptive : bool  internal steps chosen by error control (:mod:`moorline.dynamics.control`).
    rtol : float  its relative tolerance.
    atol : float  [N]  its absolute tolerance on the segment tension error.
    dt_min : float  [s]  its shortest step.
    backend : str  "auto", "numba" (the compiled kernels) or "numpy" (the reference).
    """

    dt_max: float | None = None
    scheme: str | None = None
    rho_inf: float | None = None
    tolerance: float | None = None
    max_iterations: int | None = None
    max_halvings: int | None = None
    adaptive: bool | None = None
    rtol: float | None = None
    atol: float | None = None
    dt_min: float | None = None
    backend: str | None = None

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None:
                continue
            if f.name in ("scheme", "backend"):
                if not isinstance(value, str):
                    raise ConfigError(f"solver.{f.name}", value, "must be a name (a string)")
            elif f.name == "adaptive":
                if not isinstance(value, bool):
                    raise ConfigError("solver.adaptive", value, "must be true or false")
            elif isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value):
                raise ConfigError(f"solver.{f.name}", value, "must be a finite number")

    def keywords(self) -> dict:
        """The options that are set, as keyword arguments of the simulator."""
        return {f.name: getattr(self, f.name) for f in fields(self)
                if getattr(self, f.name) is not None}


def _canonical(value):
    """A JSON-ready, order-independent form of a parameter value (for hashing)."""
    if isinstance(value, np.ndarray):
        return _canonical(value.tolist())
    if isinstance(value, (list, tuple)):
        return [_canonical(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _canonical(v) for k, v in value.items()}
    if hasattr(value, "__dataclass_fields__"):
        return {"type": type(value).__name__,
                **{f.name: _canonical(getattr(value, f.name)) for f in fields(value)}}
    if isinstance(value, float):
        return repr(value)            # exact, and NaN/inf stay JSON
    return value


def _digest(value) -> str:
    text = json.dumps(_canonical(value), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


@dataclass(frozen=True)
class LoadCase:
    """One prescribed-motion run of one line.

    Attributes
    ----------
    line : str or LineModel
        A bundled case name (``moorline cases``), a configuration file (``.toml`` or a
        MoorDyn ``.dat``; a :class:`~pathlib.Path` is kept as its string), or a model.
    motion : Surge, Harmonic or MotionTable
        The fairlead motion about the line's fairlead (:mod:`moorline.motions`).
    duration : float  [s]  simulated time from t = 0.
    output_dt : float  [s]  recording step; ``duration / output_dt`` is rounded to whole
        steps.
    solver : SolverOptions
    fairlead_path : str
        How the simulator is told the motion, one of :data:`FAIRLEAD_PATHS`: "exact"
        (default), "hermite" or "linear".
    window : float or None  [s]
        Span of the statistics at the end of the run; default the motion's period (the
        whole run for a table).
    name : str  a label (not part of the parameters or the id).
    """

    line: str | LineModel
    motion: Surge | Harmonic | MotionTable
    duration: float
    output_dt: float = 0.05
    solver: SolverOptions = field(default_factory=SolverOptions)
    fairlead_path: str = "exact"
    window: float | None = None
    name: str = field(default="", compare=False)

    def __post_init__(self):
        line = str(self.line) if isinstance(self.line, Path) else self.line
        if not isinstance(line, (str, LineModel)):
            raise ConfigError("line", self.line, "must be a bundled case name, a file path or "
                                                 "a LineModel")
        object.__setattr__(self, "line", line)
        if not isinstance(self.motion, MOTIONS):
            raise ConfigError("motion", self.motion,
                              f"must be one of {', '.join(m.__name__ for m in MOTIONS)}")
        if not isinstance(self.solver, SolverOptions):
            raise ConfigError("solver", self.solver, "must be a SolverOptions")
        for name in ("duration", "output_dt") + (("window",) if self.window is not None else ()):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not (math.isfinite(value) and value > 0):
                raise ConfigError(name, value, "must be a positive number of seconds")
            object.__setattr__(self, name, float(value))
        if self.output_dt > self.duration:
            raise ConfigError("output_dt", self.output_dt,
                              f"must not exceed the duration ({self.duration:g} s)")
        if self.fairlead_path not in FAIRLEAD_PATHS:
            raise ConfigError("fairlead_path", self.fairlead_path,
                              f"must be one of {', '.join(FAIRLEAD_PATHS)}")
        if isinstance(self.motion, MotionTable) and self.duration > self.motion.times[-1] + 1e-9:
            raise ConfigError("duration", self.duration,
                              f"must not exceed the motion table's end "
                              f"({self.motion.times[-1]:g} s)")

    @property
    def steps(self) -> int:
        """Number of output steps."""
        return int(round(self.duration / self.output_dt))

    @property
    def statistics_window(self) -> float:
        """[s] the span of :attr:`CaseResult.statistics`."""
        if self.window is not None:
            return self.window
        return getattr(self.motion, "period", self.duration)

    def parameters(self) -> dict:
        """Every parameter of the case as one flat ``{name: scalar}`` dict (a row of a
        load-case table): ``line`` (the name or path; a model's name and a digest of its
        value), ``motion.<field>``, ``duration``, ``output_dt``, ``solver.<option>`` (None:
        the simulator's default), ``fairlead_path``, ``window``."""
        if isinstance(self.line, LineModel):
            line = {"line": self.line.name or "model",
                    "line.digest": _digest(self.line)[:16]}
        else:
            line = {"line": self.line}
        return {**line,
                **{f"motion.{k}": v for k, v in self.motion.parameters().items()},
                "duration": self.duration, "output_dt": self.output_dt,
                **{f"solver.{f.name}": getattr(self.solver, f.name)
                   for f in fields(self.solver)},
                "fairlead_path": self.fairlead_path, "window": self.statistics_window}

    @property
    def case_id(self) -> str:
        """A stable 12-character id: a hash of :meth:`parameters` (a line given by name or
        path is identified by that name, not by the file's contents)."""
        return _digest(self.parameters())[:12]

    def model(self) -> LineModel:
        """The line model (loaded from its name or file)."""
        if isinstance(self.line, LineModel):
            return self.line
        from .io.config import load_config

        return load_config(self.line)


@dataclass(frozen=True, eq=False)
class CaseResult:
    """What :func:`run_case` returns.

    Attributes
    ----------
    case : LoadCase
    series : TimeSeries  every output step, the start (t = 0) first.
    statistics : dict or None  [SI]  :meth:`TimeSeries.last_period_stats` over
        ``case.statistics_window``, and over the same window the embedded length
        (``embedded_length`` max/min/mean [m]) and, when a section has a
        ``breaking_load``, the utilisation (``utilisation`` max: the largest section
        tension over its breaking load); None when the run failed.
    solver : SolverStats  steps, force evaluations, factorisations, retried steps.
    """

    case: LoadCase
    series: TimeSeries
    statistics: dict | None
    solver: SolverStats

    @property
    def failure(self) -> ConvergenceError | ConfigError | None:
        return self.series.failure

    @property
    def ok(self) -> bool:
        return self.series.failure is None

    def summary(self) -> dict:
        """JSON-ready statistics, the real-time factor and the solver's work (SI)."""
        return {**(self.statistics or {}), "real_time_factor": self.series.real_time_factor,
                "solver": asdict(self.solver)}

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return (self.case == other.case and self.series == other.series
                and equal_values(self.statistics, other.statistics)
                and self.solver == other.solver)

    __hash__ = None


def _advance_to(sim, case: LoadCase, path) -> Callable[[float], LineResult]:
    """The simulator call for one output step under ``case.fairlead_path``."""
    if case.fairlead_path == "exact":
        return lambda t: sim.advance_path(t, path)
    if case.fairlead_path == "hermite":
        return lambda t: sim.advance(t, *path(t)[:2])
    return lambda t: sim.advance(t, path(t)[0])


def run_case(case: LoadCase, *, progress: Callable[[int], None] | None = None) -> CaseResult:
    """Run one load case (see the module docstring).

    Parameters
    ----------
    case : LoadCase
    progress : callable, optional  called with 1 after every output step.

    Raises
    ------
    ConfigError  when the line cannot be loaded or the motion starts out of reach.
    ConvergenceError  when the statics at the start fail.
    """
    from .dynamics import LineSimulator

    model = case.model()
    sim = LineSimulator(model, **case.solver.keywords())
    path = case.motion.path(model.fairlead)
    start = sim.initialise(path(0.0)[0])
    advance = _advance_to(sim, case, path)
    rating = _LineRating(model, sim.mesh)
    rows, failure, failure_time = [result_row(start)], None, None
    rating.record(start)
    t0 = _clock.perf_counter()
    for k in range(1, case.steps + 1):
        t = start.time + k * case.output_dt
        try:
            res = advance(t)
            rows.append(result_row(res))
            rating.record(res)
            if progress is not None:          # may stop the run too (the CLI's Ctrl-C)
                progress(1)
        except (ConvergenceError, ConfigError) as exc:
            failure, failure_time = exc, t
            break
    series = TimeSeries(rows, wall_time=_clock.perf_counter() - t0, failure=failure,
                        failure_time=failure_time)
    statistics = None
    if failure is None:
        statistics = {**series.last_period_stats(case.statistics_window),
                      **rating.statistics(series.column("time"), case.statistics_window)}
    return CaseResult(case, series, statistics, sim.stats)


class _LineRating:
    """Per output step: the embedded length and the utilisation (the largest segment
    tension of a section over its ``breaking_load``, the largest over the sections that
    have one), for the statistics of :func:`run_case`."""

    def __init__(self, model: LineModel, mesh):
        section = np.asarray(mesh.section)
        self._rated = [(section == k, s.breaking_load) for k, s in enumerate(model.sections)
                       if s.breaking_load is not None]
        self.embedded: list[float] = []
        self.utilisation: list[float] = []

    def record(self, res: LineResult) -> None:
        self.embedded.append(float(res.embedded_length))
        if self._rated:
            tension = np.asarray(res.segment_tension)
            self.utilisation.append(max(float(tension[mask].max()) / rated
                                        for mask, rated in self._rated))

    def statistics(self, time: np.ndarray, window: float) -> dict:
        """``embedded_length`` max/min/mean [m] and, when a section has a breaking load,
        ``utilisation`` max [-], over the samples of the last ``window`` [s]."""
        last = last_window(time, window)
        embedded = np.asarray(self.embedded)[last]
        stats = {"embedded_length": {"max": float(embedded.max()), "min": float(embedded.min()),
                                     "mean": float(embedded.mean())}}
        if self._rated:
            stats["utilisation"] = {"max": float(np.asarray(self.utilisation)[last].max())}
        return stats


def stats_table(stats: dict) -> str:
    """The text table of ``moorline simulate``'s statistics.

    Parameters
    ----------
    stats : dict  :meth:`CaseResult.summary`: :meth:`TimeSeries.last_period_stats` [SI],
        ``real_time_factor`` and, optionally, ``solver``: the
        :class:`~moorline.dynamics.SolverStats` as a dict.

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
