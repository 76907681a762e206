"""What error control costs against the default fixed steps, and what it buys (issue 15).

The paper's 6 m / 10 s surge along the exact path (the load cases' default), the fairlead
told every 0.1 s (= the default dt_max: one fixed step per call, as the FMU at its 0.1 s
communication step), three periods, for

- the paper's Case A and Case D as bundled (no structural damping: their troughs have no
  single-run reference, README "Modelling choices"; cost only),
- Case A with the D deck's damping (validation/damped_case.py) and the D deck with
  damping ratio 0.5 (tests/data/xiong2016-D-zeta05.dat): cost and the error of the largest
  and smallest fairlead tension of the last period against a fixed-step reference run
  here (0.125 ms and 0.078 ms, README "Performance").

Each wall time is the best of ``REPEATS`` interleaved runs (fixed, then each rtol, in
turn), printed with the load average. Run: python benchmarks/adaptive_cost.py
"""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))    # validation/ sits at the repository root

from moorline.dynamics import LineSimulator  # noqa: E402
from moorline.io.config import load_config  # noqa: E402
from moorline.io.moordyn import read_moordyn  # noqa: E402
from moorline.motions import Surge  # noqa: E402
from validation.damped_case import damped_case_a  # noqa: E402

SURGE = Surge(6.0, 10.0)
OUTPUT = 0.1
PERIODS = 3
REPEATS = 3
RTOLS = (1e-1, 1e-2)
#: name -> (model factory, reference step [s] or None)
DECKS = {
    "Case A": (lambda: load_config("xiong2016-A"), None),
    "Case D": (lambda: load_config("xiong2016-D"), None),
    "Case A damped": (damped_case_a, 0.000125),
    "Case D zeta 0.5": (lambda: read_moordyn(ROOT / "tests/data/xiong2016-D-zeta05.dat"),
                        0.000078125),
}


def run(model, **solver):
    """(wall time of the time loop [s], max and min fairlead tension of the last period
    [N], SolverStats)."""
    sim = LineSimulator(model, backend="numba", **solver)
    path = SURGE.path(model.fairlead)
    sim.initialise(path(0.0)[0])
    steps = int(round(PERIODS * SURGE.period / OUTPUT))
    last = int(round(SURGE.period / OUTPUT))
    tension = []
    t0 = time.perf_counter()
    for k in range(1, steps + 1):
        tension.append(sim.advance_path(k * OUTPUT, path).fairlead_tension)
    wall = time.perf_counter() - t0
    return wall, max(tension[-last:]), min(tension[-last:]), sim.stats


def main() -> None:
    duration = PERIODS * SURGE.period
    print(f"6 m / 10 s surge, exact path, output every {OUTPUT} s, {duration:g} s; "
          f"load {os.getloadavg()}")
    for name, (make, reference_dt) in DECKS.items():
        model = make()
        settings = [("fixed (default)", {})] + [
            (f"adaptive rtol {r:g}", {"adaptive": True, "rtol": r}) for r in RTOLS]
        best = {}
        for _ in range(REPEATS):
            for label, solver in settings:
                out = run(model, **solver)
                if label not in best or out[0] < best[label][0]:
                    best[label] = out
        ref = run(model, dt_max=reference_dt) if reference_dt else None
        print(f"\n{name}" + (f": reference fixed {reference_dt * 1e3:g} ms max "
                            f"{ref[1] / 1e3:.1f} kN, min {ref[2] / 1e3:.1f} kN" if ref else
                            " (no single-run reference)"))
        fixed_wall = best["fixed (default)"][0]
        for label, _ in settings:
            wall, mx, mn, stats = best[label]
            errors = (f"  err max {mx / ref[1] - 1:+.2%} min {mn / ref[2] - 1:+.2%}"
                      if ref else "")
            print(f"  {label:<20} RTF {duration / wall:7.0f}  cost {wall / fixed_wall:4.2f}x"
                  f"  max {mx / 1e3:7.1f} min {mn / 1e3:6.1f} kN{errors}  steps "
                  f"{stats.steps} rejected {stats.rejected_steps} retried "
                  f"{stats.retried_steps}")
    print(f"\nload {os.getloadavg()}")


if __name__ == "__main__":
    main()
