"""Static solver timings: one Case A solve, a 100-point stiffness curve, and the cost of one
Newton iteration (force + Jacobian + banded solve) against the number of segments.

Run: python benchmarks/bench_static.py   (figures are ratios within this one run)
"""
from __future__ import annotations

import time

import numpy as np

from moorline import discretise, solve_static, stiffness_curve
from moorline.banded import banded_solver
from moorline.catenary import initial_positions
from moorline.io.config import load_config
from moorline.mesh import refined
from moorline.statics import static_forces


def best_of(fun, repeat: int = 5) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fun()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    model = load_config("xiong2016-A")
    solve = best_of(lambda: solve_static(model))
    curve = best_of(lambda: stiffness_curve(model, np.linspace(170.0, 212.0, 100)), repeat=2)
    print(f"Case A static solve: {solve * 1e3:.1f} ms "
          f"({solve_static(model).iterations} Newton iterations)")
    print(f"100-point stiffness curve (170-212 m): {curve * 1e3:.0f} ms")
    print("\nNewton iteration cost against segments:")
    base = None
    for factor in (1, 4, 16, 64):
        scaled = refined(model, factor)
        mesh = discretise(scaled)
        y = initial_positions(scaled, mesh, scaled.fairlead)

        def iteration():
            state = static_forces(scaled, mesh, y)
            banded_solver(state.jacobian)(-state.total[1:-1])

        cost = best_of(iteration, repeat=20)
        base = base or cost / mesh.n_segments
        print(f"  {mesh.n_segments:5d} segments: {cost * 1e6:8.0f} us/iteration, "
              f"per segment x{cost / mesh.n_segments / base:.2f} of the 36-segment line")


if __name__ == "__main__":
    main()
