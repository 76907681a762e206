"""Load-case sweeps: many load cases of a line or of a mooring system on worker processes,
resumable, one tidy table.

A sweep spec (TOML) gives a base case and the parameters to vary::

    table = "cases.csv"           # optional, before the tables: explicit cases, a header
                                  # of varied names, one case a row (times the grid below)
    [base]
    line = "xiong2016-A"          # a bundled case or a config file (relative to the spec)
    duration = 40.0               # [s]
    output_dt = 0.05              # [s], optional
    solver = {dt_max = 0.1}       # optional, SolverOptions
    motion = {kind = "surge", amplitude = 6.0, period = 10.0}   # or kind = "harmonic"

    [vary]                        # the grid: every combination of these
    "motion.amplitude" = [2.0, 4.0, 6.0]
    "motion.period" = {from = 8.0, to = 12.0, count = 3}
    "soil.su_gradient" = [1000.0, 1450.0]      # any model field by its dotted path
    "sections[1].length" = [216.0, 218.0]

A line's motion is ``kind = "surge"`` (``amplitude`` [m], ``period`` [s], ``dof`` =
"surge", "sway" or "heave", ``heading`` [deg] turning it in the x-y plane), ``kind =
"harmonic"`` (per-axis ``amplitude`` and ``phase``) or ``kind = "table"`` (``file``: a CSV
time, x, y, z of :class:`~moorline.motions.MotionTable`, ``interpolation``, ``relative``);
a folder of motion files is varied as ``"motion.file" = {folder = "motions", pattern =
"*.csv"}``. A varied name of a line case is ``motion.<field>``, ``duration``,
``output_dt``, ``window``, ``solver.<option>``, or a field of the line model:
``environment.<field>``, ``soil.<field>``, ``seabed.<field>``, ``mesh.<field>``,
``sections[i].<field>``.

A mooring system as the base case (:mod:`moorline.sweep.system_spec`)::

    [base]
    system = "oc4-semi"           # a bundled system, a system TOML or a MoorDyn deck with
    duration = 30.0               # a Coupled body (relative to the spec)
    motion = {dof = "surge", amplitude = 4.0, period = 12.0, heading = 0.0}
                                  # dof: surge, sway, heave, roll, pitch, yaw (amplitude
                                  # in m or rad, heading in deg); or {kind = "table",
                                  # file = "poses.csv"}: time,x,y,z,roll,pitch,yaw (SI)
    [vary]
    "motion.heading" = [0.0, 30.0, 60.0]
    "pattern.anchor_radius" = [820.0, 837.6]        # the system TOML's [pattern]
    "line.sections[0].diameter" = [0.07, 0.0766]    # every line
    "lines[2].sections[0].length" = [830.0, 835.35] # one line (from 0)

Every case is built, and so validated, before anything runs: an error names the field and
the value (:class:`~moorline.errors.ConfigError`).

:func:`run` sends each case to an executor (a ``concurrent.futures.Executor``: a Dask
client's ``get_executor()``, by default a local Dask cluster with one single-threaded worker
process per core; every worker of a client is warmed first, :func:`warm_worker`) and writes
each finished case atomically to ``DIR/cases/<case_id>.json``; with ``resume`` the cases
found there are not run again. A case that fails (no static solution, a convergence
failure, a pose out of reach) is a row with its error type and message; the sweep goes on.
At the end ``DIR/results.csv`` (and ``results.parquet`` when pyarrow is installed) holds one
row per case: its id, the varied parameters, the status, the statistics of the last window,
the solver's work, the wall time of the time loop [s] and the worker's time for the whole
case, statics and model included (``case_time`` [s]). The statistics of a line case
(:data:`STAT_COLUMNS`): max/min/mean fairlead and anchor tension [N], TDP x range [m],
max/min/mean embedded length [m], the largest utilisation (section tension over its
``breaking_load``, empty when no section has one). Of a system case
(:func:`~moorline.sweep.system_case.system_columns`): max/min of the force and moment on
the vessel per global axis [N, N m, about the reference point], max/min fairlead and anchor
tension over all lines and the largest utilisation, then per line ``line[i].`` (from 1)
max/min fairlead and anchor tension, max/min horizontal distance of the TDP from the padeye
[m], max/min embedded length [m] and the largest utilisation.

Needs the optional ``dask[distributed]`` (``pip install moorline[sweep]``) unless an
executor is given.
"""
from .command import SOME_FAILED, main
from .line_case import STAT_COLUMNS, WORK_COLUMNS
from .runner import SweepCase, run, run_one, warm_worker, write_table
from .spec import cases_from_spec, load_spec
from .system_case import PoseHarmonic, PoseTable, SystemCase, system_columns

__all__ = ["PoseHarmonic", "PoseTable", "SOME_FAILED", "STAT_COLUMNS", "SweepCase",
           "SystemCase", "WORK_COLUMNS", "cases_from_spec", "load_spec", "main", "run",
           "run_one", "system_columns", "warm_worker", "write_table"]
