"""Former home of the surge and the time-series record, now in :mod:`moorline.motions` and
:mod:`moorline.runs` (run a prescribed motion with :func:`moorline.runs.run_case`).

Kept only as names for the FMU code (``fmu_src/``) until it moves to :mod:`moorline.runs`;
nothing is implemented here.
"""
from .motions import Surge
from .runs import COLUMNS, TimeSeries, result_row, stats_table

__all__ = ["COLUMNS", "Surge", "TimeSeries", "result_row", "stats_table"]
