"""The OC4 semi's free decays three ways: floater and mooring in one process, iterated to
convergence within each step (the monolithic reference); a plain fmpy master loop over
Floater.fmu and MooringSystem.fmu; libcosim (libcosimpy) from an OspSystemStructure.xml.

    python examples/coupled_oc4/coupled.py [--dof surge] [--offset 10] [--duration 330]
        [--step 0.1] [--out DIR]

prints the period and logarithmic decrement of each, and draws the three decay curves
(``decay_<dof>.png``). The floater is ``examples/floater`` with ``oc4.toml``; the mooring
the bundled ``oc4-semi``. The co-simulations exchange values at the communication points
only (Jacobi: both FMUs get the other's outputs at t, then step to t + h; the mooring FMU's
standard input timing extrapolates the pose over the step).
"""
from __future__ import annotations

import argparse
import importlib.util
import math
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
FLOATER_CONFIG = ROOT / "examples" / "floater" / "oc4.toml"
SYSTEM = "oc4-semi"
DOF_INDEX = {"surge": 0, "sway": 1, "heave": 2, "roll": 3, "pitch": 4, "yaw": 5}
POSE = ("x", "y", "z", "roll", "pitch", "yaw")
LOADS = ("force_x", "force_y", "force_z", "moment_x", "moment_y", "moment_z")


def _module(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = sys.modules.get(name)
    if module is None:
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return module


def floater_module():
    """``examples/floater/floater_fmu.py`` (the FMU's slave and the plain model)."""
    return _module("moorline_example_floater", ROOT / "examples" / "floater" / "floater_fmu.py")


@dataclass
class Decay:
    """A decay record: times [s] and the pose (n, 6) [m, rad]."""

    time: np.ndarray
    pose: np.ndarray

    def stats(self, dof: str) -> tuple[float, float]:
        """Mean period [s] and logarithmic decrement per period of the DOF's oscillation,
        from its successive extremes (parabola through each extreme sample and its
        neighbours): period = twice the mean spacing of the extremes, decrement = the mean
        of ln(a_i / a_(i+2)) over the half-swings a_i = |e_i - e_(i+1)| / 2."""
        signal = self.pose[:, DOF_INDEX[dof]]
        times, values = extremes(self.time, signal)
        if len(times) < 4:
            raise ValueError(f"{dof}: only {len(times)} extremes in {self.time[-1]:g} s")
        swings = np.abs(np.diff(values)) / 2
        period = 2 * float(np.mean(np.diff(times)))
        decrement = float(np.mean(np.log(swings[:-2] / swings[2:])))
        return period, decrement


def extremes(t: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Times and values of the local extremes of a sampled signal (parabolic fit)."""
    d = np.diff(x)
    turn = np.flatnonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0) + 1
    times, values = [], []
    for k in turn:
        y0, y1, y2 = x[k - 1], x[k], x[k + 1]
        denom = y0 - 2 * y1 + y2
        s = 0.5 * (y0 - y2) / denom if denom != 0 else 0.0
        h = t[k + 1] - t[k]
        times.append(t[k] + s * h)
        values.append(y1 - 0.25 * (y0 - y2) * s)
    return np.array(times), np.array(values)


def start_pose(dof: str, offset: float) -> np.ndarray:
    pose = np.zeros(6)
    pose[DOF_INDEX[dof]] = offset
    return pose


# ---------------------------------------------------------------- (a) monolithic
def monolithic(dof: str, offset: float, duration: float, step: float, *,
               tolerance: float = 1e-9, max_iterations: int = 20) -> Decay:
    """Floater and mooring advanced together, iterated to convergence within each step:
    the mooring is advanced to the floater's predicted end-of-step pose (from its state at
    the step's start), the floater integrated with the mooring load linear over the step,
    until the end-of-step pose changes by less than ``tolerance`` (m, rad)."""
    from moorline.system import load_system
    from moorline.system.simulator import SystemSimulator

    fl = floater_module()
    model = fl.FloaterModel.load(FLOATER_CONFIG)
    mooring = SystemSimulator(load_system(SYSTEM))
    state = fl.FloaterState(0.0, start_pose(dof, offset), np.zeros(6))
    load = mooring.initialise(state.q).load
    times, poses = [0.0], [state.q.copy()]
    n = int(round(duration / step))
    for k in range(1, n + 1):
        t1 = k * step
        saved = mooring.get_state()
        guess = fl.integrate(model, state, t1, load, load)
        for _ in range(max_iterations):
            mooring.set_state(saved)
            end_load = mooring.advance(t1, guess.q, guess.v).load
            new = fl.integrate(model, state, t1, load, end_load)
            change = float(np.max(np.abs(new.q - guess.q)))
            guess = new
            if change <= tolerance:
                break
        else:
            raise RuntimeError(f"t = {t1:g} s: the coupling iteration did not converge "
                               f"(last change {change:.3g})")
        mooring.set_state(saved)
        load = mooring.advance(t1, guess.q, guess.v).load
        state = guess
        times.append(t1)
        poses.append(state.q.copy())
    return Decay(np.array(times), np.array(poses))


# ---------------------------------------------------------------- FMUs
def build_fmus(out: Path) -> tuple[Path, Path]:
    """Floater.fmu and MooringSystem.fmu (with its OSP model description) in ``out``."""
    builder = _module("moorline_build_fmu", ROOT / "build_fmu.py")
    floater_build = _module("moorline_example_floater_build",
                            ROOT / "examples" / "floater" / "build.py")
    floater = floater_build.build(FLOATER_CONFIG, out)
    system = builder.build_system(SYSTEM, out)
    return Path(floater), Path(system)


def _channels():
    import moorline
    from moorline.fmu.system import system_channels

    return floater_module().make_engine(moorline).channels, system_channels(3)


def fmpy_master(floater_fmu: Path, system_fmu: Path, dof: str, offset: float,
                duration: float, step: float) -> Decay:
    """(b) A plain fmpy master loop: at each communication point each FMU gets the other's
    outputs, then both step (Jacobi); the mooring also gets the floater's rates."""
    from moorline.fmu.host import FmuFile, FmuInstance

    floater_channels, system_channels = _channels()
    pose0 = start_pose(dof, offset)
    floater_file, system_file = FmuFile.open(floater_fmu), FmuFile.open(system_fmu)
    mooring = FmuInstance(system_file, "mooring", inputs=pose0, channels=system_channels)
    load = dict(zip(system_channels.output_names, mooring.outputs()))
    floater = FmuInstance(floater_file, "floater", channels=floater_channels,
                          inputs=[load[name] for name in LOADS],
                          **{f"{name}0": float(v) for name, v in zip(POSE, pose0)})
    rate_refs = [system_file.vr[f"{name}_rate"] for name in POSE]
    times, poses = [0.0], [pose0.copy()]
    try:
        n = int(round(duration / step))
        for k in range(n):
            t = k * step
            out = dict(zip(floater_channels.output_names, floater.outputs()))
            load = dict(zip(system_channels.output_names, mooring.outputs()))
            mooring.slave.setReal(rate_refs, [out[f"{name}_rate"] for name in POSE])
            mooring.step(t, step, [out[name] for name in POSE])
            out = dict(zip(floater_channels.output_names,
                           floater.step(t, step, [load[name] for name in LOADS])))
            times.append(t + step)
            poses.append(np.array([out[name] for name in POSE]))
    finally:
        floater.close()
        mooring.close()
    return Decay(np.array(times), np.array(poses))


def osp_system_structure(floater_fmu: Path, system_fmu: Path, dof: str, offset: float,
                         step: float) -> str:
    """An OspSystemStructure.xml connecting the two FMUs: the pose and rates of the
    floater to the mooring, the mooring's force and moment to the floater."""
    pose0 = start_pose(dof, offset)
    floater_init = "".join(f'<InitialValue variable="{name}0"><Real value="{float(v)!r}"/>'
                           f"</InitialValue>" for name, v in zip(POSE, pose0))
    mooring_init = "".join(f'<InitialValue variable="{name}"><Real value="{float(v)!r}"/>'
                           f"</InitialValue>" for name, v in zip(POSE, pose0))
    pairs = ([("floater", name, "mooring", name) for name in POSE]
             + [("floater", f"{name}_rate", "mooring", f"{name}_rate") for name in POSE]
             + [("mooring", name, "floater", name) for name in LOADS])
    connections = "".join(
        f'<VariableConnection><Variable simulator="{a}" name="{va}"/>'
        f'<Variable simulator="{b}" name="{vb}"/></VariableConnection>'
        for a, va, b, vb in pairs)
    return (
        '<?xml version="1.0" encoding="utf-8" ?>\n'
        '<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure"'
        ' version="0.1">'
        f"<StartTime>0.0</StartTime><BaseStepSize>{step!r}</BaseStepSize>"
        "<Algorithm>fixedStep</Algorithm>"
        "<Simulators>"
        f'<Simulator name="floater" source="{floater_fmu.name}"><InitialValues>'
        f"{floater_init}</InitialValues></Simulator>"
        f'<Simulator name="mooring" source="{system_fmu.name}"><InitialValues>'
        f"{mooring_init}</InitialValues></Simulator>"
        f"</Simulators><Connections>{connections}</Connections></OspSystemStructure>\n")


def libcosim_master(floater_fmu: Path, system_fmu: Path, dof: str, offset: float,
                    duration: float, step: float) -> Decay:
    """(c) libcosim from an OspSystemStructure.xml written beside the FMUs."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    structure = floater_fmu.parent / "OspSystemStructure.xml"
    structure.write_text(osp_system_structure(floater_fmu, system_fmu, dof, offset, step),
                         encoding="utf-8")
    execution = CosimExecution.from_osp_config_file(str(floater_fmu.parent))
    floater = execution.slave_index_from_instance_name("floater")
    vr = {v.name.decode(): v.reference for v in execution.slave_variables(floater)}
    refs = [vr[name] for name in POSE]
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    times, poses = [0.0], [start_pose(dof, offset)]
    n = int(round(duration / step))
    for k in range(n):
        if not execution.step():
            raise RuntimeError(f"libcosim step {k} failed: {execution.status()}")
        times.append((k + 1) * step)
        poses.append(np.array(observer.last_real_values(floater, refs)))
    return Decay(np.array(times), np.array(poses))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--dof", choices=tuple(DOF_INDEX), default="surge")
    parser.add_argument("--offset", type=float, default=10.0, help="[m] or [rad]")
    parser.add_argument("--duration", type=float, default=330.0, help="[s]")
    parser.add_argument("--step", type=float, default=0.1, help="communication step [s]")
    parser.add_argument("--out", default="build/coupled_oc4")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    runs = {"monolithic": monolithic(args.dof, args.offset, args.duration, args.step)}
    with tempfile.TemporaryDirectory() as tmp:
        floater_fmu, system_fmu = build_fmus(Path(tmp))
        runs["fmpy"] = fmpy_master(floater_fmu, system_fmu, args.dof, args.offset,
                                   args.duration, args.step)
        try:
            runs["libcosim"] = libcosim_master(floater_fmu, system_fmu, args.dof, args.offset,
                                               args.duration, args.step)
        except ImportError:
            print("libcosim: libcosimpy not installed")
    for name, run in runs.items():
        period, decrement = run.stats(args.dof)
        print(f"{name:<11} period {period:8.3f} s   log decrement {decrement:.4f}")
    from moorline.plots import _figure
    fig = _figure()
    fig.set_size_inches(8.0, 4.0)
    ax = fig.subplots()
    scale = 1.0 if DOF_INDEX[args.dof] < 3 else 180 / math.pi
    for name, run in runs.items():
        ax.plot(run.time, run.pose[:, DOF_INDEX[args.dof]] * scale, label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{args.dof} [{'m' if scale == 1.0 else 'deg'}]")
    ax.set_title(f"OC4 semi + oc4-semi mooring: {args.dof} decay, step {args.step:g} s")
    ax.legend()
    fig.savefig(out / f"decay_{args.dof}.png", dpi=120)
    print(f"wrote {out / f'decay_{args.dof}.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
