"""Command line: ``moorline cases | static | stiffness | simulate | export-moordyn | system | fmu run``.

One ``_cmd_<name>(args)`` function per subcommand, registered in :func:`build_parser`;
heavy imports happen inside the commands. Configuration errors exit with status 2 and
solver convergence failures with status 1, each as one ``moorline: error: ...`` line on
stderr.
"""
from __future__ import annotations

import argparse
import json
import sys
from typing import Sequence

from .console import fail as _fail, progress_bar, run_stopped
from .errors import ConfigError, ConvergenceError

KN = 1e3


def _cmd_cases(args: argparse.Namespace) -> int:
    from .io import bundled_cases

    cases = bundled_cases()
    width = max(len(name) for name, _ in cases)
    for name, description in cases:
        print(f"{name:<{width}}  {description}")
    return 0


def _cmd_static(args: argparse.Namespace) -> int:
    from .io import load_config
    from .statics import solve_static

    model = load_config(args.config)
    result = solve_static(model, args.fairlead)
    if args.plot:
        from .plots import plot_profile
        plot_profile(result, model, args.plot)
    if args.json:
        print(json.dumps({"case": model.name, **result.to_dict()}))
        return 0
    fairlead = result.positions[-1]
    print(f"{model.name}: fairlead at ({fairlead[0]:g}, {fairlead[1]:g}, {fairlead[2]:g}) m")
    print(f"{'':<10}{'Fx kN':>12}{'Fy kN':>12}{'Fz kN':>12}{'total kN':>12}")
    for label, force in (("fairlead", result.fairlead_force), ("anchor", result.anchor_force),
                         ("TDP", result.tdp_force)):
        total = float((force @ force) ** 0.5) / KN
        f = force.round(-2) / KN + 0.0  # + 0.0: no "-0.0" for rounding noise
        print(f"{label:<10}{f[0]:12.1f}{f[1]:12.1f}{f[2]:12.1f}{total:12.1f}")
    tdp = result.tdp_position.round(3) + 0.0
    print(f"TDP position      ({tdp[0]:.3f}, {tdp[1]:.3f}, {tdp[2]:.3f}) m")
    print(f"embedded length   {result.embedded_length:.3f} m "
          f"(unstretched {result.embedded_unstretched_length:.3f} m)")
    print(f"iterations        {result.iterations}, residual {result.residual:.3g} N")
    return 0


def _cmd_stiffness(args: argparse.Namespace) -> int:
    import numpy as np

    from .io import load_config
    from .statics import stiffness_curve

    model = load_config(args.config)
    xs = np.linspace(*args.x)
    results = stiffness_curve(model, xs)
    if args.plot:
        from .plots import plot_stiffness
        plot_stiffness(xs, results, args.plot)
    fairlead = [r.fairlead_tension for r in results]
    anchor = [r.anchor_tension for r in results]
    tdp_x = [float(r.tdp_position[0]) for r in results]
    if args.json:
        print(json.dumps({"case": model.name, "x": xs.tolist(), "fairlead_tension": fairlead,
                          "anchor_tension": anchor, "tdp_x": tdp_x}))
        return 0
    print(f"{'x m':>10}{'fairlead kN':>14}{'anchor kN':>14}{'TDP x m':>10}")
    for row in zip(xs, fairlead, anchor, tdp_x):
        print(f"{row[0]:10.3f}{row[1] / KN:14.1f}{row[2] / KN:14.1f}{row[3]:10.3f}")
    return 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    from .io import load_config
    from .motions import Surge
    from .runs import LoadCase, SolverOptions, run_case, stats_table

    model = load_config(args.config)
    case = LoadCase(line=model, motion=Surge(args.amplitude, args.period, args.ramp_periods),
                    duration=args.periods * args.period, output_dt=args.dt,
                    solver=SolverOptions(dt_max=args.dt_max))
    with _progress(case.steps, enabled=not args.json and sys.stderr.isatty()) as advance:
        result = run_case(case, progress=advance)
    series = result.series
    if args.csv:
        series.write_csv(args.csv)
    if args.plot:
        from .plots import plot_time_series
        plot_time_series(series, args.plot, f"{model.name}: a = {args.amplitude:g} m, "
                                            f"T = {args.period:g} s")
    if not result.ok:
        return run_stopped(series.failure_time, series.failure, args.csv)
    stats = result.summary()
    if args.json:
        print(json.dumps({"case": model.name, **stats}))
        return 0
    print(f"{model.name}: a = {args.amplitude:g} m, T = {args.period:g} s, "
          f"{args.periods:g} periods; statistics over the last period")
    print(stats_table(stats))
    return 0


def _cmd_export_moordyn(args: argparse.Namespace) -> int:
    """Write the case as a MoorDyn deck with its Free points at the static equilibrium (so
    that MoorDyn's initial-condition solver starts near it), or on the chord when the
    statics fail."""
    import warnings

    from .io import load_config
    from .io.moordyn import write_moordyn
    from .statics import solve_static

    model = load_config(args.config)
    try:
        positions = solve_static(model).positions
    except ConvergenceError:
        warnings.warn(f"{model.name}: no static equilibrium; free points written on the "
                      f"chord", stacklevel=2)
        positions = None
    write_moordyn(model, args.out, positions=positions)
    print(f"{model.name}: wrote {args.out}")
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from .sweep import main as sweep

    return sweep(args.spec, args.out, workers=args.workers, scheduler=args.scheduler,
                 resume=args.resume)


class _progress:
    """A tqdm bar on a terminal when tqdm is installed; otherwise nothing."""

    def __init__(self, total: int, enabled: bool):
        self.bar = progress_bar(total, enabled, "step")

    def __enter__(self):
        return self.bar.update if self.bar is not None else None

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.close()


def _x_range(text: str) -> tuple[float, float, int]:
    """Parse ``FROM:TO:N`` into the arguments of ``numpy.linspace``."""
    try:
        start, stop, count = text.split(":")
        parsed = float(start), float(stop), int(count)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected FROM:TO:N, e.g. 190:210:5") from None
    if parsed[2] < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: N must be >= 1")
    return parsed


def build_parser() -> argparse.ArgumentParser:
    """The argument parser, one subparser per ``_cmd_<name>`` function."""
    parser = argparse.ArgumentParser(
        prog="moorline", description="Lumped-mass mooring line with embedded anchor chain "
                                     "(Xiong, Yang & Zhao 2016). Forces in the output are the "
                                     "line's forces on the fairlead/padeye, in the global frame "
                                     "(z = 0 at still water, z up).")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    cases = commands.add_parser("cases", help="list the bundled cases")
    cases.set_defaults(func=_cmd_cases)

    config_help = "a bundled case name (see `moorline cases`), a .toml or a MoorDyn .dat file"
    static = commands.add_parser("static", help="static equilibrium: end forces, TDP")
    static.add_argument("config", metavar="CASE_OR_FILE", help=config_help)
    static.add_argument("--fairlead", nargs=3, type=float, metavar=("X", "Y", "Z"),
                        help="fairlead position [m] (default: the configuration's)")
    static.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    static.add_argument("--plot", metavar="FILE.png", help="draw the line profile")
    static.set_defaults(func=_cmd_static)

    stiffness = commands.add_parser("stiffness", help="tensions vs fairlead x (Fig. 13)")
    stiffness.add_argument("config", metavar="CASE_OR_FILE", help=config_help)
    stiffness.add_argument("--x", type=_x_range, required=True, metavar="FROM:TO:N",
                           help="N fairlead x positions [m] from FROM to TO")
    stiffness.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    stiffness.add_argument("--plot", metavar="FILE.png", help="draw the tension curves")
    stiffness.set_defaults(func=_cmd_stiffness)

    simulate = commands.add_parser(
        "simulate", help="forced surge x(t) = x0 + r(t) a sin(2 pi t/T) (Section 5.2)")
    simulate.add_argument("config", metavar="CASE_OR_FILE", help=config_help)
    simulate.add_argument("--amplitude", type=float, required=True, metavar="A", help="a [m]")
    simulate.add_argument("--period", type=float, required=True, metavar="T", help="T [s]")
    simulate.add_argument("--periods", type=float, required=True, metavar="N",
                          help="duration in periods")
    simulate.add_argument("--ramp-periods", type=float, default=1.0, metavar="R",
                          help="periods of the smooth amplitude ramp r (default 1)")
    simulate.add_argument("--dt", type=float, default=0.05, metavar="DT",
                          help="output step [s] (default 0.05)")
    simulate.add_argument("--dt-max", type=float, default=None, metavar="S",
                          help="longest internal step [s] (default the solver's)")
    simulate.add_argument("--csv", metavar="FILE", help="write the time series (SI units)")
    simulate.add_argument("--plot", metavar="FILE.png", help="draw the Fig. 14/15 panels")
    simulate.add_argument("--json", action="store_true",
                          help="print the last-period statistics as one JSON object (SI)")
    simulate.set_defaults(func=_cmd_simulate)

    sweep = commands.add_parser("sweep", help="run a load-case sweep (TOML spec) on worker "
                                              "processes; resumable; one results table")
    sweep.add_argument("spec", metavar="SPEC.toml", help="the sweep spec (moorline/sweep.py)")
    sweep.add_argument("--out", required=True, metavar="DIR",
                       help="folder for cases/*.json and results.csv")
    where = sweep.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None, metavar="N",
                       help="local Dask worker processes (default one per core; 0: run the "
                            "cases in this process, without Dask)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="an existing Dask scheduler, e.g. tcp://10.0.0.1:8786")
    sweep.add_argument("--resume", action="store_true",
                       help="skip the cases already in DIR/cases")
    sweep.set_defaults(func=_cmd_sweep)

    export = commands.add_parser("export-moordyn", help="write a MoorDyn v2 input file "
                                                        "(soil as extension options MoorDyn ignores)")
    export.add_argument("config", metavar="CASE_OR_FILE", help=config_help)
    export.add_argument("out", metavar="OUT.dat", help="the MoorDyn input file to write")
    export.set_defaults(func=_cmd_export_moordyn)

    from .system.cli import add_parser as add_system_parser   # moorline system ...
    add_system_parser(commands)
    from .fmu.cli import add_parser as add_fmu_parser         # moorline fmu run ...
    add_fmu_parser(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as exc:
        return _fail(str(exc), 2)
    except ConvergenceError as exc:
        return _fail(str(exc), 1)
    except ImportError as exc:
        if exc.name != "matplotlib":
            raise
        return _fail(str(exc), 1)
    except OSError as exc:
        return _fail(str(exc), 1)
