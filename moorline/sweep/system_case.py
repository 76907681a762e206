"""A mooring-system load case of a sweep: a :class:`~moorline.system.MooringSystem` under a
prescribed 6-DOF vessel motion, as values that pickle, and its table row.

- :class:`PoseHarmonic`: one DOF's smooth-ramped sine about the neutral pose (the motion of
  ``moorline system simulate --dof``), a translation or a rotation axis turned by a
  ``heading`` in the x-y plane.
- :class:`PoseTable`: a recorded pose time series (the CSV of ``moorline system simulate
  --motion``: ``time,x,y,z,roll,pitch,yaw``, SI), its values inside the case.
- :class:`SystemCase`: system, motion, duration, output step, solver options, statistics
  window; ``case_id`` a hash of :meth:`SystemCase.parameters`.
- :func:`system_row`: runs a case on a worker (:class:`~moorline.system.simulator.
  SystemSimulator` along the pose path, :func:`~moorline.system.series.run_motion`) and
  returns its row; a failure is a row.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..motions import Surge, array_digest
from ..runs import LoadCase, SolverOptions, _digest, _LineRating
from ..system.model import MooringSystem
from ..system.motions import MOTION_DOFS, harmonic_along
from ..system.statics import DOFS
from ..window import last_window
from .line_case import failed_row, outcome, work

#: The DOFs of a :class:`PoseHarmonic` and the pose component each moves.
#: motion name -> index of the pose component it moves.
POSE_DOFS = {name: DOFS.index(component) for name, component in MOTION_DOFS.items()}
#: DOFs a heading turns (in the x-y plane: a translation, or the axis of a rotation).
_TURNED = {"surge": (0, 1, 0.0), "sway": (0, 1, 90.0), "roll": (3, 4, 0.0),
           "pitch": (3, 4, 90.0)}
#: Per-line statistics columns of a system case, after ``line[i].``.
LINE_STATS = ("fairlead_tension_max", "fairlead_tension_min", "anchor_tension_max",
              "anchor_tension_min", "tdp_distance_max", "tdp_distance_min",
              "embedded_length_max", "embedded_length_min", "utilisation_max")
#: Whole-system statistics columns: the vessel load's extremes, then the tension extremes
#: over every line and the largest utilisation.
SYSTEM_STATS = (*(f"{load}_{axis}_{stat}" for load in ("force", "moment") for axis in "xyz"
                  for stat in ("max", "min")),
                "fairlead_tension_max", "fairlead_tension_min", "anchor_tension_max",
                "anchor_tension_min", "utilisation_max")


def system_columns(n_lines: int) -> tuple[str, ...]:
    """The statistics columns of a system case of ``n_lines`` lines, in table order."""
    return (*SYSTEM_STATS, *(f"line[{i + 1}].{name}" for i in range(n_lines)
                             for name in LINE_STATS))


def _finite(name: str, value: Any, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value) or (positive and value <= 0):
        raise ConfigError(name, value, "must be a " + ("positive " if positive else "finite ")
                                       + "number")
    return float(value)


@dataclass(frozen=True)
class PoseHarmonic:
    """``pose(t) = neutral + r(t) a sin(2 pi t / T) e``: the smooth ramp ``r`` of
    :class:`moorline.motions.Surge` on one DOF, as ``moorline system simulate --dof``.

    Attributes
    ----------
    dof : str  one of :data:`POSE_DOFS`.
    amplitude : float  [m] or [rad]  a.
    period : float  [s]  T.
    heading : float  [deg]  turns a surge or sway in the x-y plane (surge at 90 is a sway),
        or the axis of a roll or pitch (small angles: roll at 90 is a pitch); none for
        heave and yaw.
    ramp_periods : float  periods of the ramp (0: none).
    """

    dof: str
    amplitude: float
    period: float
    heading: float = 0.0
    ramp_periods: float = 1.0

    kind = "harmonic"

    def __post_init__(self):
        if self.dof not in POSE_DOFS:
            raise ConfigError("dof", self.dof, f"must be one of {', '.join(POSE_DOFS)}")
        heading = _finite("heading", self.heading)
        if heading != 0.0 and self.dof not in _TURNED:
            raise ConfigError("heading", self.heading, f"a {self.dof} has no heading")
        object.__setattr__(self, "heading", heading)
        surge = Surge(self.amplitude, self.period, self.ramp_periods)   # checks the numbers
        for name in ("amplitude", "period", "ramp_periods"):
            object.__setattr__(self, name, getattr(surge, name))

    def direction(self) -> np.ndarray:
        """e (6,): the unit pose change of the DOF, turned by the heading."""
        e = np.zeros(6)
        if self.heading == 0.0 or self.dof not in _TURNED:
            e[POSE_DOFS[self.dof]] = 1.0         # exactly the axis, as the CLI's --dof
        else:
            first, second, offset = _TURNED[self.dof]
            angle = math.radians(self.heading + offset)
            e[first], e[second] = math.cos(angle), math.sin(angle)
        return e

    def path(self, neutral):
        """``path(t) -> (pose, rate, acceleration)``, each (6,) SI, about ``neutral``."""
        return harmonic_along(self.direction(), self.amplitude, self.period,
                              self.ramp_periods, neutral=neutral)

    def parameters(self) -> dict:
        return {"kind": self.kind, **{f.name: getattr(self, f.name) for f in fields(self)}}


@dataclass(frozen=True, eq=False)
class PoseTable:
    """A recorded pose time series, interpolated by
    :func:`moorline.system.motions.pose_spline` as ``moorline system simulate --motion``
    does (rate and acceleration the spline's derivatives).

    Attributes
    ----------
    times : ndarray (n,)  [s]  from 0, increasing.
    poses : ndarray (n, 6)  [m, rad]  the pose of the reference point (absolute).
    source : str  where it was read from (a label).
    """

    times: np.ndarray
    poses: np.ndarray
    source: str = ""

    kind = "table"

    def __post_init__(self):
        times = np.array(self.times, dtype=float)
        poses = np.array(self.poses, dtype=float)
        if times.ndim != 1 or len(times) < 2 or poses.shape != (len(times), 6) \
                or not (np.all(np.isfinite(times)) and np.all(np.isfinite(poses))):
            raise ConfigError("motion", self.source or "table", "needs at least two rows of "
                                                               "time and 6 finite pose values")
        if times[0] != 0.0 or np.any(np.diff(times) <= 0):
            raise ConfigError("motion", self.source or "table", "times must start at 0 s and "
                                                               "increase strictly")
        for name, value in (("times", times), ("poses", poses)):
            value.flags.writeable = False
            object.__setattr__(self, name, value)

    @classmethod
    def from_csv(cls, path: str | Path, source: str | None = None) -> "PoseTable":
        """Read a CSV of ``moorline system simulate --motion`` (checked by
        :func:`~moorline.system.motions.read_pose_csv`: its errors name the file)."""
        from ..system.motions import read_pose_csv

        times, poses = read_pose_csv(path)
        return cls(times, poses, source=str(path) if source is None else source)

    @property
    def end(self) -> float:
        return float(self.times[-1])

    def path(self, neutral=None):
        """``path(t) -> (pose, rate, acceleration)`` (the table is absolute: ``neutral``
        is not used)."""
        from ..system.motions import pose_spline

        return pose_spline(self.times, self.poses)

    def digest(self) -> str:
        return array_digest(self.times, self.poses)

    def parameters(self) -> dict:
        return {"kind": self.kind, "source": self.source, "samples": len(self.times),
                "end": self.end, "digest": self.digest()}

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return (np.array_equal(self.times, other.times)
                and np.array_equal(self.poses, other.poses) and self.source == other.source)

    def __hash__(self) -> int:
        return hash((self.digest(), self.source))


@dataclass(frozen=True, eq=False)
class SystemCase:
    """One prescribed-motion run of a mooring system.

    Attributes
    ----------
    system : MooringSystem  (carried whole: a worker needs no configuration file).
    motion : PoseHarmonic or PoseTable
    duration : float  [s]
    output_dt : float  [s]  recording step.
    solver : SolverOptions  for every line's simulator.
    window : float or None  [s]  span of the statistics at the end of the run; default the
        motion's period (the whole run for a table).
    name : str  a label (not part of the parameters or the id).
    """

    system: MooringSystem
    motion: PoseHarmonic | PoseTable
    duration: float
    output_dt: float = 0.1
    solver: SolverOptions = field(default_factory=SolverOptions)
    window: float | None = None
    name: str = ""

    def __post_init__(self):
        if not isinstance(self.system, MooringSystem):
            raise ConfigError("system", self.system, "must be a MooringSystem")
        if not isinstance(self.motion, (PoseHarmonic, PoseTable)):
            raise ConfigError("motion", self.motion, "must be a PoseHarmonic or PoseTable")
        if not isinstance(self.solver, SolverOptions):
            raise ConfigError("solver", self.solver, "must be a SolverOptions")
        for name in ("duration", "output_dt") + (("window",) if self.window is not None else ()):
            object.__setattr__(self, name, _finite(name, getattr(self, name), positive=True))
        if self.output_dt > self.duration:
            raise ConfigError("output_dt", self.output_dt,
                              f"must not exceed the duration ({self.duration:g} s)")
        if isinstance(self.motion, PoseTable) and self.duration > self.motion.end + 1e-9:
            raise ConfigError("duration", self.duration, f"must not exceed the motion table's "
                                                         f"end ({self.motion.end:g} s)")

    #: [s] the span of the row's statistics: the line case's rule (``window``, else the
    #: motion's period, else the whole run).
    statistics_window = LoadCase.statistics_window

    def parameters(self) -> dict:
        """Every parameter as one flat dict: ``system`` (its name) and ``system.digest`` (a
        hash of its value), ``motion.<field>``, ``duration``, ``output_dt``,
        ``solver.<option>``, ``window``."""
        return {"system": self.system.name or "system",
                "system.digest": _digest(self.system)[:16],
                **{f"motion.{k}": v for k, v in self.motion.parameters().items()},
                "duration": self.duration, "output_dt": self.output_dt,
                **{f"solver.{f.name}": getattr(self.solver, f.name)
                   for f in fields(self.solver)},
                "window": self.statistics_window}

    @property
    def case_id(self) -> str:
        """A stable 12-character id: a hash of :meth:`parameters`."""
        return _digest(self.parameters())[:12]

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return self.parameters() == other.parameters()

    def __hash__(self) -> int:
        return hash(self.case_id)


class _SystemRating:
    """Per output step and line: the embedded length and utilisation
    (:class:`moorline.runs._LineRating`) and the TDP's horizontal distance from the
    padeye [m]."""

    def __init__(self, system: MooringSystem, meshes):
        self.ratings = [_LineRating(line, mesh) for line, mesh in zip(system.lines, meshes)]
        self.anchors = [(float(line.anchor[0]), float(line.anchor[1]))
                        for line in system.lines]
        self.tdp: list[list[float]] = [[] for _ in system.lines]

    def record(self, result) -> None:
        for rating, (ax, ay), tdp, line in zip(self.ratings, self.anchors, self.tdp,
                                               result.lines):
            rating.record(line.result)
            point = line.tdp
            tdp.append(math.hypot(float(point[0]) - ax, float(point[1]) - ay))

    def statistics(self, series, window: float) -> dict:
        """The row's statistics columns (:func:`system_columns`) over the last ``window``."""
        time_ = series.column("time")
        last = last_window(time_, window)
        stats = series.stats(window)
        row: dict[str, Any] = {}
        for load in ("force", "moment"):
            for axis, summary in zip("xyz", stats[load]):
                row[f"{load}_{axis}_max"], row[f"{load}_{axis}_min"] = (summary["max"],
                                                                        summary["min"])
        lines = {}
        for i, (rating, tdp) in enumerate(zip(self.ratings, self.tdp)):
            own = rating.statistics(time_, window)
            distance = np.asarray(tdp)[last]
            fair, anchor = (stats["lines"][f"line[{i + 1}].{n}_tension"]
                            for n in ("fairlead", "anchor"))
            lines[i] = {"fairlead_tension_max": fair["max"], "fairlead_tension_min": fair["min"],
                        "anchor_tension_max": anchor["max"], "anchor_tension_min": anchor["min"],
                        "tdp_distance_max": float(distance.max()),
                        "tdp_distance_min": float(distance.min()),
                        "embedded_length_max": own["embedded_length"]["max"],
                        "embedded_length_min": own["embedded_length"]["min"],
                        "utilisation_max": own.get("utilisation", {}).get("max")}
        for name, pick in (("fairlead_tension_max", max), ("fairlead_tension_min", min),
                           ("anchor_tension_max", max), ("anchor_tension_min", min)):
            row[name] = pick(line[name] for line in lines.values())
        rated = [line["utilisation_max"] for line in lines.values()
                 if line["utilisation_max"] is not None]
        row["utilisation_max"] = max(rated) if rated else None
        for i, line in lines.items():
            row.update({f"line[{i + 1}].{name}": line[name] for name in LINE_STATS})
        return row


def system_row(case: SystemCase) -> dict:
    """Run one system case: its row (never raises for the case's failure)."""
    from ..system.series import run_motion
    from ..system.simulator import SystemSimulator

    t0 = time.perf_counter()
    try:
        sim = SystemSimulator(case.system, **case.solver.keywords())
        path = case.motion.path(case.system.neutral_pose)
        sim.initialise(path(0.0)[0])
        rating = _SystemRating(case.system, sim.meshes)
        series = run_motion(sim, path, case.duration, case.output_dt, on_result=rating.record)
    except Exception as exc:            # noqa: BLE001 - a failed case is a row, not a crash
        return failed_row(case.case_id, exc, t0)
    row: dict[str, Any] = {"case_id": case.case_id,
                           **outcome(series.failure, series.failure_time)}
    if series.failure is None:
        row.update(rating.statistics(series, case.statistics_window))
    row.update(work(sim.stats))
    row["wall_time"] = series.wall_time
    row["case_time"] = time.perf_counter() - t0
    return row
