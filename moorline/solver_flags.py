"""The command line's solver flags, shared by ``moorline simulate`` and ``moorline system
simulate``: ``--adaptive`` / ``--fixed`` (error-controlled or equal internal steps,
:mod:`moorline.dynamics.control`) and ``--rtol``."""
from __future__ import annotations

import argparse

from .errors import ConfigError


def adaptive(args: argparse.Namespace) -> bool:
    """Whether the run's internal steps are error-controlled (--adaptive / --fixed, else the
    solver's default)."""
    from .dynamics.simulator import DEFAULT_ADAPTIVE
    return DEFAULT_ADAPTIVE if args.adaptive is None else args.adaptive


def check_step_control(args: argparse.Namespace) -> None:
    """--rtol: a number in (0, 1), and only where the steps are error-controlled."""
    import math

    if args.rtol is None:
        return
    if not (math.isfinite(args.rtol) and 0.0 < args.rtol < 1.0):
        raise ConfigError("--rtol", args.rtol, "must be a number in (0, 1)")
    if not adaptive(args):
        raise ConfigError("--rtol", args.rtol, "applies to error-controlled steps only "
                                               "(give --adaptive, not --fixed)")


def add_step_control(parser: argparse.ArgumentParser) -> None:
    """The options --adaptive / --fixed and --rtol of a command that runs the dynamics."""
    from .dynamics.control import DEFAULT_RTOL
    from .dynamics.simulator import DEFAULT_ADAPTIVE

    steps = parser.add_mutually_exclusive_group()
    steps.add_argument("--adaptive", dest="adaptive", action="store_true", default=None,
                       help="internal steps chosen by local error control, none longer than "
                            "--dt-max" + (" (the default)" if DEFAULT_ADAPTIVE else ""))
    steps.add_argument("--fixed", dest="adaptive", action="store_false",
                       help="equal internal steps of at most --dt-max"
                            + ("" if DEFAULT_ADAPTIVE else " (the default)"))
    parser.add_argument("--rtol", type=float, default=None, metavar="R",
                        help=f"relative tolerance of the error control (default "
                             f"{DEFAULT_RTOL:g}; with --adaptive)")
