"""Demo: build MooringLine.fmu and run it through fmpy on the paper's wave-frequency surge.

    python examples/fmu_demo.py [--config xiong2016-A] [--amplitude 6] [--period 10]
                           [--periods 5] [--step 0.1] [--dt-max S] [--fmu FILE]
                           [--out build/demo]

The fairlead is forced as in Section 5.2 of Xiong, Yang & Zhao (2016),
x(t) = x0 + r(t) a sin(2 pi t / T) with the one-period smooth ramp of
``moorline.motions.Surge``, and the FMU is stepped by fmpy at fixed communication steps
with the FMI standard input timing (the position at the start of each step).
Prints the statistics over the last period as ``moorline simulate`` does, and writes the time
series ``fmu_demo.csv`` (moorline's columns, SI units) and the Fig. 14/15 panels
``fmu_demo.png`` into ``--out``. A step the FMU discards (solver failure) ends the run early;
what was computed is kept, and the exit status is 1.
"""
from __future__ import annotations

import argparse
import importlib.util
import sys
from pathlib import Path

import numpy as np

from moorline.fmu.host import FmuFile, run_series
from moorline.io.config import load_config
from moorline.plots import plot_time_series
from moorline.motions import Surge
from moorline.runs import stats_table

ROOT = Path(__file__).resolve().parents[1]

#: Section 5.2 of the paper, 6 m / 10 s surge, Case A.
PAPER_CASE_A = {"max fairlead tension": "5604.3 kN", "TDP x": "6.7 to 15.4 m"}


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--config", default="xiong2016-A")
    parser.add_argument("--amplitude", type=float, default=6.0, help="[m]")
    parser.add_argument("--period", type=float, default=10.0, help="[s]")
    parser.add_argument("--periods", type=float, default=5.0, help="run length in periods")
    parser.add_argument("--step", type=float, default=0.1, help="communication step [s]")
    parser.add_argument("--dt-max", type=float,
                        help="internal step [s] (default: the FMU's, the solver's default)")
    parser.add_argument("--fmu", help="an FMU already built (default: build one into --out)")
    parser.add_argument("--out", default="build/demo", help="output folder")
    return parser.parse_args(argv)


def open_fmu(path: str | None, out: Path) -> FmuFile:
    """The FMU at ``path``, or one built into ``out``."""
    if path:
        return FmuFile.open(path)
    spec = importlib.util.spec_from_file_location("build_fmu", ROOT / "build_fmu.py")
    build_fmu = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(build_fmu)
    built = build_fmu.build("xiong2016-A", out)
    print(f"built {built}")
    return FmuFile.open(built)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fmu = open_fmu(args.fmu, out)
    params = {"config": args.config}
    if args.dt_max is not None:
        params["dt_max"] = args.dt_max
    times = args.step * np.arange(int(round(args.periods * args.period / args.step)) + 1)
    path = Surge(args.amplitude, args.period).path(load_config(args.config).fairlead)
    positions = np.array([path(float(t))[0] for t in times])
    series, error = run_series(fmu, times, positions, **params)

    title = f"{args.config}: a = {args.amplitude:g} m, T = {args.period:g} s (FMU)"
    dt_max = float(params.get("dt_max", fmu.start("dt_max")))
    print(f"\n{title}, steps {args.step:g} s, dt_max {dt_max:g} s: "
          f"{series.rows[-1][0]:g} s simulated; statistics over the last period")
    if error:
        print(f"stopped early: {error}")
    print(stats_table({**series.last_period_stats(args.period),
                       "real_time_factor": series.real_time_factor}))
    if args.config == "xiong2016-A" and (args.amplitude, args.period) == (6.0, 10.0):
        print("paper (Case A): " + ", ".join(f"{k} {v}" for k, v in PAPER_CASE_A.items()))

    csv, png = out / "fmu_demo.csv", out / "fmu_demo.png"
    series.write_csv(csv)
    try:
        plot_time_series(series, png, title)
    except ImportError:
        png = None
        print("no plot: matplotlib is not installed (pip install moorline[plots])")
    print(f"\nwrote {csv}" + (f" and {png}" if png else ""))
    return 1 if error else 0


if __name__ == "__main__":
    from moorline.fmu.process_exit import exit_process
    exit_process(main())      # pythonfmu's exit-time bug: moorline.fmu.process_exit
