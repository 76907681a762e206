"""Real masters for the FMU tests: fmpy's ``simulate_fmu`` and libcosim on one FMU, along the
paper's 6 m / 10 s surge, usable in the test process or as a script in a fresh one::

    python tests/fmu_masters.py FMU CASE fmpy libcosim fmpy   # prints one JSON object

Each run returns the fairlead tension [N] at the communication points after the start.
"""
from __future__ import annotations

import json
import sys

import numpy as np

STEP = 0.1          # [s]
DURATION = 2.0      # [s]
INPUTS = ("fairlead_x", "fairlead_y", "fairlead_z")


def times() -> np.ndarray:
    return STEP * np.arange(int(round(DURATION / STEP)) + 1)


def positions(case: str) -> np.ndarray:
    """The exact surge positions (n, 3) [m] at :func:`times`."""
    from moorline.io.config import load_config
    from moorline.motions import Surge

    path = Surge(6.0, 10.0).path(load_config(case).fairlead)
    return np.array([path(float(t))[0] for t in times()])


def run_fmpy(fmu: str, case: str) -> list[float]:
    from moorline.fmu.host import simulate

    t, p = times(), positions(case)
    signal = np.zeros(len(t), dtype=[("time", float)] + [(n, float) for n in INPUTS])
    signal["time"] = t
    for k, name in enumerate(INPUTS):
        signal[name] = p[:, k]
    result = simulate(fmu, stop_time=DURATION, step_size=STEP, input=signal,
                      start_values={"config": case}, output=["fairlead_tension"])
    return [float(v) for v in result["fairlead_tension"][1:]]


def run_libcosim(fmu: str, case: str) -> list[float]:
    """libcosim at fixed steps; an override manipulator sets the fairlead before each step
    to the surge's position at the step's start (the standard timing)."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_step_size(int(round(STEP * 1e9)))
    line = execution.add_local_slave(CosimLocalSlave(fmu_path=str(fmu), instance_name="line"))
    vr = {v.name.decode(): v.reference for v in execution.slave_variables(line)}
    assert execution.string_initial_value(line, vr["config"], case)
    manipulator = CosimManipulator.create_override()
    execution.add_manipulator(manipulator)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    tension = []
    for position in positions(case)[:-1]:
        manipulator.slave_real_values(line, [vr[n] for n in INPUTS],
                                      [float(v) for v in position])
        if not execution.step():
            raise RuntimeError(f"libcosim step failed: {execution.status()}")
        tension.append(observer.last_real_values(line, [vr["fairlead_tension"]])[0])
    return [float(v) for v in tension]


MASTERS = {"fmpy": run_fmpy, "libcosim": run_libcosim}


def main(argv: list[str]) -> int:
    fmu, case, *masters = argv
    print(json.dumps([MASTERS[m](fmu, case) for m in masters]))
    return 0


if __name__ == "__main__":
    from moorline.fmu.process_exit import exit_process
    exit_process(main(sys.argv[1:]))    # pythonfmu's exit-time bug: moorline.fmu.process_exit
