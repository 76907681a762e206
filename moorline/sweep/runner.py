"""Running a sweep: each case on an executor's worker, its row written atomically as it
finishes, resume, the workers warmed first, and the table at the end."""
from __future__ import annotations

import csv
import json
import os
import time
from concurrent.futures import Executor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable

from ..errors import ConfigError
from ..runs import LoadCase
from .line_case import STAT_COLUMNS, WORK_COLUMNS, line_row
from .system_case import SystemCase, system_columns, system_row


@dataclass(frozen=True)
class SweepCase:
    """One case of a sweep: the load case (a line's :class:`~moorline.runs.LoadCase` or a
    mooring system's :class:`~moorline.sweep.system_case.SystemCase`) and the values of
    the varied parameters."""

    case: LoadCase | SystemCase
    varied: tuple[tuple[str, Any], ...]

    @property
    def case_id(self) -> str:
        return self.case.case_id


def run_one(case: LoadCase | SystemCase) -> dict:
    """Run one case on a worker: the row of the table (never raises for a case's failure)."""
    return system_row(case) if isinstance(case, SystemCase) else line_row(case)


def stat_columns(case: LoadCase | SystemCase) -> tuple[str, ...]:
    """The statistics columns of a case's row."""
    if isinstance(case, SystemCase):
        return system_columns(case.system.n_lines)
    return tuple(column for column, _, _ in STAT_COLUMNS)


def warm_worker() -> float:
    """Load what a case needs in this process before any case is timed: the solver's modules
    and the compiled kernels (numba's cache, or a compile where there is none); the
    seconds it took."""
    t0 = time.perf_counter()
    from ..dynamics import LineSimulator  # noqa: F401 - the import is the warm-up
    from ..system.simulator import SystemSimulator  # noqa: F401
    try:
        from ..kernels.cache import warm
    except ImportError:                  # no numba: the numpy backend has nothing to load
        return time.perf_counter() - t0
    warm()
    return time.perf_counter() - t0


def warm_workers(client) -> list[float]:
    """:func:`warm_worker` on every worker ``client`` has now, each as a task pinned to its
    worker: in the thread that runs the cases, as the cases' own warm-up would be (with
    ``client.run``, which runs it in the worker's event-loop thread, the first cases' time
    loops were up to 1.5x the later ones' here; as tasks, within the noise). A worker that
    joins later loads the kernels in its first case (its ``case_time``, not its
    ``wall_time``). The seconds each took; a worker lost meanwhile is skipped."""
    futures = [client.submit(warm_worker, workers=[address], allow_other_workers=False,
                             pure=False)
               for address in client.scheduler_info()["workers"]]
    return client.gather(futures, errors="skip")


def _write_atomically(path: Path, data: dict) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data), encoding="utf-8")
    os.replace(tmp, path)


def _local_executor(workers: int | None):
    """A Dask LocalCluster with ``workers`` single-threaded worker processes and its
    client; the caller closes both."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ConfigError("workers", workers, "running a sweep needs dask[distributed]: "
                                              "pip install 'moorline[sweep]'") from None
    cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                           processes=True, dashboard_address=":0",   # any free port: no clash
                           env=SINGLE_THREADED)
    return Client(cluster), cluster


#: Environment of local worker processes: one thread each for numba and the BLAS (the
#: cluster has a worker per core).
SINGLE_THREADED = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
                   "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def run(cases: Iterable, out: str | Path, *, executor: Executor | None = None,
        client=None, workers: int | None = None, resume: bool = False,
        progress: Callable[[int, int, int], None] | None = None) -> list[dict]:
    """Run a sweep and write its table (see :mod:`moorline.sweep`).

    Parameters
    ----------
    cases : iterable of SweepCase  (:func:`load_spec`, :func:`cases_from_spec`).
    out : folder for ``cases/*.json``, ``results.csv`` (and ``results.parquet``).
    executor : a ``concurrent.futures.Executor`` to run the cases on; or
    client : a ``dask.distributed.Client`` (its ``get_executor()``); with neither, a local
        Dask cluster of ``workers`` processes (default: one per core) is started and closed.
        Every worker the client has is warmed (:func:`warm_worker`) before the cases go.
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
        if todo and client is not None:
            warm_workers(client)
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


def write_table(rows: list[dict], cases: list, out: Path) -> None:
    """``results.csv`` (and ``results.parquet`` with pyarrow): id, varied parameters,
    status, statistics, solver work, wall time."""
    names = [name for name, _ in cases[0].varied] if cases else []
    stats: dict[str, None] = {}
    for case in cases:
        stats.update(dict.fromkeys(stat_columns(case.case)))
    header = ["case_id", *names, "status", "error", "message", *stats, *WORK_COLUMNS,
              "wall_time", "case_time"]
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
