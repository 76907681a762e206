"""FMU timings: real-time factor of MooringLine.fmu driven by fmpy (standard input timing)
against the same computation made directly (``moorline.fmu.host.path_reference``: same
steps, same input path), and the cost of one doStep besides the solver, split into the
slave's own Python glue (its setReal, doStep and getReal callbacks minus the solver) and
the rest (fmpy's ctypes calls and pythonfmu's C layer); then why the FMU's path is C1: the peak tension at 0.1 s and 0.01 s communication
steps with a piecewise-linear and with the C1 path (direct runs, 0.01 s internal steps).

Run: python benchmarks/bench_fmu.py [--config xiong2016-A] [--duration 20]
(figures are ratios within this one run; the FMU is built into a temporary folder). The
internal step is the solver's default unless ``--dt-max`` says otherwise; the path
comparison uses 0.01 s internal steps on purpose, so that only the path differs.
"""
from __future__ import annotations

import argparse
import importlib.util
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("build_fmu", ROOT / "build_fmu.py")
build_fmu = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(build_fmu)

from moorline.dynamics.simulator import DEFAULT_DT_MAX  # noqa: E402
from moorline.fmu.host import FmuFile, FmuInstance, path_reference  # noqa: E402
from moorline.fmu.line import LINE_CHANNELS  # noqa: E402
from moorline.io.config import load_config  # noqa: E402
from moorline.motions import Surge  # noqa: E402

OUTPUTS = LINE_CHANNELS.output_names
TENSION = OUTPUTS.index("fairlead_tension")


def fairlead_positions(surge: Surge, x0, times) -> np.ndarray:
    path = surge.path(np.asarray(x0, dtype=float))
    return np.array([path(float(t))[0] for t in times])


def direct(config: str, times, positions, dt_max: float, c1: bool = True) -> np.ndarray:
    """Fairlead tension [N] after every step of the FMU's computation without the FMU
    (end-of-step timing, C1 or straight-line path between the points)."""
    if not c1:
        from moorline.dynamics import LineSimulator
        sim = LineSimulator(load_config(config), dt_max=dt_max)
        sim.initialise(positions[0], time=float(times[0]))
        return np.array([sim.advance(float(t), p).fairlead_tension
                         for t, p in zip(times[1:], positions[1:])])
    return path_reference(config, times, positions, timing="end_of_step",
                          dt_max=dt_max)[1:, TENSION]


class MethodClock:
    """Seconds spent inside some methods of the bundled classes (the FMU runs in this
    process): ``clock.seconds[name]``."""

    def __init__(self, **methods):
        self.methods = methods            # name -> (class, attribute)
        self.seconds = {name: 0.0 for name in methods}
        self.originals = {}

    def __enter__(self):
        for name, (cls, attr) in self.methods.items():
            original = self.originals[name] = getattr(cls, attr)

            def timed(*args, _original=original, _name=name, **kwargs):
                t0 = time.perf_counter()
                try:
                    return _original(*args, **kwargs)
                finally:
                    self.seconds[_name] += time.perf_counter() - t0

            setattr(cls, attr, timed)
        return self

    def __exit__(self, *exc):
        for name, (cls, attr) in self.methods.items():
            setattr(cls, attr, self.originals[name])


def through_fmu(fmu, config, times, positions, dt_max):
    """One run through fmpy (standard timing): fairlead tension after every step, wall time
    of the steps (setReal, doStep, getReal), and the seconds inside the slave's callbacks
    and inside the solver."""
    line = FmuInstance(fmu, config=config, dt_max=dt_max)
    bundled = fmu.package()
    slave, engine = bundled.fmu.adapter.ChannelSlave, bundled.fmu.line.LineEngine
    clock = MethodClock(solver=(engine, "advance"), do_step=(slave, "do_step"),
                        get_real=(slave, "get_real"), set_real=(slave, "set_real"))
    try:
        with clock:
            t0 = time.perf_counter()
            out = line.run(times, positions)
            wall = time.perf_counter() - t0
    finally:
        line.close()
    inside = clock.seconds["do_step"] + clock.seconds["get_real"] + clock.seconds["set_real"]
    return out[:, TENSION], wall, inside, clock.seconds["solver"]


def best_of(fun, repeat: int) -> tuple[float, object]:
    best, value = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        value = fun()
        best = min(best, time.perf_counter() - t0)
    return best, value


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--config", default="xiong2016-A")
    parser.add_argument("--amplitude", type=float, default=6.0)
    parser.add_argument("--period", type=float, default=10.0)
    parser.add_argument("--duration", type=float, default=20.0, help="simulated [s]")
    parser.add_argument("--dt-max", type=float, default=DEFAULT_DT_MAX,
                        help="internal step [s] (default: the solver's, %(default)g)")
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args(argv)

    x0 = load_config(args.config).fairlead
    surge = Surge(args.amplitude, args.period)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        fmu = FmuFile.open(build_fmu.build("xiong2016-A", tmp))
        print(f"FMU built and extracted in {time.perf_counter() - t0:.1f} s")
        print(f"\n{args.config}, a = {args.amplitude:g} m, T = {args.period:g} s, "
              f"{args.duration:g} s simulated, dt_max {args.dt_max:g} s, best of {args.repeat}")
        print(f"{'step [s]':>8} {'doSteps':>8} {'direct RTF':>11} {'FMU RTF':>8} "
              f"{'slave glue/doStep':>18} {'fmpy+C/doStep':>14} {'max |dT|/T':>11}")
        for step in (0.01, 0.05, 0.1):
            times = step * np.arange(int(round(args.duration / step)) + 1)
            positions = fairlead_positions(surge, x0, times)
            wall_d, ref = best_of(lambda: path_reference(args.config, times, positions,
                                                         dt_max=args.dt_max)[1:, TENSION],
                                  args.repeat)
            runs = [through_fmu(fmu, args.config, times, positions, args.dt_max)
                    for _ in range(args.repeat)]
            got, wall_f, _, _ = min(runs, key=lambda r: r[1])
            glue = min(inside - solver for _, _, inside, solver in runs)
            outside = min(wall - inside for _, wall, inside, _ in runs)
            n = len(times) - 1
            print(f"{step:8.2f} {n:8d} {args.duration / wall_d:11.1f} "
                  f"{args.duration / wall_f:8.1f} {glue / n * 1e6:15.0f} us "
                  f"{outside / n * 1e6:11.0f} us {np.max(np.abs(got / ref - 1.0)):11.1e}")

    print("\nPeak fairlead tension [kN] over 12 s, 0.01 s internal steps (direct runs):")
    print(f"{'path':>7} {'0.1 s steps':>12} {'0.01 s steps':>13} {'difference':>11}")
    times_for = {h: h * np.arange(int(round(12.0 / h)) + 1) for h in (0.1, 0.01)}
    for c1 in (False, True):
        peaks = [direct(args.config, t, fairlead_positions(surge, x0, t), 0.01, c1=c1).max()
                 / 1e3 for t in times_for.values()]
        print(f"{'C1' if c1 else 'linear':>7} {peaks[0]:12.1f} {peaks[1]:13.1f} "
              f"{peaks[0] / peaks[1] - 1:+11.2%}")


if __name__ == "__main__":
    main()
