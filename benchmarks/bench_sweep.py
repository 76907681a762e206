"""Sweep throughput: a 40-case sweep of the paper's line (Case A, 6 m surge, 4 periods;
amplitudes 4-8 m x periods 9-12 s) with 1 and 2 local Dask workers, in cases per minute,
their ratio, and the scheduler's overhead per case: against the same cases run one after
the other in this process, and as the time a single worker is not running a case within
its sweep (wall time less the worker-side ``case_time`` of every case; measured within the
same sweep, so less sensitive to the load of a shared machine).

Run: python benchmarks/bench_sweep.py [--cases 40]   (needs pip install 'moorline[sweep]')
"""
from __future__ import annotations

import argparse
import os
import tempfile
import time
from dataclasses import replace

from distributed import Client, LocalCluster

from moorline.sweep import SweepCase, cases_from_spec, run, run_one


def spec(count: int) -> dict:
    periods = 4
    amplitudes = max(1, count // periods)
    return {"base": {"line": "xiong2016-A", "duration": 40.0,
                     "motion": {"kind": "surge", "amplitude": 6.0, "period": 10.0}},
            "vary": {"motion.amplitude": {"from": 4.0, "to": 8.0, "count": amplitudes},
                     "motion.period": {"from": 9.0, "to": 12.0, "count": periods}}}


def _sweep(cases, client) -> tuple[float, int]:
    """Wall time [s] of one sweep of ``cases`` on ``client`` and its failed cases."""
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        rows = run(cases, out, client=client)
        return (time.perf_counter() - t0, sum(r["case_time"] for r in rows),
                sum(r["status"] != "ok" for r in rows))


def _serial(cases) -> float:
    t0 = time.perf_counter()
    for case in cases:
        run_one(case.case)
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=40)
    parser.add_argument("--repeats", type=int, default=3,
                        help="rounds of in-process, 1-worker and 2-worker sweeps, "
                             "interleaved; the fastest of each is reported (the machine "
                             "is shared: the load changes within seconds)")
    args = parser.parse_args()
    cases = [SweepCase(replace(c.case, duration=4 * c.case.motion.period), c.varied)
             for c in cases_from_spec(spec(args.cases))]          # 4 periods each
    load = os.getloadavg()[0]
    run_one(cases[0].case)       # warm the kernel cache
    times: dict = {"serial": [], 1: [], 2: []}
    overheads = []
    failed = 0
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as one, Client(one) as client1, \
            LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                         dashboard_address=":0") as two, Client(two) as client2:
        for client in (client1, client2):
            client.run(run_one, cases[0].case)       # every worker up, kernels loaded
        for _ in range(args.repeats):
            times["serial"].append(_serial(cases))
            for workers, client in ((1, client1), (2, client2)):
                wall, busy, bad = _sweep(cases, client)
                times[workers].append(wall)
                failed += bad
                if workers == 1:     # wall time the worker was not running a case, per case
                    overheads.append(((wall - busy) / len(cases), busy / len(cases)))
    serial, rates = min(times["serial"]), {w: 60 * len(cases) / min(times[w]) for w in (1, 2)}
    print(f"{len(cases)} cases of Case A, 6 m class surges, 4 periods each; fastest of "
          f"{args.repeats} interleaved rounds" + (f"; {failed} cases failed" if failed else ""))
    print(f"  in this process, one after another: {serial:6.1f} s "
          f"({60 * len(cases) / serial:5.1f} cases/min, {serial / len(cases):.3f} s/case)")
    for workers in (1, 2):
        print(f"  {workers} worker(s): {min(times[workers]):6.1f} s "
              f"({rates[workers]:5.1f} cases/min)")
    overhead = (min(times[1]) - serial) / len(cases)
    print(f"  scheduler overhead per case (1 worker vs in-process): {overhead * 1e3:6.1f} ms "
          f"({100 * overhead / (serial / len(cases)):.1f} % of a case)")
    idle, busy = min(overheads)
    print(f"  scheduler overhead per case (1 worker's idle time within its sweep): "
          f"{idle * 1e3:6.1f} ms ({100 * idle / busy:.1f} % of its {busy:.3f} s case)")
    print(f"  2 workers / 1 worker: {rates[2] / rates[1]:.2f}x")
    print(f"  machine load average (1 min) at the start {load:.1f}, at the end "
          f"{os.getloadavg()[0]:.1f}, on {os.cpu_count()} cores; every round: "
          + ", ".join(f"{k}: " + "/".join(f"{t:.1f}" for t in v) + " s"
                      for k, v in times.items()))


if __name__ == "__main__":
    main()
