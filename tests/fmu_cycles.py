"""Instance life cycles for the FMU tests, run as a script in a fresh process::

    python tests/fmu_cycles.py FMU seven      # 7 instances (6 failing init), then exit
    python tests/fmu_cycles.py FMU memory N   # N instantiate/free cycles; prints JSON

``memory`` prints the resident memory [KiB] after 100 and after N cycles (each cycle:
instantiate, initialise, terminate, free, through fmpy's FMU2Slave).
"""
from __future__ import annotations

import gc
import json
import os
import sys

#: Failing initialisations: unknown case, bad scheme, bad dt_max, bad rho_inf, fairlead
#: out of reach, another unknown case.
FAILING = ({"config": "no-such-case"}, {"scheme": "runge-kutta"}, {"dt_max": -1.0},
           {"rho_inf": 2.0}, {"fairlead_x": 1000.0}, {"config": "no-such-case-2"})


def resident_kib() -> float:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1024


def seven(fmu_path: str) -> None:
    from moorline.fmu.host import FmuFile, FmuInstance

    fmu = FmuFile.open(fmu_path)
    lines = [FmuInstance(fmu, "good")]
    lines[0].step(0.0, 0.1, [200.0, 0.0, 0.0])
    lines += [FmuInstance(fmu, f"bad{k}", **params) for k, params in enumerate(FAILING)]
    for line in lines:
        print(line.text()[:100])
        line.close()
    print("done")


def memory(fmu_path: str, cycles: int) -> None:
    from moorline.fmu.host import FmuFile, FmuInstance

    fmu = FmuFile.open(fmu_path)
    marks = {}
    for k in range(1, cycles + 1):
        FmuInstance(fmu, "cycle").close()
        if k in (100, cycles):
            gc.collect()
            marks[k] = resident_kib()
    print(json.dumps({"after_100": marks[100], "after_all": marks[cycles],
                      "cycles": cycles, "sys_path": len(sys.path)}))


if __name__ == "__main__":
    path, mode, *rest = sys.argv[1:]
    if mode == "seven":
        seven(path)
    else:
        memory(path, int(rest[0]))
