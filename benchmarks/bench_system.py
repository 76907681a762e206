"""Mooring-system speed: real-time factor of ``oc4-semi`` (3 lines x 20 segments, the
bundled MoorDyn deck ``oc4-semi-moordyn``) under a 6-DOF vessel motion, moorline's
SystemSimulator (direct, and as MooringSystem.fmu through fmpy) against MoorDyn (python package ``moordyn``) on the same deck, in the same
run, at the same coupling step. The best of ``REPEATS`` runs of each (a shared machine
only ever makes a run slower).

moorline steps implicitly at its default dt_max (0.1 s); MoorDyn explicitly (RK4) at the
deck's dtM (2 ms, set by the chain's axial wave speed). MoorDyn gets, at each coupling step
[t, t + dt], the pose at t and the chord velocity to the pose at t + dt; moorline the
exact pose path.

Run: python benchmarks/bench_system.py [--duration S]
     python benchmarks/bench_system.py --baseline TREE [--rounds N]  (this tree's direct
     SystemSimulator against another source tree's, e.g. a ``git worktree`` of main, in
     alternated runs: CPU time per call, the least and the median of N rounds each)
"""
from __future__ import annotations

import argparse
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from importlib.resources import as_file, files
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))    # validation/ sits at the repository root, outside the package

from moorline.system import load_system  # noqa: E402
from moorline.system.simulator import SystemSimulator  # noqa: E402

REPEATS = 3
COUPLING_DT = 0.1
#: The 6-DOF motion: amplitude [m, rad] and period [s] of each DOF (x, y, z, roll, pitch,
#: yaw), wave-frequency and slow-drift periods mixed, ramped in over the first 10 s.
AMPLITUDES = np.array([5.0, 3.0, 1.5, 0.03, 0.05, 0.04])
PERIODS = np.array([60.0, 45.0, 12.0, 25.0, 20.0, 70.0])
RAMP = 10.0


#: The circular frequency [rad/s] and amplitude of each DOF, as plain floats.
_DOFS = tuple(zip((2 * np.pi / PERIODS).tolist(), AMPLITUDES.tolist()))


def motion(t: float):
    """Pose, rate and acceleration at ``t`` [SI], each (6,). In plain floats, DOF by DOF
    (a third of the time of the same formulas on (6,) arrays: this is the master's pose
    function, not moorline's work, and it is timed with moorline's)."""
    s = min(max(t / RAMP, 0.0), 1.0)
    r, dr, ddr = (3 * s**2 - 2 * s**3, 6 * s * (1 - s) / RAMP,
                  (6 - 12 * s) / RAMP**2) if s < 1 else (1.0, 0.0, 0.0)
    pose, rate, acceleration = [], [], []
    for w, a in _DOFS:
        sn, cs = math.sin(w * t), math.cos(w * t)
        pose.append(a * r * sn)
        rate.append(a * (dr * sn + r * w * cs))
        acceleration.append(a * (ddr * sn + 2 * dr * w * cs - r * w * w * sn))
    return np.array(pose), np.array(rate), np.array(acceleration)


def run_moorline(duration: float) -> tuple[float, float]:
    """Wall time [s] and the peak fairlead tension [N] of one run."""
    sim = SystemSimulator(load_system("oc4-semi-moordyn"))
    sim.initialise(motion(0.0)[0])
    steps = int(round(duration / COUPLING_DT))
    peak = 0.0
    start = time.perf_counter()
    for k in range(1, steps + 1):
        result = sim.advance_path(k * COUPLING_DT, motion)
        peak = max(peak, max(line.fairlead_tension for line in result.lines))
    return time.perf_counter() - start, peak


def call_times(duration: float) -> list[float]:
    """CPU time [s] of each :meth:`SystemSimulator.advance_path` call of a direct run
    (this tree's, or, under :func:`compare`, the baseline tree's)."""
    sim = SystemSimulator(load_system("oc4-semi-moordyn"))
    sim.initialise(motion(0.0)[0])
    clock, out = time.process_time, []
    for k in range(1, int(round(duration / COUPLING_DT)) + 1):
        start = clock()
        sim.advance_path(k * COUPLING_DT, motion)
        out.append(clock() - start)
    return out


#: One run in a fresh process: moorline from the tree argv[1], imported before this
#: benchmark (argv[2], whose motion and timing loop both trees share).
_BASELINE = """
import json, sys
sys.path.insert(0, sys.argv[1])
import moorline
assert moorline.__file__.startswith(sys.argv[1]), moorline.__file__
sys.path.insert(0, sys.argv[2])
from bench_system import call_times
print(json.dumps(sum(call_times(float(sys.argv[3])))))
"""


def compare(baseline: Path, duration: float, rounds: int) -> None:
    """This tree's direct runs against ``baseline``'s (a source tree with the same
    benchmark's motion), alternated, each in a fresh process so both load their kernels
    from the cache alike; CPU time per call."""
    here = Path(__file__).resolve().parent
    runs: dict[str, list[float]] = {"baseline": [], "this tree": []}
    for _ in range(rounds):
        for name, root in (("baseline", baseline.resolve()), ("this tree", ROOT)):
            out = subprocess.run(
                [sys.executable, "-c", _BASELINE, str(root), str(here), str(duration)],
                capture_output=True, text=True, check=True, cwd=here,
                env={**os.environ, "PYTHONPATH": ""})
            runs[name].append(float(out.stdout.split()[-1]))
    steps = int(round(duration / COUPLING_DT))
    print(f"oc4-semi direct, {duration:g} s, {steps} calls of {COUPLING_DT} s, {rounds} "
          f"alternated rounds, CPU time, load {os.getloadavg()[0]:.2f}")
    for name, walls in runs.items():
        best, median = min(walls) / steps, float(np.median(walls)) / steps
        print(f"  {name:10s} {best * 1e6:7.1f} us per call (median {median * 1e6:6.1f}), "
              f"RTF {COUPLING_DT / best:7.1f}")
    print(f"  speed-up (least): {min(runs['baseline']) / min(runs['this tree']):.3f}")


def run_fmu(fmu: Path, duration: float) -> float:
    """Wall time [s] of one run of MooringSystem.fmu through fmpy (pose and rates set at
    each communication point, the FMU's standard input timing)."""
    from moorline.fmu.host import FmuFile, FmuInstance
    from moorline.fmu.system import POSE, system_channels

    file = FmuFile.open(fmu)
    instance = FmuInstance(file, "bench", inputs=motion(0.0)[0], channels=system_channels(3),
                           config="oc4-semi-moordyn")
    rates = [file.vr[f"{name}_rate"] for name, _, _ in POSE]
    steps = int(round(duration / COUPLING_DT))
    start = time.perf_counter()
    for k in range(steps):
        pose, rate, _ = motion(k * COUPLING_DT)
        instance.slave.setReal(rates, rate.tolist())
        instance.step(k * COUPLING_DT, COUPLING_DT, pose)
    wall = time.perf_counter() - start
    instance.close()
    return wall


def run_moordyn(deck: Path, duration: float) -> tuple[float, float]:
    """Wall time [s] (initial conditions excluded) and the peak fairlead tension [N]."""
    import moordyn

    from validation.crosscheck import quiet_stdout

    steps = int(round(duration / COUPLING_DT))
    with quiet_stdout():
        system = moordyn.Create(str(deck))
        moordyn.SetVerbosity(system, moordyn.LEVEL_ERR)
        moordyn.Init(system, motion(0.0)[0].tolist(), [0.0] * 6)
        lines = [moordyn.GetLine(system, i) for i in (1, 2, 3)]
        peak = 0.0
        start = time.perf_counter()
        for k in range(steps):
            t = k * COUPLING_DT
            pose, pose_next = motion(t)[0], motion(t + COUPLING_DT)[0]
            moordyn.Step(system, pose.tolist(), ((pose_next - pose) / COUPLING_DT).tolist(),
                         t, COUPLING_DT)
            peak = max(peak, max(moordyn.GetLineFairTen(line) for line in lines))
        wall = time.perf_counter() - start
        moordyn.Close(system)
    return wall, peak


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=60.0, help="simulated time [s]")
    parser.add_argument("--baseline", metavar="TREE", type=Path,
                        help="compare this tree's direct runs with another source tree's")
    parser.add_argument("--rounds", type=int, default=7, help="rounds with --baseline")
    args = parser.parse_args()
    if args.baseline:
        return compare(args.baseline, args.duration, args.rounds)
    print(f"oc4-semi (3 x 20 segments), 6-DOF motion, {args.duration:g} s, coupling step "
          f"{COUPLING_DT} s, best of {REPEATS}")
    ours = [run_moorline(args.duration) for _ in range(REPEATS)]
    wall = min(w for w, _ in ours)
    print(f"  moorline SystemSimulator: real-time factor {args.duration / wall:8.1f}, "
          f"peak fairlead tension {ours[0][1] / 1e3:.1f} kN")
    try:
        import fmpy  # noqa: F401
        import pythonfmu  # noqa: F401
    except ImportError:
        print("  MooringSystem.fmu: fmpy/pythonfmu not installed")
    else:
        import importlib.util
        spec = importlib.util.spec_from_file_location("build_fmu", ROOT / "build_fmu.py")
        builder = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(builder)
        with tempfile.TemporaryDirectory() as tmp:
            fmu = builder.build_system("oc4-semi-moordyn", tmp)
            fmu_wall = min(run_fmu(fmu, args.duration) for _ in range(REPEATS))
        print(f"  MooringSystem.fmu (fmpy):  real-time factor {args.duration / fmu_wall:8.1f}")
    try:
        import moordyn  # noqa: F401
    except ImportError:
        print("  MoorDyn: not installed (pip install moordyn)")
        return
    with tempfile.TemporaryDirectory() as tmp, \
            as_file(files("moorline") / "cases" / "systems" / "oc4-semi-moordyn.dat") as src:
        deck = Path(shutil.copy(src, tmp))
        theirs = [run_moordyn(deck, args.duration) for _ in range(REPEATS)]
    their_wall = min(w for w, _ in theirs)
    print(f"  MoorDyn {moordyn_version()}:            real-time factor "
          f"{args.duration / their_wall:8.1f}, peak fairlead tension "
          f"{theirs[0][1] / 1e3:.1f} kN")
    print(f"  moorline / MoorDyn speed: {their_wall / wall:.2f}")


def moordyn_version() -> str:
    try:
        from importlib.metadata import version
        return version("moordyn")
    except Exception:  # noqa: BLE001
        return "?"


if __name__ == "__main__":
    main()
