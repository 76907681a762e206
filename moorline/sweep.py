"""Load-case sweeps: many :class:`~moorline.runs.LoadCase` on worker processes, resumable,
one tidy table.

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

A motion is ``kind = "surge"`` (``amplitude`` [m], ``period`` [s], ``dof`` = "surge",
"sway" or "heave", ``heading`` [deg] turning it in the x-y plane), ``kind = "harmonic"``
(per-axis ``amplitude`` and ``phase``) or ``kind = "table"`` (``file``: a CSV time, x, y, z
of :class:`~moorline.motions.MotionTable`, ``interpolation``, ``relative``); a folder of
motion files is varied as ``"motion.file" = {folder = "motions", pattern = "*.csv"}``.

A varied name is ``motion.<field>``, ``duration``, ``output_dt``, ``solver.<option>``,
or a field of the line model: ``environment.<field>``, ``soil.<field>``,
``seabed.<field>``, ``mesh.<field>``, ``sections[i].<field>``. Every case is built, and so validated, before anything runs: an
error names the field and the value.

:func:`run` sends each case to an executor (a ``concurrent.futures.Executor``: a Dask
client's ``get_executor()``, by default a local Dask cluster with one single-threaded worker
process per core) and writes each finished case atomically to ``DIR/cases/<case_id>.json``;
with ``resume`` the cases found there are not run again. A case that fails (no static
solution, a convergence failure) is a row with its error type and message; the sweep goes on.
At the end ``DIR/results.csv`` (and ``results.parquet`` when pyarrow is installed) holds one
row per case: its id, the varied parameters, the status, the statistics of the last window
(max/min/mean fairlead and anchor tension [N], TDP x range [m], max/min/mean embedded
length [m], the largest utilisation: section tension over its ``breaking_load``, empty
when no section has one), the solver's work, the wall time of the time loop [s] and the
worker's time for the whole case, statics and model included (``case_time`` [s]).

Needs the optional ``dask[distributed]`` (``pip install moorline[sweep]``) unless an
executor is given.
"""
from __future__ import annotations

import csv
import itertools
import json
import math
import os
import re
import sys
import time
from concurrent.futures import Executor, ThreadPoolExecutor, as_completed
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Any, Callable, Iterable

from .console import progress_bar
from .errors import ConfigError
from .model import LineModel
from .motions import Harmonic, MotionTable, Surge
from .runs import LoadCase, SolverOptions, run_case

#: Statistics columns of the table, in order: (column, statistic channel, statistic).
STAT_COLUMNS = tuple((f"{channel}_{stat}", channel, stat)
                     for channel, stats in (("fairlead_tension", ("max", "min", "mean")),
                                            ("anchor_tension", ("max", "min", "mean")),
                                            ("tdp_x", ("max", "min")),
                                            ("embedded_length", ("max", "min", "mean")),
                                            ("utilisation", ("max",)))
                     for stat in stats)
#: Solver-work columns.
WORK_COLUMNS = ("steps", "evaluations", "factorisations", "retried_steps")
#: Exit status of ``moorline sweep`` when some cases failed.
SOME_FAILED = 3

_MOTIONS = {"surge": Surge, "harmonic": Harmonic}
#: Directions of a surge-kind motion's ``dof`` (before its ``heading``).
_DOFS = {"surge": (1.0, 0.0, 0.0), "sway": (0.0, 1.0, 0.0), "heave": (0.0, 0.0, 1.0)}
_BASE_KEYS = ("line", "duration", "output_dt", "solver", "motion", "fairlead_path", "window")
_SPEC_KEYS = ("base", "vary", "table")
_MODEL_PARTS = ("environment", "soil", "seabed", "mesh")
_SECTION = re.compile(r"sections\[(\d+)\]\.(\w+)$")


@dataclass(frozen=True)
class SweepCase:
    """One case of a sweep: the load case and the values of the varied parameters."""

    case: LoadCase
    varied: tuple[tuple[str, Any], ...]

    @property
    def case_id(self) -> str:
        return self.case.case_id


# ------------------------------------------------------------------------------- the spec
def _motion_files(name: str, value: dict, folder: Path) -> list:
    """The motion files of ``{folder = "DIR", pattern = "*.csv"}`` (relative to the spec)."""
    if name != "motion.file":
        raise ConfigError(f"vary.{name}", value, "a folder of files varies motion.file only")
    unknown = set(value) - {"folder", "pattern"}
    if unknown:
        raise ConfigError(f"vary.{name}.{sorted(unknown)[0]}", value[sorted(unknown)[0]],
                          "unknown key; a folder is {folder = \"DIR\", pattern = \"*.csv\"}")
    where, pattern = value["folder"], value.get("pattern", "*.csv")
    if not isinstance(where, str) or not isinstance(pattern, str):
        raise ConfigError(f"vary.{name}.folder", where, "folder and pattern must be strings")
    if not (folder / where).is_dir():
        raise ConfigError(f"vary.{name}.folder", where, "must be a folder (relative to the "
                                                        "spec)")
    found = sorted(p.relative_to(folder).as_posix() for p in (folder / where).glob(pattern)
                   if p.is_file())
    if not found:
        raise ConfigError(f"vary.{name}.pattern", pattern, f"matches no file in {where}")
    return found


def _values(name: str, value, folder: Path = Path(".")) -> list:
    """A list of values, a range ``{from, to, count}`` (inclusive, evenly spaced), or for
    ``motion.file`` a folder ``{folder, pattern}`` (its matching files, sorted)."""
    if isinstance(value, dict) and "folder" in value:
        return _motion_files(name, value, folder)
    if isinstance(value, dict):
        if set(value) != {"from", "to", "count"}:
            raise ConfigError(f"vary.{name}", value, "a range is {from = A, to = B, count = N}")
        count = value["count"]
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise ConfigError(f"vary.{name}.count", count, "must be a whole number >= 1")
        lo, hi = value["from"], value["to"]
        for v in (lo, hi):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ConfigError(f"vary.{name}", value, "from and to must be finite numbers")
        return [lo + (hi - lo) * k / (count - 1) if count > 1 else lo for k in range(count)]
    if not isinstance(value, list) or not value:
        raise ConfigError(f"vary.{name}", value, "must be a non-empty list or a range "
                                                 "{from, to, count}")
    return value


def _with_model_field(model: LineModel, name: str, value) -> LineModel:
    """``model`` with the field at dotted path ``name`` set to ``value``."""
    match = _SECTION.match(name)
    if match:
        index, key = int(match.group(1)), match.group(2)
        if index >= len(model.sections):
            raise ConfigError(name, value, f"the line has {len(model.sections)} sections")
        section = model.sections[index]
        if key not in {f.name for f in fields(section)}:
            raise ConfigError(name, value, "unknown section field")
        try:
            changed = replace(section, **{key: value})
        except ConfigError as exc:
            raise exc.within(f"sections[{index}]") from None
        return replace(model, sections=[*model.sections[:index], changed,
                                        *model.sections[index + 1:]])
    part, _, key = name.partition(".")
    if part not in _MODEL_PARTS or not key:
        raise ConfigError(name, value, "unknown field; vary motion.<field>, duration, "
                                       "output_dt, solver.<option>, environment.<field>, "
                                       "soil.<field>, seabed.<field>, mesh.<field> or "
                                       "sections[i].<field>")
    current = getattr(model, part)
    if current is None:
        raise ConfigError(name, value, f"the line has no [{part}]")
    if key not in {f.name for f in fields(current)}:
        raise ConfigError(name, value, f"unknown {part} field")
    return replace(model, **{part: replace(current, **{key: value})})


def _motion_table(options: dict, folder: Path, where: str) -> MotionTable:
    """``kind = "table"``: a motion file (``file``, relative to the spec), with
    ``interpolation`` and ``relative`` as :meth:`MotionTable.from_csv`."""
    allowed = ("file", "interpolation", "relative")
    for key in options:
        if key not in allowed:
            raise ConfigError(f"{where}.{key}", options[key],
                              f"unknown table field; allowed: {', '.join(allowed)}")
    file = options.get("file")
    if not isinstance(file, str):
        raise ConfigError(f"{where}.file", file, "required: a CSV file time, x, y, z")
    if not (folder / file).is_file():
        raise ConfigError(f"{where}.file", file, "must be a file (relative to the spec)")
    return MotionTable.from_csv(folder / file,       # its errors name motion.<field>
                                interpolation=options.get("interpolation", "linear"),
                                relative=options.get("relative", False))


def _motion(table: dict, where: str = "base.motion", folder: Path = Path(".")):
    if not isinstance(table, dict):
        raise ConfigError(where, table, "must be a table with kind = \"surge\", "
                                        "\"harmonic\" or \"table\"")
    options = dict(table)
    kind = options.pop("kind", "surge")
    if kind == "table":
        return _motion_table(options, folder, where)
    heading = options.pop("heading", None)
    dof = options.pop("dof", None)
    if kind not in _MOTIONS:
        raise ConfigError(f"{where}.kind", kind,
                          f"must be one of {', '.join(_MOTIONS)}, table")
    if dof is not None:
        if kind != "surge":
            raise ConfigError(f"{where}.dof", dof, "only a surge-kind motion has a dof "
                                                   "(a harmonic sets each axis' amplitude)")
        if dof not in _DOFS:
            raise ConfigError(f"{where}.dof", dof, f"must be one of {', '.join(_DOFS)}")
        options["direction"] = _DOFS[dof]
    cls = _MOTIONS[kind]
    known = {f.name for f in fields(cls)}
    for key in options:
        if key not in known:
            raise ConfigError(f"{where}.{key}", options[key],
                              f"unknown {kind} field; allowed: {', '.join(sorted(known))}"
                              + (", heading, dof" if kind == "surge" else ""))
    if heading is not None:
        if kind != "surge":
            raise ConfigError(f"{where}.heading", heading, "only a surge has a heading")
        if isinstance(heading, bool) or not isinstance(heading, (int, float)):
            raise ConfigError(f"{where}.heading", heading, "must be a number of degrees")
        if dof == "heave":
            raise ConfigError(f"{where}.heading", heading, "a heave has no heading")
        x, y, _ = _DOFS[dof or "surge"]
        c, s = math.cos(math.radians(heading)), math.sin(math.radians(heading))
        options["direction"] = (c * x - s * y, s * x + c * y, 0.0)
    try:
        return cls(**options)
    except TypeError as exc:
        raise ConfigError(where, table, str(exc)) from None
    except ConfigError as exc:
        raise exc.within(where) from None


def _cell(text: str):
    """A value of a case table's cell: an integer, a number, true/false, or the text."""
    text = text.strip()
    if text.lower() in ("true", "false"):
        return text.lower() == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _table(name, folder: Path) -> list[tuple[str, tuple[tuple[str, Any], ...]]]:
    """The rows of an explicit case table (CSV: a header of varied names, one case a row),
    each as (where, ((name, value), ...))."""
    if not isinstance(name, str):
        raise ConfigError("table", name, "must be a CSV file of cases (relative to the spec)")
    path = folder / name
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            lines = [row for row in csv.reader(fh) if any(cell.strip() for cell in row)]
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError("table", name, f"a readable CSV file of cases ({exc})") from None
    if len(lines) < 2:
        raise ConfigError("table", name, "must have a header of varied names and one case "
                                         "a row")
    header = [cell.strip() for cell in lines[0]]
    if any(not h for h in header) or len(set(header)) != len(header):
        raise ConfigError(f"{name}:1", ",".join(lines[0]), "the header needs distinct, "
                                                           "non-empty names")
    rows = []
    for number, cells in enumerate(lines[1:], start=2):
        if len(cells) != len(header):
            raise ConfigError(f"{name}:{number}", ",".join(cells),
                              f"must have {len(header)} values ({', '.join(header)})")
        rows.append((f"{name}:{number}", tuple(zip(header, map(_cell, cells)))))
    return rows


def cases_from_spec(spec: dict, folder: Path = Path(".")) -> list[SweepCase]:
    """The cases of a parsed sweep spec (see the module docstring), each validated.

    Raises
    ------
    ConfigError  naming the field and value of the first invalid entry.
    """
    from .io.config import load_config

    for key in spec:
        if key not in _SPEC_KEYS:
            raise ConfigError(key, spec[key], "unknown key; a spec has [base], [vary] and "
                                              "table = \"cases.csv\"")
    base = spec.get("base")
    if not isinstance(base, dict):
        raise ConfigError("base", base, "required: a table with line, duration and motion")
    for key in base:
        if key not in _BASE_KEYS:
            raise ConfigError(f"base.{key}", base[key],
                              f"unknown key; allowed keys: {', '.join(_BASE_KEYS)}")
    for key in ("line", "duration", "motion"):
        if key not in base:
            raise ConfigError(f"base.{key}", None, "required")
    line = base["line"]
    if not isinstance(line, str):
        raise ConfigError("base.line", line, "must be a bundled case name or a file path")
    if (folder / line).is_file():
        line = str(folder / line)
    model = load_config(line)
    vary = spec.get("vary", {})
    if not isinstance(vary, dict):
        raise ConfigError("vary", vary, "must be a table of dotted names and value lists")
    grid = {name: _values(name, value, folder) for name, value in vary.items()}
    table = _table(spec["table"], folder) if "table" in spec else [("", ())]
    for name, _ in table[0][1]:
        if name in grid:
            raise ConfigError(f"vary.{name}", vary[name], f"also a column of {spec['table']}; "
                                                          "vary it in one place")
    solver = base.get("solver", {})
    if not isinstance(solver, dict):
        raise ConfigError("base.solver", solver, "must be a table of solver options")
    cases = []
    for where, row in table:
        for combination in itertools.product(*grid.values()):
            varied = row + tuple(zip(grid, combination))
            try:
                case = _case(model, base, solver, varied, folder)
            except ConfigError as exc:
                if not where:
                    raise
                raise ConfigError(exc.field, exc.value, f"{exc.allowed} (case {where})") \
                    from None
            cases.append(SweepCase(case, varied))
    return cases


def _case(model: LineModel, base: dict, solver: dict, varied: tuple, folder: Path) -> LoadCase:
    """The load case of ``base`` with the ``varied`` (name, value) pairs set."""
    case_model = model
    motion = dict(base["motion"]) if isinstance(base["motion"], dict) else base["motion"]
    options = dict(base)
    solver_options = dict(solver)
    for name, value in varied:
        if name.startswith("motion."):
            if not isinstance(motion, dict):
                raise ConfigError("base.motion", motion, "must be a table")
            motion[name[len("motion."):]] = value
        elif name.startswith("solver."):
            solver_options[name[len("solver."):]] = value
        elif name in ("duration", "output_dt", "window"):
            options[name] = value
        else:
            case_model = _with_model_field(case_model, name, value)
    try:
        solver_value = SolverOptions(**solver_options)
    except TypeError as exc:
        raise ConfigError("base.solver", solver_options, str(exc)) from None
    kwargs = {k: options[k] for k in ("output_dt", "fairlead_path", "window") if k in options}
    return LoadCase(line=case_model, motion=_motion(motion, folder=folder),
                    duration=options["duration"], solver=solver_value, **kwargs)


def load_spec(path: str | Path) -> list[SweepCase]:
    """The cases of the sweep spec file ``path`` (TOML)."""
    from .io.config import _parse

    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError("spec", str(path), f"a readable TOML file ({exc.strerror})") from None
    return cases_from_spec(_parse(text, str(path)), path.parent)


# ------------------------------------------------------------------------------- running
def run_one(case: LoadCase) -> dict:
    """Run one case on a worker: the row of the table (never raises for a case's failure)."""
    row: dict[str, Any] = {"case_id": case.case_id}
    t0 = time.perf_counter()
    try:
        result = run_case(case)
    except Exception as exc:            # noqa: BLE001 - a failed case is a row, not a crash
        return {**row, "status": "failed", "error": type(exc).__name__,
                "message": " ".join(str(exc).split()), "wall_time": None,
                "case_time": time.perf_counter() - t0}
    stats = result.statistics or {}
    row.update({"status": "ok" if result.ok else "failed",
                "error": "" if result.ok else type(result.failure).__name__,
                "message": "" if result.ok else
                f"at t = {result.series.failure_time:.6g} s: "
                + " ".join(str(result.failure).split())})
    for column, channel, stat in STAT_COLUMNS:
        row[column] = stats.get(channel, {}).get(stat)
    row.update({k: v for k, v in asdict(result.solver).items() if k in WORK_COLUMNS})
    row["wall_time"] = result.series.wall_time
    row["case_time"] = time.perf_counter() - t0
    return row


def _write_atomically(path: Path, data: dict) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data), encoding="utf-8")
    os.replace(tmp, path)


def _local_executor(workers: int | None):
    """A Dask LocalCluster with ``workers`` single-threaded worker processes and its
    executor; the caller closes the returned client and cluster."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ConfigError("workers", workers, "running a sweep needs dask[distributed]: "
                                              "pip install 'moorline[sweep]'") from None
    cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                           processes=True, dashboard_address=":0")   # any free port: no clash
    client = Client(cluster)
    return client, cluster


def run(cases: Iterable[SweepCase], out: str | Path, *, executor: Executor | None = None,
        client=None, workers: int | None = None, resume: bool = False,
        progress: Callable[[int, int, int], None] | None = None) -> list[dict]:
    """Run a sweep and write its table (see the module docstring).

    Parameters
    ----------
    cases : iterable of SweepCase  (:func:`load_spec`, :func:`cases_from_spec`).
    out : folder for ``cases/*.json``, ``results.csv`` (and ``results.parquet``).
    executor : a ``concurrent.futures.Executor`` to run the cases on; or
    client : a ``dask.distributed.Client`` (its ``get_executor()``); with neither, a local
        Dask cluster of ``workers`` processes (default: one per core) is started and closed.
    resume : skip the cases whose result is already in ``out/cases``.
    progress : called as ``progress(done, failed, remaining)`` after every case.

    Returns
    -------
    list of dict  the table's rows, in the order of ``cases``.
    """
    cases = list(cases)
    folder = Path(out) / "cases"
    folder.mkdir(parents=True, exist_ok=True)
    done = {}
    for case in cases:
        path = folder / f"{case.case_id}.json"
        if path.is_file():
            if resume:
                done[case.case_id] = json.loads(path.read_text(encoding="utf-8"))
            else:
                path.unlink()
    todo = [c for c in cases if c.case_id not in done]
    owned = None
    if todo and executor is None:
        if client is None:
            client, owned = _local_executor(workers)
        executor = client.get_executor()
    failed = sum(row["status"] != "ok" for row in done.values())
    try:
        futures = {executor.submit(run_one, c.case): c for c in todo}
        for future in as_completed(futures):
            case = futures[future]
            row = {**future.result(), "parameters": dict(case.varied)}
            _write_atomically(folder / f"{case.case_id}.json", row)
            done[case.case_id] = row
            failed += row["status"] != "ok"
            if progress is not None:
                progress(len(done), failed, len(cases) - len(done))
    finally:
        if owned is not None:
            client.close()
            owned.close()
    rows = [done[c.case_id] for c in cases]
    write_table(rows, cases, Path(out))
    return rows


def write_table(rows: list[dict], cases: list[SweepCase], out: Path) -> None:
    """``results.csv`` (and ``results.parquet`` with pyarrow): id, varied parameters,
    status, statistics, solver work, wall time."""
    names = [name for name, _ in cases[0].varied] if cases else []
    header = ["case_id", *names, "status", "error", "message",
              *(c for c, _, _ in STAT_COLUMNS), *WORK_COLUMNS, "wall_time", "case_time"]
    table = [{"case_id": row["case_id"], **{n: row["parameters"][n] for n in names},
              **{k: row.get(k) for k in header if k not in names and k != "case_id"}}
             for row in rows]
    with open(out / "results.csv", "w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=header)
        writer.writeheader()
        for row in table:
            writer.writerow({k: ("" if v is None else repr(v) if isinstance(v, float) else v)
                             for k, v in row.items()})
    try:
        import pyarrow
        import pyarrow.parquet
    except ImportError:
        return
    pyarrow.parquet.write_table(pyarrow.Table.from_pylist(table), out / "results.parquet")


class _Bar:
    """A tqdm bar (cases done / failed / remaining, ETA) on a terminal when tqdm is there."""

    def __init__(self, total: int, enabled: bool):
        self.bar = progress_bar(total, enabled, "case")

    def __call__(self, done: int, failed: int, remaining: int) -> None:
        if self.bar is not None:
            self.bar.set_postfix(failed=failed, remaining=remaining, refresh=False)
            self.bar.update(done - self.bar.n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def main(spec: str, out: str, *, workers: int | None = None, scheduler: str | None = None,
         resume: bool = False) -> int:
    """``moorline sweep SPEC --out DIR``: 0 when every case ran, :data:`SOME_FAILED` when
    some failed (their rows say why)."""
    import signal

    cases = load_spec(spec)
    # a terminated sweep closes its cluster (the finished cases are on disk: --resume)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(128 + signal.SIGTERM))
    client = None
    if scheduler is not None:
        try:
            from distributed import Client
        except ImportError:
            raise ConfigError("scheduler", scheduler, "needs dask[distributed]: "
                                                      "pip install 'moorline[sweep]'") from None
        client = Client(scheduler)
    if workers is not None and workers < 0:
        raise ConfigError("workers", workers, "must be >= 0 (0: in this process)")
    executor = ThreadPoolExecutor(max_workers=1) if workers == 0 else None
    bar = _Bar(len(cases), sys.stderr.isatty())
    try:
        rows = run(cases, out, executor=executor, client=client, workers=workers,
                   resume=resume, progress=bar)
    finally:
        bar.close()
        if client is not None:
            client.close()
    failed = [r for r in rows if r["status"] != "ok"]
    print(f"{len(rows)} cases, {len(failed)} failed: {Path(out) / 'results.csv'}")
    return SOME_FAILED if failed else 0
