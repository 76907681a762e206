"""Sweep throughput: a 40-case sweep of the paper's line (Case A, 6 m surge, 4 periods;
amplitudes 4-8 m x periods 9-12 s) and a 20-case sweep of the OC4 semi's mooring system
(``oc4-semi``, surges of 2-8 m at headings 0-90 deg, 4 periods of 10 s) with 1 and 2
local Dask workers, in cases per minute, and their ratio; and the scheduler's overhead per
case, three ways:

- against the same cases run one after the other in one task on the worker (the same
  process and thread as the sweep's cases: what the sweep adds is the scheduling, the
  results' transfer and writing);
- as the time the single worker is not running a case within its sweep (the sweep's wall
  time less the worker-side ``case_time`` of every case);
- against the same cases run one after the other in this process, before the clusters
  start and while they run (their schedulers' event loops are threads of this process).

Rounds of every measurement are interleaved and the fastest of each is reported (the
machine is shared: its load changes within seconds); the load average is printed.

Run: python benchmarks/bench_sweep.py [--cases 40] [--system-cases 20] [--repeats 3]
(needs pip install 'moorline[sweep]')
"""
from __future__ import annotations

import argparse
import os
import tempfile
import time
from dataclasses import replace

from distributed import Client, LocalCluster

from moorline.sweep import SweepCase, cases_from_spec, run, run_one, warm_worker
from moorline.sweep.runner import warm_workers


def line_spec(count: int) -> dict:
    periods = 4
    amplitudes = max(1, count // periods)
    return {"base": {"line": "xiong2016-A", "duration": 40.0,
                     "motion": {"kind": "surge", "amplitude": 6.0, "period": 10.0}},
            "vary": {"motion.amplitude": {"from": 4.0, "to": 8.0, "count": amplitudes},
                     "motion.period": {"from": 9.0, "to": 12.0, "count": periods}}}


def system_spec(count: int) -> dict:
    headings = 4
    amplitudes = max(1, count // headings)
    return {"base": {"system": "oc4-semi", "duration": 40.0, "output_dt": 0.1,
                     "motion": {"dof": "surge", "amplitude": 4.0, "period": 10.0}},
            "vary": {"motion.amplitude": {"from": 2.0, "to": 8.0, "count": amplitudes},
                     "motion.heading": {"from": 0.0, "to": 90.0, "count": headings}}}


def _sweep(cases, client) -> tuple[float, float, int]:
    """Wall time [s] of one sweep of ``cases`` on ``client``, the workers' summed
    ``case_time`` [s] and the failed cases."""
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        rows = run(cases, out, client=client)
        return (time.perf_counter() - t0, sum(r["case_time"] for r in rows),
                sum(r["status"] != "ok" for r in rows))


def run_all(cases) -> float:
    """The cases one after the other here; the seconds it took."""
    t0 = time.perf_counter()
    for case in cases:
        run_one(case)
    return time.perf_counter() - t0


def _measure(name: str, cases: list, clients: dict, repeats: int, *, serial: bool) -> dict:
    """Interleaved rounds of: the cases in one task on the single worker, in this process
    (``serial``), and sweeps on each client; the times of every round."""
    times: dict = {"task": [], "here": [], 1: [], 2: []}
    idle, failed = [], 0
    loads = [case.case for case in cases]
    for _ in range(repeats):
        times["task"].append(clients[1].submit(run_all, loads, pure=False).result())
        if serial:
            times["here"].append(run_all(loads))
        for workers, client in clients.items():
            wall, busy, bad = _sweep(cases, client)
            times[workers].append(wall)
            failed += bad
            if workers == 1:     # wall time the worker was not running a case, per case
                idle.append(((wall - busy) / len(cases), busy / len(cases)))
    return {"name": name, "n": len(cases), "times": times, "idle": min(idle),
            "failed": failed}


def _report(result: dict, before: float | None) -> None:
    n, times = result["n"], result["times"]
    rates = {w: 60 * n / min(times[w]) for w in (1, 2)}
    task = min(times["task"])
    print(f"{result['name']}: {n} cases; fastest of {len(times[1])} interleaved rounds"
          + (f"; {result['failed']} cases failed" if result["failed"] else ""))
    print(f"  one task on the worker, one after another: {task:6.2f} s "
          f"({task / n:.3f} s/case)")
    if times["here"]:
        print(f"  in this process, one after another: {min(times['here']):6.2f} s with the "
              f"clusters running" + (f", {before:6.2f} s before they started"
                                     if before is not None else ""))
    for workers in (1, 2):
        print(f"  {workers} worker(s): {min(times[workers]):6.2f} s "
              f"({rates[workers]:6.1f} cases/min)")
    overhead = (min(times[1]) - task) / n
    print(f"  scheduler overhead per case (1-worker sweep vs one task): {overhead * 1e3:6.1f} ms "
          f"({100 * overhead / (task / n):.1f} % of a case)")
    idle, busy = result["idle"]
    print(f"  scheduler overhead per case (1 worker's idle time within its sweep): "
          f"{idle * 1e3:6.1f} ms ({100 * idle / busy:.1f} % of its {busy:.3f} s case)")
    print(f"  2 workers / 1 worker: {rates[2] / rates[1]:.2f}x")
    print("  every round: " + ", ".join(f"{k}: " + "/".join(f"{t:.2f}" for t in v) + " s"
                                        for k, v in times.items() if v))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=40)
    parser.add_argument("--system-cases", type=int, default=20)
    parser.add_argument("--repeats", type=int, default=3,
                        help="interleaved rounds of each measurement; the fastest is "
                             "reported")
    args = parser.parse_args()
    lines = [SweepCase(replace(c.case, duration=4 * c.case.motion.period), c.varied)
             for c in cases_from_spec(line_spec(args.cases))]          # 4 periods each
    systems = cases_from_spec(system_spec(args.system_cases))
    load = os.getloadavg()[0]
    warm_worker()
    run_one(lines[0].case)
    before = min(run_all([c.case for c in lines]) for _ in range(args.repeats))
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as one, Client(one) as client1, \
            LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                         dashboard_address=":0") as two, Client(two) as client2:
        clients = {1: client1, 2: client2}
        for client in clients.values():
            warm_workers(client)        # every worker up, kernels loaded in its task thread
        results = [_measure("Case A, 6 m class surges, 4 periods", lines, clients,
                            args.repeats, serial=True)]
        if systems:
            results.append(_measure("oc4-semi, 2-8 m surges at 0-90 deg, 4 periods",
                                    systems, clients, args.repeats, serial=False))
    for result, ahead in zip(results, (before, None)):
        _report(result, ahead)
    print(f"machine load average (1 min) at the start {load:.1f}, at the end "
          f"{os.getloadavg()[0]:.1f}, on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
