"""Dynamic solver speed: real-time factor of the paper's wave-frequency surge (6 m / 10 s)
for Cases A and D at the default dt_max, and the wall time per step and per force
evaluation (one Newton iteration: loads, Jacobian, banded LU) against the number of
segments (ratios within this one run). Every figure is the best of ``REPEATS`` runs:
timings on a shared machine only ever come out slower than the code is, so the fastest is
the least disturbed.

Run: python benchmarks/bench_dynamics.py
"""
from __future__ import annotations

import math

from moorline.dynamics.simulator import DEFAULT_DT_MAX
from moorline.io.config import load_config
from moorline.mesh import discretise, refined
from moorline.motions import Surge
from moorline.runs import LoadCase, run_case

REPEATS = 3


def main() -> None:
    surge = Surge(6.0, 10.0)
    print(f"6 m / 10 s surge, 4 periods, output every {DEFAULT_DT_MAX} s = dt_max (default)")
    for letter in "AD":
        rtf = 0.0
        case = LoadCase(line=f"xiong2016-{letter}", motion=surge, duration=40.0,
                        output_dt=DEFAULT_DT_MAX)
        for _ in range(REPEATS):
            result = run_case(case)
            rtf = max(rtf, result.series.real_time_factor)
        peak = result.statistics["fairlead_tension"]["max"]
        work = result.solver
        print(f"  Case {letter}: real-time factor {rtf:6.1f}, "
              f"{work.evaluations / work.steps:.1f} force evaluations/step, "
              f"peak fairlead tension {peak / 1e3:.1f} kN")
    print("\nWall time per step, Case D, the first 40 steps of the ramp:")
    base = None
    for factor in (1, 4, 16, 64):
        model = refined(load_config("xiong2016-D"), factor)
        steps = 40
        per_step = per_evaluation = math.inf
        case = LoadCase(line=model, motion=Surge(6.0, 10.0), duration=steps * DEFAULT_DT_MAX,
                        output_dt=DEFAULT_DT_MAX)
        for _ in range(REPEATS):
            result = run_case(case)
            wall = result.series.wall_time
            per_step = min(per_step, wall / steps)
            per_evaluation = min(per_evaluation, wall / result.solver.evaluations)
        n = discretise(model).n_segments
        base = base or per_evaluation / n
        print(f"  {n:5d} segments: {per_step * 1e3:6.2f} ms/step, "
              f"{result.solver.evaluations / steps:4.1f} force evaluations/step, "
              f"{per_evaluation * 1e3:6.3f} ms each, per segment x{per_evaluation / n / base:.2f} "
              f"of the 36-segment line"
              + ("" if result.ok else f"  (failed: {result.failure})"))

if __name__ == "__main__":
    main()
