"""Static solver timings on both backends, side by side in one run: one Case A solve, a
100-point stiffness curve (170-212 m, each solve warm-started from the last), and the cost
of one Newton iteration (forces, Jacobian, banded solve) of the numpy reference against the
number of segments.

Run: python benchmarks/bench_static.py   (figures are ratios within this one run)
"""
from __future__ import annotations

import time

import numpy as np

from moorline import discretise, solve_static, stiffness_curve
from moorline.banded import banded_solver
from moorline.catenary import initial_positions
from moorline.io.config import load_config
from moorline.kernels.assembly import line_forces
from moorline.mesh import refined


def best_of(fun, repeat: int = 5) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fun()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    model = load_config("xiong2016-A")
    xs = np.linspace(170.0, 212.0, 100)
    print(f"  {'':40}{'numba':>10}{'numpy':>10}{'ratio':>8}")
    solve = {b: best_of(lambda: solve_static(model, backend=b), 20) for b in ("numba", "numpy")}
    curve = {b: best_of(lambda: stiffness_curve(model, xs, backend=b), 3)
             for b in ("numba", "numpy")}
    iterations = solve_static(model).iterations
    print(f"  {f'Case A static solve ({iterations} iterations) [ms]':40}"
          f"{solve['numba'] * 1e3:10.2f}{solve['numpy'] * 1e3:10.2f}"
          f"{solve['numpy'] / solve['numba']:8.1f}")
    print(f"  {'100-point stiffness curve [ms]':40}{curve['numba'] * 1e3:10.1f}"
          f"{curve['numpy'] * 1e3:10.1f}{curve['numpy'] / curve['numba']:8.1f}")
    print("\nOne Newton iteration against segments (loads + Jacobian + banded solve):")
    base = {}
    for factor in (1, 4, 16, 64):
        fine = refined(model, factor)
        mesh = discretise(fine)
        y = initial_positions(fine, mesh, fine.fairlead)
        costs = []
        for backend in ("numba", "numpy"):
            forces = line_forces(fine, mesh, backend)

            def iteration():
                state = forces.static(y)
                banded_solver(state.jacobian)(-state.total[1:-1])

            cost = best_of(iteration, repeat=20)
            base.setdefault(backend, cost / mesh.n_segments)
            costs.append(f"{backend} {cost * 1e6:7.0f} us "
                         f"(per segment x{cost / mesh.n_segments / base[backend]:.2f})")
        print(f"  {mesh.n_segments:5d} segments: " + ", ".join(costs))


if __name__ == "__main__":
    main()
