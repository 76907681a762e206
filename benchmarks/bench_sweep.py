"""Sweep throughput: a 40-case sweep of the paper's line (Case A, 6 m surge, 4 periods;
amplitudes 4-8 m x periods 9-12 s) with 1 and 2 local Dask workers, in cases per minute,
their ratio, and the scheduler's overhead per case against the same cases run one after
the other in this process.

Run: python benchmarks/bench_sweep.py [--cases 40]   (needs pip install 'moorline[sweep]')
"""
from __future__ import annotations

import argparse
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=40)
    args = parser.parse_args()
    cases = [SweepCase(replace(c.case, duration=4 * c.case.motion.period), c.varied)
             for c in cases_from_spec(spec(args.cases))]          # 4 periods each
    run_one(cases[0].case)       # warm the kernel cache
    t0 = time.perf_counter()
    for case in cases:
        run_one(case.case)
    serial = time.perf_counter() - t0
    print(f"{len(cases)} cases of Case A, 6 m class surges, 4 periods each")
    print(f"  in this process, one after another: {serial:6.1f} s "
          f"({60 * len(cases) / serial:5.1f} cases/min, {serial / len(cases):.2f} s/case)")
    rates = {}
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                          dashboard_address=None) as cluster, Client(cluster) as client:
            client.run(run_one, cases[0].case)       # every worker up, kernels loaded
            with tempfile.TemporaryDirectory() as out:
                t0 = time.perf_counter()
                rows = run(cases, out, client=client)
                wall = time.perf_counter() - t0
        failed = sum(r["status"] != "ok" for r in rows)
        rates[workers] = 60 * len(cases) / wall
        print(f"  {workers} worker(s): {wall:6.1f} s ({rates[workers]:5.1f} cases/min"
              + (f", {failed} failed" if failed else "") + ")")
        if workers == 1:
            overhead = (wall - serial) / len(cases)
            print(f"    scheduler overhead per case: {overhead * 1e3:6.0f} ms "
                  f"({100 * overhead / (serial / len(cases)):.1f} % of a case)")
    print(f"  2 workers / 1 worker: {rates[2] / rates[1]:.2f}x")


if __name__ == "__main__":
    main()
