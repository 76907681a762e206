"""Dynamic solver speed: real-time factor of the paper's wave-frequency surge (6 m / 10 s)
for Cases A and D at the default dt_max, and the wall time per step against the number of
segments (ratios within this one run).

Run: python benchmarks/bench_dynamics.py
"""
from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from moorline.dynamics import LineSimulator
from moorline.dynamics.simulator import DEFAULT_DT_MAX
from moorline.io.config import load_config
from moorline.prescribed import Surge, run_surge


def refined(model, factor: int):
    """The same line with every segment length divided by ``factor``."""
    sections = [replace(s, segment_length=s.segment_length / factor, dry_mass=None)
                for s in model.sections]
    mesh = replace(model.mesh, fine_segment_length=model.mesh.fine_segment_length / factor)
    return replace(model, sections=sections, mesh=mesh)


def main() -> None:
    surge = Surge(6.0, 10.0)
    print(f"6 m / 10 s surge, 4 periods, output every {DEFAULT_DT_MAX} s = dt_max (default)")
    for letter in "AD":
        sim = LineSimulator(load_config(f"xiong2016-{letter}"))
        sim.initialise()
        series = run_surge(sim, surge, 4, DEFAULT_DT_MAX)
        peak = series.last_period_stats(10.0)["fairlead_tension"]["max"]
        print(f"  Case {letter}: real-time factor {series.real_time_factor:6.1f}, "
              f"peak fairlead tension {peak / 1e3:.1f} kN")
    print("\nWall time per step, Case D, 1 period (first period of the ramp):")
    base = None
    for factor in (1, 4, 16, 64):
        model = refined(load_config("xiong2016-D"), factor)
        sim = LineSimulator(model)
        sim.initialise()
        steps = 40
        t0 = time.perf_counter()
        series = run_surge(sim, Surge(6.0, 10.0), steps * DEFAULT_DT_MAX / 10.0, DEFAULT_DT_MAX)
        per_step = (time.perf_counter() - t0) / steps
        n = sim.mesh.n_segments
        base = base or per_step / n
        print(f"  {n:5d} segments: {per_step * 1e3:7.2f} ms/step, per segment "
              f"x{per_step / n / base:.2f} of the 36-segment line"
              + ("" if series.failure is None else f"  (failed: {series.failure})"))


if __name__ == "__main__":
    main()
