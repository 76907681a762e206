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
from .solver_flags import adaptive, add_step_control, check_step_control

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


#: Fewest samples of the last period the statistics are computed from.
MIN_SAMPLES_PER_PERIOD = 20
#: Extensions matplotlib writes (checked before a run, not after it).
PLOT_FORMATS = (".png", ".pdf", ".svg", ".jpg", ".jpeg", ".eps", ".ps", ".tif", ".tiff",
                ".webp")


class _Interrupted(ConvergenceError):
    """Ctrl-C during a run: the run stops at the next output step like a solver failure,
    so that what was computed is kept."""

    def __init__(self, time: float | None = None):
        super().__init__("interrupted (Ctrl-C)", iterations=0, residual=0.0, time=time)


def _cmd_simulate(args: argparse.Namespace) -> int:
    import signal

    from .io import load_config
    from .motions import Surge
    from .runs import LoadCase, SolverOptions, run_case, stats_table

    _check_run_options(args)
    model = load_config(args.config)
    case = LoadCase(line=model, motion=Surge(args.amplitude, args.period, args.ramp_periods),
                    duration=args.periods * args.period, output_dt=args.output_dt,
                    solver=SolverOptions(dt_max=args.dt_max, adaptive=args.adaptive,
                                         rtol=args.rtol))
    interrupted = []

    def on_sigint(signum, frame):
        interrupted.append(True)
        signal.signal(signal.SIGINT, signal.default_int_handler)   # a second one: at once

    previous = signal.signal(signal.SIGINT, on_sigint)
    try:
        with _progress(case.steps, enabled=not args.json and sys.stderr.isatty()) as bar:
            def advance(count: int) -> None:
                if interrupted:
                    raise _Interrupted()
                if bar is not None:
                    bar(count)

            result = run_case(case, progress=advance)
    finally:
        signal.signal(signal.SIGINT, previous)
    series = result.series
    if args.csv:
        series.write_csv(args.csv)
    if isinstance(series.failure, _Interrupted):
        return _fail(f"interrupted at t = {series.rows[-1][0]:.6g} s"
                     + (f" (CSV written up to there: {args.csv})" if args.csv else ""), 130)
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


def _check_run_options(args: argparse.Namespace) -> None:
    """What can be checked before a run: numbers, the statistics' samples, the files."""
    import math

    for name in ("amplitude", "period", "periods", "ramp_periods", "output_dt", "dt_max"):
        value = getattr(args, name)
        if value is not None and not math.isfinite(value):
            raise ConfigError(f"--{name.replace('_', '-')}", value, "must be a finite number")
    for name in ("period", "output_dt"):
        if not getattr(args, name) > 0:
            raise ConfigError(f"--{name.replace('_', '-')}", getattr(args, name), "must be > 0 s")
    if args.dt_max is not None and not args.dt_max > 0:
        raise ConfigError("--dt-max", args.dt_max, "must be > 0 s")
    check_step_control(args)
    if not args.periods >= 1:
        raise ConfigError("--periods", args.periods, "must be >= 1: the statistics are over "
                                                     "the last whole period")
    samples = args.period / args.output_dt
    if samples < MIN_SAMPLES_PER_PERIOD - 1e-9:
        raise ConfigError("--output-dt", args.output_dt,
                          f"gives {samples:.3g} samples per period of {args.period:g} s; at "
                          f"least {MIN_SAMPLES_PER_PERIOD} are needed for the statistics "
                          f"(--output-dt <= {args.period / MIN_SAMPLES_PER_PERIOD:g} s)")
    if args.dt_max is not None and not adaptive(args):
        ratio = args.output_dt / args.dt_max
        if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6 * ratio:
            raise ConfigError("--output-dt", args.output_dt,
                              f"must be a whole multiple of --dt-max ({args.dt_max:g} s), so "
                              f"that the output step does not change the integration")
    if args.csv:
        _check_writable("--csv", args.csv)
    if args.plot:
        from pathlib import Path
        if Path(args.plot).suffix.lower() not in PLOT_FORMATS:
            raise ConfigError("--plot", args.plot,
                              f"must end in one of {', '.join(PLOT_FORMATS)}")
        _check_writable("--plot", args.plot)


def _check_writable(option: str, path: str) -> None:
    """A file that can be written (created empty now if it did not exist)."""
    from pathlib import Path
    target = Path(path)
    if target.is_dir() or not target.parent.is_dir():
        raise ConfigError(option, path, "must be a file in an existing folder")
    existed = target.exists()
    try:
        with open(target, "a"):
            pass
    except OSError as exc:
        raise ConfigError(option, path, f"cannot be written ({exc.strerror})") from None
    if not existed:
        target.unlink()


def _units_hint(args: argparse.Namespace) -> str:
    """For a convergence failure: a line far softer or stiffer than its weight implies
    (an axial stiffness typed in kN, or in mN) is named, with the strain it would take."""
    config = getattr(args, "config", None)
    if not isinstance(config, str):
        return ""
    try:
        from .io import load_config
        model = load_config(config)
        g = model.environment.gravity
        rho = model.environment.water_density
        total = sum(abs(s.masses(rho)[1]) * g * s.length for s in model.sections)
    except Exception:  # noqa: BLE001 - a hint only; the error itself is reported anyway
        return ""
    for i, section in enumerate(model.sections):
        strain = total / section.axial_stiffness      # the whole line's weight on it
        if strain > 0.05:
            return (f"; hint: sections[{i}].axial_stiffness = {section.axial_stiffness:g} N "
                    f"would stretch {strain:.0%} under the line's own weight "
                    f"({total:.3g} N): axial stiffnesses are in N (typed in kN?)")
        if strain < 1e-9:
            return (f"; hint: sections[{i}].axial_stiffness = {section.axial_stiffness:g} N "
                    f"is stiffer than any rope or chain ({strain:.1e} strain under the "
                    f"line's own weight): axial stiffnesses are in N")
    return ""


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

    if args.spec == "report":                  # moorline sweep report DIR
        from .sweep_report import main as report

        if args.folder is None:
            raise ConfigError("DIR", None, "moorline sweep report DIR: the sweep's --out")
        return report(args.folder, args.plot)
    if args.folder is not None:
        raise ConfigError("sweep", args.folder, "one spec: moorline sweep SPEC --out DIR")
    if args.out is None:
        raise ConfigError("--out", None, "required: the folder of the sweep's results")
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
    simulate.add_argument("--output-dt", "--dt", type=float, default=0.05, metavar="DT",
                          dest="output_dt",
                          help="output step [s] (default 0.05; --dt is a deprecated alias). "
                               "Without --dt-max the internal step is the shorter of the "
                               "solver's default and this")
    simulate.add_argument("--dt-max", type=float, default=None, metavar="S",
                          help="internal (integration) step [s] (default the solver's); "
                               "--output-dt must be a whole multiple of it with --fixed "
                               "steps; with --adaptive the longest step")
    add_step_control(simulate)
    simulate.add_argument("--csv", metavar="FILE", help="write the time series (SI units)")
    simulate.add_argument("--plot", metavar="FILE.png", help="draw the Fig. 14/15 panels")
    simulate.add_argument("--json", action="store_true",
                          help="print the last-period statistics as one JSON object (SI)")
    simulate.set_defaults(func=_cmd_simulate)

    sweep = commands.add_parser("sweep", help="run a load-case sweep (TOML spec) on worker "
                                              "processes; resumable; one results table")
    sweep.add_argument("spec", metavar="SPEC.toml", help="the sweep spec (a line or a "
                       "mooring system; schema in moorline/sweep/__init__.py), or 'report' to "
                       "draw and list the worst cases of a finished sweep")
    sweep.add_argument("folder", nargs="?", metavar="DIR", help="with 'report': the --out "
                       "folder of a sweep")
    sweep.add_argument("--out", metavar="DIR", help="folder for cases/*.json and results.csv")
    sweep.add_argument("--plot", metavar="FILE.png", help="with 'report': the figure "
                       "(default DIR/report.png)")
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
    except KeyboardInterrupt:
        return _fail("interrupted (Ctrl-C)", 130)
    except ConfigError as exc:
        return _fail(str(exc), 2)
    except ConvergenceError as exc:
        return _fail(str(exc) + _units_hint(args), 1)
    except ImportError as exc:
        if exc.name != "matplotlib":
            raise
        return _fail(str(exc), 1)
    except OSError as exc:
        return _fail(str(exc), 1)
    except Exception as exc:                # numpy's LinAlgError: a singular Jacobian
        linalg = sys.modules.get("numpy.linalg")
        if linalg is None or not isinstance(exc, (linalg.LinAlgError, ArithmeticError)):
            raise
        return _fail(f"the solver failed: {exc}" + _units_hint(args), 1)
