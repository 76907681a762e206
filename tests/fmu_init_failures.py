"""The five causes of a failed FMU initialisation, each run by every master in this one
process (a script for ``tests/test_fmu_failures.py``; stdout is one JSON object)::

    python tests/fmu_init_failures.py FMU KN_CONFIG

For each cause: the reason :func:`moorline.fmu.host.simulate` raises with, the times plain
``fmpy.simulate_fmu`` returned, and whether libcosim's first step succeeded.
"""
from __future__ import annotations

import json
import sys

#: cause -> the FMU's start values (the config path is filled in by :func:`causes`).
CAUSES = {
    "unknown case": {"config": "no-such-case"},
    "bad scheme": {"config": "xiong2016-A", "scheme": "runge-kutta"},
    "bad dt_max": {"config": "xiong2016-A", "dt_max": -1.0},
    "bad rho_inf": {"config": "xiong2016-A", "rho_inf": 2.0},
    "no static solution": {"config": None},        # a line typed with kN stiffnesses
    "fairlead out of reach": {"config": "xiong2016-A", "fairlead_x": 1000.0},
}


def causes(kn_config: str) -> dict:
    return {name: {k: (kn_config if v is None else v) for k, v in values.items()}
            for name, values in CAUSES.items()}


def libcosim_first_step(fmu: str, values: dict) -> bool:
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.FATAL)
    execution = CosimExecution.from_step_size(int(1e8))
    line = execution.add_local_slave(CosimLocalSlave(fmu_path=fmu, instance_name="line"))
    vr = {v.name.decode(): v.reference for v in execution.slave_variables(line)}
    for name, value in values.items():
        if isinstance(value, str):
            execution.string_initial_value(line, vr[name], value)
        else:
            execution.real_initial_value(line, vr[name], float(value))
    return bool(execution.step())


def main(fmu: str, kn_config: str) -> dict:
    from fmpy import simulate_fmu

    from moorline.fmu.host import FmuRunError, simulate

    report = {}
    for name, values in causes(kn_config).items():
        entry = {}
        try:
            simulate(fmu, stop_time=1.0, step_size=0.1, start_values=values)
            entry["reason"] = None
        except FmuRunError as exc:
            entry["reason"], entry["time"] = exc.reason, exc.time
        plain = simulate_fmu(fmu, stop_time=1.0, step_size=0.1, output_interval=0.1,
                             start_values=values, output=["fairlead_tension"])
        entry["plain_times"] = [float(t) for t in plain["time"]]
        entry["libcosim_step"] = libcosim_first_step(fmu, values)
        report[name] = entry
    return report


if __name__ == "__main__":
    from moorline.fmu.process_exit import exit_process
    print(json.dumps(main(*sys.argv[1:])))
    exit_process(0)           # pythonfmu's exit-time bug: moorline.fmu.process_exit
