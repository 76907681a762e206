"""Dynamic solver speed on both backends, measured side by side in one run:

- the real-time factor (simulated s / wall s) of the paper's wave-frequency surge (6 m /
  10 s, 4 periods, output every 0.1 s = the default dt_max) for Cases A and D, with the
  numba kernels and with the numpy reference, their ratio and their solver work (equal);
- the wall time per step and per force evaluation of the kernels against the number of
  segments (Case D cut 1, 4, 16 and 64 times finer: 36 to 2304 segments), and the
  per-segment cost relative to the 36-segment line;
- the kernels' import time, cold compile time and warm-cache load time (fresh processes).

Every figure is the best of ``REPEATS`` runs, the per-step times of the best of the runs
that fill 0.5 s (a shared machine only ever makes code look slower than it is). Run: python benchmarks/bench_dynamics.py

    python benchmarks/bench_dynamics.py --baseline TREE [--rounds N]

compares this tree's numba RTF of Cases A and D with another source tree's (e.g. a
``git worktree`` or ``git archive`` of main), alternated in fresh processes, CPU time.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from moorline.dynamics import LineSimulator
from moorline.dynamics.simulator import DEFAULT_DT_MAX
from moorline.io.config import load_config
from moorline.mesh import refined
from moorline.motions import Surge

REPEATS = 3
SURGE = Surge(6.0, 10.0)


def surge_run(model, backend: str, duration: float, output_dt: float = DEFAULT_DT_MAX):
    """(wall time of the time loop [s], simulator, peak fairlead tension [N])."""
    sim = LineSimulator(model, backend=backend)
    start = sim.initialise()
    path = SURGE.path(start.positions[-1])
    steps = int(round(duration / output_dt))
    peak = 0.0
    t0 = time.perf_counter()
    for k in range(1, steps + 1):
        peak = max(peak, sim.advance_path(k * output_dt, path).fairlead_tension)
    return time.perf_counter() - t0, sim, peak


def best(model, backend: str, duration: float, repeats: int = REPEATS,
         least: float = 0.0):
    """The fastest of ``repeats`` runs of :func:`surge_run`, or of as many more as make
    ``least`` seconds of timed loops in all (a run of a few milliseconds, as the 36-segment
    line's 40 steps, is otherwise at the mercy of one scheduler tick or cache miss)."""
    runs = [surge_run(model, backend, duration) for _ in range(repeats)]
    while sum(run[0] for run in runs) < least and len(runs) < 1000:
        runs.append(surge_run(model, backend, duration))
    return min(runs, key=lambda run: run[0])


def real_time_factors() -> None:
    duration = 4 * SURGE.period
    print(f"6 m / 10 s surge, {duration:g} s, output every {DEFAULT_DT_MAX} s = dt_max")
    print(f"  {'case':6}{'numba RTF':>11}{'numpy RTF':>11}{'ratio':>8}  solver work (both)")
    for letter in "AD":
        model = load_config(f"xiong2016-{letter}")
        fast, slow = best(model, "numba", duration), best(model, "numpy", duration)
        same = fast[1].stats == slow[1].stats
        print(f"  {letter:6}{duration / fast[0]:11.0f}{duration / slow[0]:11.0f}"
              f"{slow[0] / fast[0]:8.1f}  {fast[1].stats.evaluations} evaluations, "
              f"{fast[1].stats.factorisations} factorisations"
              + ("" if same else f"  (numpy: {slow[1].stats})")
              + f", peak {fast[2] / 1e3:.1f} kN")


def breakdown() -> None:
    """Where one ``advance_path`` of Case A goes (40 s at dt_max 0.1 s, one internal step
    per call), CPU time (a shared machine's other jobs add to wall time, not to it): the
    run as it is, and the same run with the compiled call (``kernels.advance.along_path``:
    the path, the reach check and the steps) replaced by a stub that hands back the
    recorded outcomes (the Python around it alone, the stub's copies of the recorded
    arrays included; the compiled call with its dispatch is the difference); and the same
    for ``advance(t, position, velocity)`` as the FMU calls it (the Hermite path,
    ``kernels.advance.to_point``)."""
    import moorline.kernels.advance as compiled
    model = load_config("xiong2016-A")
    for name, written in (("along_path", (6, 7)), ("to_point", (12, 13))):
        sim = LineSimulator(model, backend="numba")
        path = SURGE.path(sim.initialise().positions[-1])
        targets = [[v.tolist() for v in path(0.1 * k)[:2]] for k in range(1, 401)]
        saved = sim.get_state()
        kernel, outcomes = getattr(compiled, name), []

        def recording(*args):
            outcome = kernel(*args)
            outcomes.append(([args[i].copy() for i in written], outcome))
            return outcome

        def replaying(*args):
            arrays, outcome = next(replay)
            for i, array in zip(written, arrays):
                args[i][...] = array
            return outcome

        def timed(stub=None) -> float:
            sim.set_state(saved)
            if stub is not None:
                setattr(compiled, name, stub)
            try:
                t0 = time.process_time()
                if name == "along_path":
                    for k in range(1, 401):
                        sim.advance_path(0.1 * k, path)
                else:
                    for k, (position, velocity) in enumerate(targets, start=1):
                        sim.advance(0.1 * k, position, velocity)
                return time.process_time() - t0
            finally:
                setattr(compiled, name, kernel)

        timed(recording)
        work = sim.stats.evaluations / 400, sim.stats.factorisations / 400
        total = python = float("inf")
        for _ in range(REPEATS + 2):
            total = min(total, timed())
            replay = iter(outcomes)
            python = min(python, timed(replaying))
        per = 1e6 / 400
        call = "advance_path (Surge)" if name == "along_path" else \
            "advance(t, position, velocity) (Hermite)"
        print(f"\nCase A, one {call} (one internal step; CPU time, best of {REPEATS + 2}): "
              f"{total * per:.1f} us = compiled call {(total - python) * per:.1f} us (with its "
              f"dispatch) + Python {python * per:.1f} us (state, result, checks); "
              f"{work[0]:.2f} evaluations and {work[1]:.2f} factorisations per step")


def scaling() -> None:
    print("\nWall time per step with the kernels, Case D, the first 40 steps of the ramp "
          "(the fastest of the runs in 0.5 s, at least 3):")
    base = None
    for factor in (1, 4, 16, 64):
        model = refined(load_config("xiong2016-D"), factor)
        steps = 40
        wall, sim, _ = best(model, "numba", steps * DEFAULT_DT_MAX, least=0.5)
        n = sim.mesh.n_segments
        per_evaluation = wall / sim.stats.evaluations
        base = base or per_evaluation / n
        print(f"  {n:5d} segments: {wall / steps * 1e3:7.3f} ms/step, "
              f"{sim.stats.evaluations / steps:4.1f} evaluations/step, "
              f"{per_evaluation * 1e6:8.1f} us each, {per_evaluation / n * 1e9:6.0f} ns per "
              f"segment (x{per_evaluation / n / base:.2f} of the 36-segment line)")


TIMED = """
import time
t0 = time.perf_counter()
import moorline.kernels.step, moorline.kernels.statics
t1 = time.perf_counter()
from moorline.kernels.cache import warm
warm()
print(t1 - t0, time.perf_counter() - t1)
"""


def compile_times() -> None:
    """Import, cold compile (an empty cache folder) and warm-cache load, fresh processes."""
    print("\nKernels in a fresh process (import of the kernel modules incl. numba, then "
          "compile or cache load of every kernel):")
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for label in ("cold compile", "warm cache  "):
            out = subprocess.run([sys.executable, "-c", TIMED], env=env, check=True,
                                 capture_output=True, text=True).stdout.split()
            print(f"  {label}: import {float(out[0]):.2f} s, kernels {float(out[1]):.3f} s")


def loop_time(letter: str) -> tuple[float, int, int]:
    """CPU time [s] of the 40 s surge's advance_path loop of Case ``letter`` on the numba
    backend (this tree's, or, under :func:`compare`, the baseline tree's), and its
    evaluations and factorisations."""
    model = load_config(f"xiong2016-{letter}")
    sim = LineSimulator(model, backend="numba")
    path = SURGE.path(sim.initialise().positions[-1])
    steps = int(round(4 * SURGE.period / DEFAULT_DT_MAX))
    start = time.process_time()
    for k in range(1, steps + 1):
        sim.advance_path(k * DEFAULT_DT_MAX, path)
    return time.process_time() - start, sim.stats.evaluations, sim.stats.factorisations


#: One run in a fresh process: moorline from the tree argv[1], imported before this
#: benchmark (argv[2], whose motion and timing loop both trees share); the best of 3.
_BASELINE = """
import json, sys
sys.path.insert(0, sys.argv[1])
import moorline
assert moorline.__file__.startswith(sys.argv[1]), moorline.__file__
sys.path.insert(0, sys.argv[2])
from bench_dynamics import loop_time
print(json.dumps(min(loop_time(sys.argv[3]) for _ in range(3))))
"""


def compare(baseline: Path, rounds: int) -> None:
    """This tree's Case A and D runs against ``baseline``'s, alternated, each in a fresh
    process (both load their kernels from the cache alike); CPU time."""
    here = Path(__file__).resolve().parent
    root = here.parent
    duration = 4 * SURGE.period
    steps = int(round(duration / DEFAULT_DT_MAX))
    print(f"6 m / 10 s surge, {duration:g} s, numba, {rounds} alternated rounds, CPU time, "
          f"load {os.getloadavg()[0]:.2f}")
    for letter in "AD":
        runs: dict[str, list] = {"baseline": [], "this tree": []}
        for _ in range(rounds):
            for name, tree in (("baseline", baseline.resolve()), ("this tree", root)):
                out = subprocess.run(
                    [sys.executable, "-c", _BASELINE, str(tree), str(here), letter],
                    capture_output=True, text=True, check=True, cwd=here,
                    env={**os.environ, "PYTHONPATH": ""})
                runs[name].append(json.loads(out.stdout.split("\n")[-2]))
        for name, got in runs.items():
            best = min(got)
            print(f"  Case {letter}, {name:10s} RTF {duration / best[0]:7.0f} "
                  f"({best[0] / steps * 1e6:5.1f} us per advance_path; {best[1]} evaluations, "
                  f"{best[2]} factorisations)")
        print(f"  Case {letter} speed-up (least): "
              f"{min(runs['baseline'])[0] / min(runs['this tree'])[0]:.3f}")
    print(f"load average {os.getloadavg()[0]:.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", metavar="TREE", type=Path,
                        help="compare this tree's RTF with another source tree's")
    parser.add_argument("--rounds", type=int, default=5, help="rounds with --baseline")
    args = parser.parse_args()
    if args.baseline:
        return compare(args.baseline, args.rounds)
    print(f"load average {os.getloadavg()[0]:.1f}")
    real_time_factors()
    breakdown()
    scaling()
    compile_times()
    print(f"load average {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
