"""``moorline system static | stiffness | offset | simulate``: the mooring system commands.

Registered under :mod:`moorline.cli` by :func:`add_parser`; errors are reported there
(a configuration error: one line, exit status 2). SI units on input (poses in m and rad)
and in JSON; kN, kN m and degrees only in the printed tables.
"""
from __future__ import annotations

import argparse
import json
import math

import numpy as np

from .motions import MOTION_DOFS

KN = 1e3
_CONFIG_HELP = ("a bundled system (oc4-semi, oc4-semi-moordyn, xiong2016-3line), a system "
                ".toml or a MoorDyn deck with a Coupled body")
#: ``--dof`` names and the pose component each moves.
DOF_NAMES = MOTION_DOFS


def _load(args):
    from .config import load_system
    return load_system(args.config)


def _pose(system, args) -> np.ndarray:
    return system.neutral_pose.copy() if args.pose is None else np.array(args.pose, float)


def _cmd_static(args: argparse.Namespace) -> int:
    from .statics import SystemStatics

    system = _load(args)
    result = SystemStatics(system).solve(_pose(system, args))
    if args.json:
        print(json.dumps({"system": system.name, **result.to_dict(body_axes=args.body_axes)}))
        return 0
    _print_loads(system.name, result)
    return 0


def _print_loads(name: str, result) -> None:
    p = result.pose
    print(f"{name}: pose x y z = ({p[0]:g}, {p[1]:g}, {p[2]:g}) m, roll pitch yaw = "
          f"({math.degrees(p[3]):g}, {math.degrees(p[4]):g}, {math.degrees(p[5]):g}) deg "
          f"({result.euler_order})")
    f, m = result.force / KN + 0.0, result.moment / KN + 0.0
    print(f"force   kN    {f[0]:12.1f}{f[1]:12.1f}{f[2]:12.1f}")
    print(f"moment  kN m  {m[0]:12.1f}{m[1]:12.1f}{m[2]:12.1f}   (about the reference point)")
    print(f"{'line':<10}{'fairlead kN':>12}{'anchor kN':>11}{'uplift deg':>11}"
          f"{'on seabed m':>12}{'embedded m':>11}  TDP (x, y, z) m")
    for line in result.lines:
        tdp = line.tdp.round(2) + 0.0
        print(f"{line.name:<10}{line.fairlead_tension / KN:12.1f}{line.anchor_tension / KN:11.1f}"
              f"{math.degrees(line.uplift_angle):11.2f}{line.length_on_seabed:12.2f}"
              f"{line.embedded_length:11.2f}  ({tdp[0]:.2f}, {tdp[1]:.2f}, {tdp[2]:.2f})")


def _cmd_stiffness(args: argparse.Namespace) -> int:
    from .statics import DOFS, SystemStatics

    system = _load(args)
    pose = _pose(system, args)
    stiffness = SystemStatics(system).stiffness(pose)
    if args.json:
        print(json.dumps({"system": system.name, "pose": pose.tolist(), "dofs": list(DOFS),
                          "euler_order": system.euler_order,
                          "stiffness": stiffness.tolist()}))
        return 0
    print(f"{system.name}: 6x6 stiffness K = -d(F, M)/d(x, y, z, roll, pitch, yaw) "
          f"({system.euler_order}); rows F [kN], M [kN m]; columns per m, per rad")
    print(f"{'':>8}" + "".join(f"{d:>13}" for d in DOFS))
    shown = np.where(np.abs(stiffness) < 1e-12 * np.max(np.abs(stiffness)), 0.0, stiffness)
    for name, row in zip(DOFS, shown / KN):
        print(f"{name:>8}" + "".join(f"{v + 0.0:13.5g}" for v in row))
    return 0


def _cmd_offset(args: argparse.Namespace) -> int:
    from .statics import SystemStatics

    system = _load(args)
    dofs = tuple(d.strip() for d in args.dofs.split(","))
    result = SystemStatics(system).offset(args.force, args.moment, dofs=dofs)
    if args.json:
        print(json.dumps({"system": system.name, "external_force": list(args.force),
                          "external_moment": list(args.moment), "dofs": list(dofs),
                          **result.to_dict()}))
        return 0
    print(f"{system.name}: equilibrium under F = {[f'{v / KN:g}' for v in args.force]} kN, "
          f"M = {[f'{v / KN:g}' for v in args.moment]} kN m, free DOFs {', '.join(dofs)}")
    _print_loads(system.name, result)
    return 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    from ..errors import ConfigError
    from .motions import harmonic, motion_from_csv
    from .series import SystemSeries, run_motion
    from .simulator import SystemSimulator

    system = _load(args)
    if args.motion:
        path = motion_from_csv(args.motion)
        duration = (path.end if args.periods is None or args.period is None
                    else args.periods * args.period)
        label = f"motion {args.motion}"
    else:
        if args.amplitude is None or args.period is None or args.periods is None:
            raise ConfigError("--dof", args.dof,
                              "needs --amplitude, --period and --periods (or give --motion)")
        path = harmonic(DOF_NAMES[args.dof], args.amplitude, args.period, args.ramp_periods,
                        neutral=system.neutral_pose)
        duration = args.periods * args.period
        label = f"{args.dof} a = {args.amplitude:g}, T = {args.period:g} s"
    from ..runs import SolverOptions
    from ..solver_flags import check_step_control
    check_step_control(args)
    options = SolverOptions(dt_max=args.dt_max or None, adaptive=args.adaptive,
                            rtol=args.rtol)
    sim = SystemSimulator(system, **options.keywords())
    sim.initialise(path(0.0)[0])
    series: SystemSeries = run_motion(sim, path, duration, args.dt)
    if args.csv:
        series.write_csv(args.csv)
    if args.plot:
        from .series import plot_series
        plot_series(series, args.plot, f"{system.name}: {label}")
    if series.failure is not None:
        from ..console import run_stopped
        return run_stopped(series.failure_time, series.failure, args.csv)
    window = args.period if args.period else duration
    stats = {**series.stats(window), "real_time_factor": series.real_time_factor,
             "solver": vars(sim.stats)}
    if args.json:
        print(json.dumps({"system": system.name, **stats}))
        return 0
    print(f"{system.name}: {label}, {duration:g} s; statistics over the last {window:g} s")
    print(f"{'':<28}{'max':>12}{'min':>12}{'mean':>12}")
    for key, values in stats["lines"].items():
        print(f"{key:<28}" + "".join(f"{values[s] / KN:12.1f}" for s in ("max", "min", "mean"))
              + "  kN")
    for key in ("force", "moment"):
        for axis, values in zip("xyz", stats[key]):
            unit = "kN" if key == "force" else "kN m"
            print(f"{key + ' ' + axis:<28}" + "".join(
                f"{values[s] / KN:12.1f}" for s in ("max", "min", "mean")) + f"  {unit}")
    print(f"real-time factor  {series.real_time_factor:.1f}")
    return 0


def _six(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not finite")
    return value


def add_parser(commands) -> None:
    """Register ``system`` and its subcommands on the main parser's ``commands``."""
    system = commands.add_parser("system", help="the mooring system of a floater: N lines "
                                                "on a 6-DOF vessel")
    sub = system.add_subparsers(dest="system_command", required=True, metavar="COMMAND")

    def with_config(name: str, help_text: str, pose: bool = True):
        parser = sub.add_parser(name, help=help_text)
        parser.add_argument("config", metavar="CONFIG", help=_CONFIG_HELP)
        if pose:
            parser.add_argument("--pose", nargs=6, type=_six,
                                metavar=("X", "Y", "Z", "ROLL", "PITCH", "YAW"),
                                help="pose of the reference point [m, m, m, rad, rad, rad] "
                                     "(default the configuration's neutral pose)")
        parser.add_argument("--json", action="store_true",
                            help="print one JSON object (SI units)")
        return parser

    static = with_config("static", "force and moment on the vessel, per-line tensions, TDP")
    static.add_argument("--body-axes", action="store_true",
                        help="with --json: also body_force and body_moment in body axes")
    static.set_defaults(func=_cmd_static)
    with_config("stiffness", "the analytic 6x6 stiffness at a pose").set_defaults(
        func=_cmd_stiffness)

    offset = with_config("offset", "equilibrium offset under a steady external load",
                         pose=False)
    offset.add_argument("--force", nargs=3, type=_six, required=True,
                        metavar=("FX", "FY", "FZ"), help="external force [N], global axes")
    offset.add_argument("--moment", nargs=3, type=_six, default=[0.0, 0.0, 0.0],
                        metavar=("MX", "MY", "MZ"),
                        help="external moment about the reference point [N m]")
    offset.add_argument("--dofs", default="x,y,yaw",
                        help="degrees of freedom to solve, comma-separated (default x,y,yaw: "
                             "the others are held, as a hull's hydrostatics would)")
    offset.set_defaults(func=_cmd_offset)

    simulate = with_config("simulate", "dynamics under a prescribed vessel motion",
                           pose=False)
    motion = simulate.add_mutually_exclusive_group(required=True)
    motion.add_argument("--motion", metavar="FILE.csv",
                        help="pose time series: header time,x,y,z,roll,pitch,yaw (SI)")
    motion.add_argument("--dof", choices=tuple(DOF_NAMES),
                        help="a harmonic motion of one DOF about the neutral pose")
    simulate.add_argument("--amplitude", type=_six, metavar="A", help="[m] or [rad]")
    simulate.add_argument("--period", type=_six, metavar="T", help="[s]")
    simulate.add_argument("--periods", type=_six, metavar="N", help="duration in periods "
                          "(with --motion: default to the file's end)")
    simulate.add_argument("--ramp-periods", type=_six, default=1.0, metavar="R",
                          help="periods of the smooth amplitude ramp (default 1)")
    simulate.add_argument("--dt", type=_six, default=0.1, metavar="DT",
                          help="output step [s] (default 0.1)")
    simulate.add_argument("--dt-max", type=_six, default=None, metavar="S",
                          help="longest internal step [s] (default the solver's)")
    from ..solver_flags import add_step_control
    add_step_control(simulate)
    simulate.add_argument("--csv", metavar="FILE", help="write the time series (SI units)")
    simulate.add_argument("--plot", metavar="FILE.png", help="draw force and tensions")
    simulate.set_defaults(func=_cmd_simulate)
