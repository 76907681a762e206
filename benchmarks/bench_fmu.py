"""FMU timings: real-time factor of MooringLine.fmu driven by fmpy (standard input timing)
against the same computation made directly (``moorline.fmu.host.path_reference``: same
steps, same input path), and what one doStep costs, split into

- the **floor**: the same master loop over a pythonfmu slave with the same variables and no
  model (``MoorlineFloor``, built here: its doStep returns at once, its getReal serves a
  list), i.e. fmpy's ctypes calls, pythonfmu's C layer and the Python method dispatch that
  every pythonfmu FMU pays; measured with fmpy's ``setReal``/``getReal`` (what a master
  written with fmpy calls), with a master that reads only the four outputs a floater needs,
  and with preallocated ctypes arrays (fmpy's wrappers left out);
- the **solver** (``LineSimulator.advance``, the kernels' work);
- the **glue**: the rest, the slave's own Python (inputs, input path, outputs, checks);

then (``--system``) the same for MooringSystem.fmu on ``oc4-semi``, and why the FMU's path
is C1: the peak tension at 0.1 s and 0.01 s communication steps with a piecewise-linear and
with the C1 path (direct runs, 0.01 s internal steps).

Run: python benchmarks/bench_fmu.py [--config xiong2016-A] [--duration 20] [--system]
(figures are ratios within this one run, with the load average printed; the FMUs are built
into a temporary folder). The internal step is the solver's default unless ``--dt-max``
says otherwise; the path comparison uses 0.01 s internal steps on purpose, so that only the
path differs.
"""
from __future__ import annotations

import argparse
import hashlib
import os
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
#: The clock of every timing (``--cpu``: the process's CPU time, steadier on a shared
#: machine than the wall clock, which counts the time other jobs hold the cores).
CLOCK = [time.perf_counter]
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
                t0 = CLOCK[0]()
                try:
                    return _original(*args, **kwargs)
                finally:
                    self.seconds[_name] += CLOCK[0]() - t0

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
            t0 = CLOCK[0]()
            out = line.run(times, positions)
            wall = CLOCK[0]() - t0
    finally:
        line.close()
    inside = clock.seconds["do_step"] + clock.seconds["get_real"] + clock.seconds["set_real"]
    return out[:, TENSION], wall, inside, clock.seconds["solver"]


FLOOR_SLAVE = """
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability
from pythonfmu.enums import Fmi2Initial
from pythonfmu.variables import Real, String

#: (name, type, causality, variability, initial) of the FMU measured, in its order
VARIABLES = {variables!r}


class MoorlineFloor(Fmi2Slave):
    \"\"\"No model: the variables of the FMU measured, served from one list; doStep does
    nothing. What any pythonfmu slave with these variables costs per call.\"\"\"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.values = [0.0 if kind == "Real" else "" for _, kind, *_ in VARIABLES]
        for vr, (name, kind, causality, variability, initial) in enumerate(VARIABLES):
            cls = Real if kind == "Real" else String
            self.register_variable(cls(
                name, causality=Fmi2Causality[causality],
                variability=Fmi2Variability[variability],
                initial=None if initial is None else Fmi2Initial[initial],
                getter=lambda vr=vr: self.values[vr],
                setter=None if causality in ("output", "local") else
                (lambda value, vr=vr: self.values.__setitem__(vr, value))))

    def get_real(self, vrs):
        values = self.values
        return [values[vr] for vr in vrs]

    def set_real(self, vrs, values):
        own = self.values
        for vr, value in zip(vrs, values):
            own[vr] = value

    def do_step(self, current_time, step_size):
        return True
"""


def build_floor(fmu: FmuFile, out: Path) -> FmuFile:
    """MoorlineFloor.fmu: a model-less pythonfmu slave with ``fmu``'s variables (names,
    types, causalities, value references in the same order)."""
    from pythonfmu import FmuBuilder

    variables = [(v.name, v.type, v.causality, v.variability,
                  None if v.causality in ("parameter", "input") else v.initial)
                 for v in fmu.md.modelVariables]
    text = FLOOR_SLAVE.format(variables=variables)
    # pythonfmu imports a slave module once per process by its name: one name per layout
    script = out / f"moorline_floor_{hashlib.sha1(text.encode()).hexdigest()[:12]}.py"
    script.write_text(text, encoding="utf-8")
    return FmuFile.open(FmuBuilder.build_FMU(script, dest=out / "MoorlineFloor.fmu"))


class MasterLoop:
    """The master's calls per communication step, timed alone: set the position inputs,
    doStep, get ``outputs`` (names), through fmpy's FMU2Slave methods or (``raw``) through
    the C functions with preallocated ctypes arrays."""

    def __init__(self, fmu: FmuFile, outputs, raw: bool = False, channels=LINE_CHANNELS,
                 **params):
        self.instance = FmuInstance(fmu, "bench", channels=channels, **params)
        self.inputs = [fmu.vr[n] for n in channels.position_names]
        self.outputs = [fmu.vr[n] for n in outputs]
        self.raw = raw

    def run(self, times, positions) -> tuple[float, np.ndarray]:
        """Wall time [s] of the steps along ``positions`` (standard timing), the outputs
        after each step."""
        slave = self.instance.slave
        rows = positions.tolist()
        n_out = len(self.outputs)
        got = []
        if self.raw:
            from ctypes import c_double, c_uint
            f = slave._functions
            set_real, do_step, get_real = f["fmi2SetReal"], f["fmi2DoStep"], f["fmi2GetReal"]
            c = slave.component
            vr_in = (c_uint * len(self.inputs))(*self.inputs)
            vr_out = (c_uint * n_out)(*self.outputs)
            value_in, value_out = (c_double * len(self.inputs))(), (c_double * n_out)()
            n_in = len(self.inputs)
            start = CLOCK[0]()
            for k in range(1, len(times)):
                value_in[:] = rows[k - 1]
                set_real(c, vr_in, n_in, value_in)
                if do_step(c, times[k - 1], times[k] - times[k - 1], 1):
                    raise RuntimeError("doStep failed")
                get_real(c, vr_out, n_out, value_out)
                got.append(value_out[:])
            return CLOCK[0]() - start, np.array(got)
        set_real, do_step, get_real = slave.setReal, slave.doStep, slave.getReal
        vr_in, vr_out = self.inputs, self.outputs
        start = CLOCK[0]()
        for k in range(1, len(times)):
            set_real(vr_in, rows[k - 1])
            do_step(times[k - 1], times[k] - times[k - 1])
            got.append(get_real(vr_out))
        return CLOCK[0]() - start, np.array(got)

    def close(self) -> None:
        self.instance.close()


#: What a floater's master reads of the line: the fairlead force and the tension.
FEW = ("fairlead_fx", "fairlead_fy", "fairlead_fz", "fairlead_tension")


def per_step(fmu: FmuFile, times, positions, outputs, raw=False, repeat=3,
             channels=LINE_CHANNELS, **params) -> tuple[float, np.ndarray]:
    """Best wall time [s] per doStep of ``repeat`` fresh runs of :class:`MasterLoop`."""
    best, got = np.inf, None
    for _ in range(repeat):
        loop = MasterLoop(fmu, outputs, raw, channels, **params)
        try:
            wall, got = loop.run(times, positions)
        finally:
            loop.close()
        best = min(best, wall / (len(times) - 1))
    return best, got


def best_of(fun, repeat: int) -> tuple[float, object]:
    best, value = np.inf, None
    for _ in range(repeat):
        t0 = CLOCK[0]()
        value = fun()
        best = min(best, CLOCK[0]() - t0)
    return best, value


def breakdown(fmu, floor, config, times, positions, dt_max, repeat,
              outputs=OUTPUTS, channels=LINE_CHANNELS,
              engine_of=lambda package: package.fmu.line.LineEngine) -> dict:
    """Seconds per doStep: the whole (fmpy's setReal/doStep/getReal of ``outputs``), the
    solver inside it (the bundled engine's ``advance``; ``engine_of(package)`` its class),
    the floor's same loop, and the glue (the rest).

    The whole is timed in a run of its own, without the solver's clock: a clock call costs
    about 1 us with ``--cpu`` (a system call), and the clock's wrapper adds 2-3 us per
    doStep, which the glue would otherwise carry. The solver comes from a second run, less
    what the clock adds inside its own window (:func:`clock_cost`)."""
    bundled_engine = None
    best = {}
    inside = clock_cost()
    n = len(times) - 1
    for _ in range(repeat):
        loop = MasterLoop(fmu, outputs, False, channels, config=config, dt_max=dt_max)
        if bundled_engine is None:
            bundled_engine = engine_of(fmu.package())
        try:
            wall, got = loop.run(times, positions)
        finally:
            loop.close()
        loop = MasterLoop(fmu, outputs, False, channels, config=config, dt_max=dt_max)
        clock = MethodClock(solver=(bundled_engine, "advance"))
        try:
            with clock:
                loop.run(times, positions)
        finally:
            loop.close()
        if wall / n < best.get("whole", np.inf):
            best.update(whole=wall / n, solver=clock.seconds["solver"] / n - inside,
                        outputs=got)
    best["floor"] = per_step(floor, times, positions, outputs, repeat=repeat,
                             channels=channels)[0]
    best["glue"] = best["whole"] - best["solver"] - best["floor"]
    return best


_CLOCK_COST: dict = {}


def clock_cost() -> float:
    """Seconds a :class:`MethodClock` counts per call of a method that returns at once
    (its own clock calls inside the window; the median of 5 runs of 20000 calls, measured
    once per clock)."""
    if CLOCK[0] not in _CLOCK_COST:
        class Probe:
            def call(self):
                return None

        probe, runs = Probe(), []
        for _ in range(5):
            with MethodClock(probe=(Probe, "call")) as clock:
                for _ in range(20000):
                    probe.call()
            runs.append(clock.seconds["probe"] / 20000)
        _CLOCK_COST[CLOCK[0]] = float(np.median(runs))
    return _CLOCK_COST[CLOCK[0]]


def system_motion(times) -> np.ndarray:
    """Poses (n, 6) of bench_system.py's 6-DOF motion (wave-frequency and slow-drift
    periods mixed, ramped in over 10 s) at ``times``."""
    amplitudes = np.array([5.0, 3.0, 1.5, 0.03, 0.05, 0.04])
    periods = np.array([60.0, 45.0, 12.0, 25.0, 20.0, 70.0])
    s = np.clip(np.asarray(times, float) / 10.0, 0.0, 1.0)[:, None]
    ramp = 3 * s**2 - 2 * s**3
    return amplitudes * ramp * np.sin(2 * np.pi / periods * np.asarray(times)[:, None])


def system_rows(tmp: Path, repeat: int, duration: float = 60.0) -> None:
    """MooringSystem.fmu (oc4-semi, 3 x 20 segments) at 0.1 s steps: direct (the FMU's
    engine and input path without the FMU) against fmpy, with the floor of its variables."""
    from moorline.fmu.host import engine_reference
    from moorline.fmu.system import system_engine

    fmu = FmuFile.open(build_fmu.build_system("oc4-semi", tmp / "system"))
    floor = build_floor(fmu, tmp / "system")
    engine = system_engine(3)
    outputs = engine.channels.output_names
    few = tuple(f"{q}_{a}" for q in ("force", "moment") for a in "xyz")
    times = 0.1 * np.arange(int(round(duration / 0.1)) + 1)
    poses = system_motion(times)
    wall_d, ref = best_of(lambda: engine_reference(engine, "oc4-semi", times, poses)[1:],
                          repeat)
    n = len(times) - 1
    print(f"\nMooringSystem.fmu, oc4-semi (3 x 20 segments), 6-DOF motion, {duration:g} s at "
          f"0.1 s steps, best of {repeat}; {len(outputs)} outputs, a floater reads {len(few)}")
    print(f"  direct (engine and input path, no FMU): RTF {duration / wall_d:7.1f} "
          f"({wall_d / n * 1e6:6.1f} us per step)")
    for label, names in ((f"all {len(outputs)} outputs", outputs),
                         (f"force and moment ({len(few)})", few)):
        cost, got = per_step(fmu, times, poses, names, repeat=repeat,
                             channels=engine.channels, config="oc4-semi")
        base = per_step(floor, times, poses, names, repeat=repeat,
                        channels=engine.channels)[0]
        index = [outputs.index(name) for name in names]
        error = np.max(np.abs(got - ref[:, index]) / np.max(np.abs(ref[:, index]), axis=0))
        print(f"  fmpy, getReal of {label:26s}: RTF {0.1 / cost:7.1f} ({cost * 1e6:6.1f} us "
              f"per doStep, floor {base * 1e6:5.1f} us, direct + floor "
              f"{(wall_d / n + base) * 1e6:6.1f} us); largest difference {error:.1e}")


def compare(baseline: Path, args, rounds: int = 7) -> None:
    """Per doStep at 0.1 s (whole, floor, solver, glue), this tree's FMU against one
    bundling ``baseline``, runs alternated: each column's median over ``rounds``, and the
    fastest round (the one of least whole, all its columns: they add up, and a shared
    machine only ever adds time); with ``--system`` the same for MooringSystem.fmu on
    oc4-semi (bench_system's motion, 30 s), all outputs read and force and moment only."""
    x0 = load_config(args.config).fairlead
    times = 0.1 * np.arange(int(round(args.duration / 0.1)) + 1)
    positions = fairlead_positions(Surge(args.amplitude, args.period), x0, times)
    with tempfile.TemporaryDirectory() as tmp:
        fmus = {"baseline": FmuFile.open(build_fmu.build("xiong2016-A", Path(tmp) / "old",
                                                         package=baseline)),
                "this tree": FmuFile.open(build_fmu.build("xiong2016-A", Path(tmp) / "new"))}
        floor = build_floor(fmus["this tree"], Path(tmp))
        print(f"the whole timed without the solver's clock; the clock's cost inside its "
              f"window, {clock_cost() * 1e6:.2f} us per call, taken off the solver")
        for label, names in ((f"all {len(OUTPUTS)} outputs", OUTPUTS),
                             (f"the {len(FEW)} a floater reads", FEW)):
            print(f"\n{args.config}, {args.duration:g} s at 0.1 s steps, {rounds} rounds "
                  f"alternated, {label} read; load average {os.getloadavg()[0]:.2f}")
            _compare_rows(fmus, rounds, lambda fmu, names=names: breakdown(
                fmu, floor, args.config, times, positions, args.dt_max, 1, names))
        if args.system:
            from moorline.fmu.system import system_engine
            channels = system_engine(3).channels
            fmus = {"baseline": FmuFile.open(build_fmu.build_system(
                        "oc4-semi", Path(tmp) / "sys_old", package=baseline)),
                    "this tree": FmuFile.open(build_fmu.build_system(
                        "oc4-semi", Path(tmp) / "sys_new"))}
            floor = build_floor(fmus["this tree"], Path(tmp) / "sys_new")
            times = 0.1 * np.arange(301)
            poses = system_motion(times)
            few = tuple(f"{q}_{a}" for q in ("force", "moment") for a in "xyz")
            for label, names in ((f"all {len(channels.output_names)} outputs",
                                  channels.output_names), ("force and moment", few)):
                print(f"\nMooringSystem.fmu, oc4-semi, 30 s at 0.1 s steps, {label} read; "
                      f"load average {os.getloadavg()[0]:.2f}")
                _compare_rows(fmus, rounds, lambda fmu, names=names: breakdown(
                    fmu, floor, "oc4-semi", times, poses, args.dt_max, 1, names, channels,
                    lambda package: package.fmu.system._SystemEngine))


def _compare_rows(fmus: dict, rounds: int, cost_of) -> None:
    """The rounds of :func:`compare` for ``fmus`` (name -> FmuFile), ``cost_of(fmu)`` one
    :func:`breakdown`; printed with whether the outputs were bit-identical."""
    rows = {name: [] for name in fmus}
    outputs = {}
    for _ in range(rounds):
        for name, fmu in fmus.items():
            cost = cost_of(fmu)
            rows[name].append([cost[k] for k in ("whole", "floor", "solver", "glue")])
            outputs[name] = cost["outputs"]
    print(f"{'':>10} {'':>6} {'RTF':>7} {'whole':>9} {'floor':>9} {'solver':>9} "
          f"{'glue':>9}")
    for name, values in rows.items():
        values = np.array(values)
        for label, row in (("median", np.median(values, axis=0)),
                           ("best", values[np.argmin(values[:, 0])])):
            whole, base, solver, glue = row * 1e6
            print(f"{name:>10} {label:>6} {0.1e6 / whole:7.1f} {whole:6.1f} us "
                  f"{base:6.1f} us {solver:6.1f} us {glue:6.1f} us")
    first, *others = outputs.values()
    same = all(np.array_equal(first, other) for other in others)
    print(f"outputs {'bit-identical' if same else 'DIFFERENT'}; load average "
          f"{os.getloadavg()[0]:.2f}")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--config", default="xiong2016-A")
    parser.add_argument("--amplitude", type=float, default=6.0)
    parser.add_argument("--period", type=float, default=10.0)
    parser.add_argument("--duration", type=float, default=20.0, help="simulated [s]")
    parser.add_argument("--dt-max", type=float, default=DEFAULT_DT_MAX,
                        help="internal step [s] (default: the solver's, %(default)g)")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--system", action="store_true",
                        help="also MooringSystem.fmu on oc4-semi against its direct run")
    parser.add_argument("--baseline", metavar="PACKAGE",
                        help="only compare, rounds interleaved, the doStep of this FMU with "
                             "that of an FMU bundling another moorline package folder "
                             "(e.g. an older checkout's moorline/); MooringSystem.fmu's too "
                             "with --system")
    parser.add_argument("--rounds", type=int, default=7,
                        help="rounds of each FMU with --baseline (default %(default)s)")
    parser.add_argument("--cpu", action="store_true",
                        help="time by the process's CPU time instead of the wall clock")
    args = parser.parse_args(argv)
    if args.cpu:
        CLOCK[0] = time.process_time
        print("times are the process's CPU time (--cpu)")
    if args.baseline:
        return compare(Path(args.baseline), args, args.rounds)

    x0 = load_config(args.config).fairlead
    surge = Surge(args.amplitude, args.period)
    us = 1e6
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        fmu = FmuFile.open(build_fmu.build("xiong2016-A", tmp))
        floor = build_floor(fmu, Path(tmp))
        print(f"FMUs built and extracted in {time.perf_counter() - t0:.1f} s; "
              f"load average {os.getloadavg()[0]:.2f}")

        times = 0.1 * np.arange(2001)
        positions = fairlead_positions(surge, x0, times)
        print(f"\nThe floor: MoorlineFloor.fmu ({len(fmu.md.modelVariables)} variables, no "
              f"model), {len(times) - 1} doSteps, best of {args.repeat}, per doStep:")
        for label, outputs, raw in (
                (f"fmpy setReal(3), doStep, getReal({len(OUTPUTS)})", OUTPUTS, False),
                (f"fmpy setReal(3), doStep, getReal({len(FEW)})", FEW, False),
                (f"C calls, preallocated ctypes arrays, getReal({len(OUTPUTS)})", OUTPUTS,
                 True),
                (f"C calls, preallocated ctypes arrays, getReal({len(FEW)})", FEW, True)):
            cost = per_step(floor, times, positions, outputs, raw, args.repeat)[0]
            print(f"  {label:58s} {cost * us:6.1f} us")

        print(f"\n{args.config}, a = {args.amplitude:g} m, T = {args.period:g} s, "
              f"{args.duration:g} s simulated, dt_max {args.dt_max:g} s, best of {args.repeat}; "
              f"per doStep: whole = floor + solver (LineSimulator.advance) + glue (the "
              f"whole timed without the solver's clock, whose cost inside its window, "
              f"{clock_cost() * 1e6:.2f} us, is taken off the solver)")
        print(f"{'step [s]':>8} {'doSteps':>8} {'direct RTF':>11} {'FMU RTF':>8} "
              f"{'whole':>8} {'floor':>8} {'solver':>8} {'glue':>8} {'max |dT|/T':>11}")
        for step in (0.01, 0.05, 0.1):
            times = step * np.arange(int(round(args.duration / step)) + 1)
            positions = fairlead_positions(surge, x0, times)
            wall_d, ref = best_of(lambda: path_reference(args.config, times, positions,
                                                         dt_max=args.dt_max)[1:],
                                  args.repeat)
            cost = breakdown(fmu, floor, args.config, times, positions, args.dt_max,
                             args.repeat)
            n = len(times) - 1
            error = np.max(np.abs(cost["outputs"][:, TENSION] / ref[:, TENSION] - 1.0))
            print(f"{step:8.2f} {n:8d} {args.duration / wall_d:11.1f} "
                  f"{step / cost['whole']:8.1f} {cost['whole'] * us:5.1f} us "
                  f"{cost['floor'] * us:5.1f} us {cost['solver'] * us:5.1f} us "
                  f"{cost['glue'] * us:5.1f} us {error:11.1e}")
            if step == 0.1:
                few = breakdown(fmu, floor, args.config, times, positions, args.dt_max,
                                args.repeat, FEW)
        print(f"    0.10 reading only {', '.join(FEW)}: {few['whole'] * us:5.1f} us per "
              f"doStep (RTF {0.1 / few['whole']:.1f}): floor {few['floor'] * us:4.1f} us, "
              f"solver {few['solver'] * us:5.1f} us, glue {few['glue'] * us:5.1f} us")
        if args.system:
            system_rows(Path(tmp), args.repeat)
    print(f"load average {os.getloadavg()[0]:.2f}")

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
