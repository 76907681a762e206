"""``moorline fmu run``: run an FMU through fmpy and fail loudly when the FMU stops the run.

Plain ``fmpy.simulate_fmu`` returns the rows up to a run the FMU terminated (a failed
initialisation, a discarded step) without a word; this command exits 1 with the FMU's own
reason on one line, keeping the CSV of what was computed when it got that far.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from ..errors import ConfigError


def add_parser(commands) -> None:
    """Register ``fmu run`` on the command line's subparsers."""
    fmu = commands.add_parser("fmu", help="run an FMU (fmpy) and report the FMU's failures")
    actions = fmu.add_subparsers(dest="fmu_command", required=True, metavar="ACTION")
    run = actions.add_parser("run", help="simulate an FMU with fmpy; exit 1 with the FMU's "
                                         "reason when it stops the run")
    run.add_argument("fmu", metavar="FILE.fmu")
    run.add_argument("--stop-time", type=float, required=True, metavar="T", help="[s]")
    run.add_argument("--step-size", type=float, default=0.1, metavar="H",
                     help="communication step [s] (default 0.1)")
    run.add_argument("--start-time", type=float, default=0.0, metavar="T0", help="[s]")
    run.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                     help="a start value (parameter or input; repeat)")
    run.add_argument("--input", metavar="FILE.csv",
                     help="input signals: a CSV with a header, 'time' first [SI]")
    run.add_argument("--csv", metavar="FILE.csv", help="write the outputs (SI units)")
    run.set_defaults(func=_cmd_fmu_run)


def _start_values(pairs: list[str]) -> dict:
    values = {}
    for pair in pairs:
        name, sep, text = pair.partition("=")
        if not sep or not name:
            raise ConfigError("--set", pair, "expected NAME=VALUE")
        try:
            values[name] = float(text)
        except ValueError:
            values[name] = text
    return values


def _cmd_fmu_run(args: argparse.Namespace) -> int:
    from .host import FmuRunError, simulate

    path = Path(args.fmu)
    if not path.is_file():
        raise ConfigError("FMU", args.fmu, "must be an existing .fmu file")
    for name in ("stop_time", "step_size", "start_time"):
        value = getattr(args, name)
        if not math.isfinite(value):
            raise ConfigError(f"--{name.replace('_', '-')}", value, "must be a finite number")
    if not args.step_size > 0:
        raise ConfigError("--step-size", args.step_size, "must be > 0 s")
    if not args.stop_time > args.start_time:
        raise ConfigError("--stop-time", args.stop_time, "must be later than --start-time")
    if args.csv:
        _check_writable(args.csv)
    signal = _read_input(args.input) if args.input else None
    values = _start_values(args.set)
    from fmpy import read_model_description
    try:
        md = read_model_description(str(path))
    except Exception as exc:  # noqa: BLE001 - fmpy raises bare exceptions for bad files
        raise ConfigError("FMU", args.fmu, f"is not a readable FMU ({exc})") from None
    known = {v.name for v in md.modelVariables}
    unknown = sorted(set(values) - known)
    if unknown:
        raise ConfigError("--set", unknown[0], f"is not a variable of {md.modelName}")
    try:
        result = simulate(path, start_time=args.start_time, stop_time=args.stop_time,
                          step_size=args.step_size, start_values=values, input=signal)
    except FmuRunError as exc:
        print("moorline: error: " + " ".join(str(exc).split()), file=sys.stderr)
        return 1
    if args.csv:
        _write_csv(result, args.csv)
    last = result[-1]
    shown = ", ".join(f"{n} = {last[n]:.6g}" for n in result.dtype.names[1:4])
    print(f"{md.modelName}: {len(result) - 1} steps to t = {last['time']:g} s; {shown}"
          + (f"; wrote {args.csv}" if args.csv else ""))
    return 0


def _check_writable(path: str) -> None:
    target = Path(path)
    if target.is_dir() or not target.parent.is_dir():
        raise ConfigError("--csv", path, "must be a file in an existing folder")
    try:
        with open(target, "a"):
            pass
    except OSError as exc:
        raise ConfigError("--csv", path, f"cannot be written ({exc.strerror})") from None


def _read_input(path: str):
    import numpy as np
    try:
        table = np.genfromtxt(path, delimiter=",", names=True)
    except (OSError, ValueError) as exc:
        raise ConfigError("--input", path, f"is not a readable CSV table ({exc})") from None
    if table.dtype.names is None or table.dtype.names[0] != "time" or table.ndim != 1:
        raise ConfigError("--input", path, "needs a header with 'time' first and two rows "
                                            "or more")
    return table


def _write_csv(result, path: str) -> None:
    import csv
    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(result.dtype.names)
        writer.writerows(result.tolist())
