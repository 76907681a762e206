"""The table row of a line case (:class:`~moorline.runs.LoadCase`): its statistics over the
window, the solver's work and the times."""
from __future__ import annotations

import time
from dataclasses import asdict
from typing import Any

from ..runs import LoadCase, run_case

#: Statistics columns of a line case, in order: (column, statistic channel, statistic).
STAT_COLUMNS = tuple((f"{channel}_{stat}", channel, stat)
                     for channel, stats in (("fairlead_tension", ("max", "min", "mean")),
                                            ("anchor_tension", ("max", "min", "mean")),
                                            ("tdp_x", ("max", "min")),
                                            ("embedded_length", ("max", "min", "mean")),
                                            ("utilisation", ("max",)))
                     for stat in stats)
#: Solver-work columns (of every kind of case).
WORK_COLUMNS = ("steps", "evaluations", "factorisations", "retried_steps")


def failed_row(case_id: str, exc: BaseException, started: float) -> dict:
    """The row of a case that raised before its time loop (invalid, no statics)."""
    return {"case_id": case_id, "status": "failed", "error": type(exc).__name__,
            "message": " ".join(str(exc).split()), "wall_time": None,
            "case_time": time.perf_counter() - started}


def outcome(failure, failure_time) -> dict:
    """``status``, ``error`` and ``message`` of a run that went (or stopped) part way."""
    if failure is None:
        return {"status": "ok", "error": "", "message": ""}
    return {"status": "failed", "error": type(failure).__name__,
            "message": f"at t = {failure_time:.6g} s: " + " ".join(str(failure).split())}


def work(stats) -> dict:
    """The :data:`WORK_COLUMNS` of a :class:`~moorline.dynamics.SolverStats`."""
    return {k: v for k, v in asdict(stats).items() if k in WORK_COLUMNS}


def line_row(case: LoadCase) -> dict:
    """Run one line case: its row (never raises for the case's failure)."""
    row: dict[str, Any] = {"case_id": case.case_id}
    t0 = time.perf_counter()
    try:
        result = run_case(case)
    except Exception as exc:            # noqa: BLE001 - a failed case is a row, not a crash
        return failed_row(case.case_id, exc, t0)
    stats = result.statistics or {}
    row.update(outcome(result.failure, result.series.failure_time))
    for column, channel, stat in STAT_COLUMNS:
        row[column] = stats.get(channel, {}).get(stat)
    row.update(work(result.solver))
    row["wall_time"] = result.series.wall_time
    row["case_time"] = time.perf_counter() - t0
    return row
