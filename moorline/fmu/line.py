"""The declarations of MooringLine.fmu: its channels, its parameters and its engine.

:data:`LINE_CHANNELS` is the one table of the line's signals: the FMU's inputs (fairlead
position, optional fairlead velocity) and outputs, and the time-series columns after
``time`` (:data:`moorline.runs.COLUMNS`). :class:`LineEngine` is what the generic
adapter (:mod:`moorline.fmu.adapter`) drives: a :class:`~moorline.dynamics.LineSimulator`
built from the parameters. The FMU class itself is
``fmu_src/moorline_fmu_slave.py``'s ``MooringLine``, a three-line declaration over these.
"""
from __future__ import annotations

from operator import attrgetter

import numpy as np

from .channels import INPUT, Channel, ChannelTable, Parameter


def _fairlead(result):
    return result.positions[-1]


_fairlead_force = attrgetter("fairlead_force")
_anchor_force = attrgetter("anchor_force")
_tdp_position = attrgetter("tdp_position")


_AXES = "xyz"
_GLOBAL = "(global axes; z = 0 at still water, z up)"

# the x, y, z channels of one vector share its read function (component k): read once
LINE_CHANNELS = ChannelTable([
    *(Channel(f"fairlead_{a}", "m", f"fairlead position {a} {_GLOBAL}", INPUT, _fairlead,
              component=k) for k, a in enumerate(_AXES)),
    *(Channel(f"fairlead_v{a}", "m/s", f"fairlead velocity {a} (optional: used when "
              f"connected; otherwise taken from the positions)", INPUT,
              derivative_of=f"fairlead_{a}") for a in _AXES),
    *(Channel(f"fairlead_f{a}", "N", f"force of the line on the fairlead, {a} {_GLOBAL}",
              read=_fairlead_force, component=k) for k, a in enumerate(_AXES)),
    Channel("fairlead_tension", "N", "magnitude of the fairlead force",
            read=attrgetter("fairlead_tension")),
    *(Channel(f"anchor_f{a}", "N", f"force of the line on the padeye, {a} {_GLOBAL}",
              read=_anchor_force, component=k) for k, a in enumerate(_AXES)),
    Channel("anchor_tension", "N", "magnitude of the padeye force",
            read=attrgetter("anchor_tension")),
    Channel("tdp_x", "m", "touchdown point (mudline crossing nearest the fairlead), x",
            read=_tdp_position, component=0, lazy=True),
    Channel("tdp_y", "m", "touchdown point, y", read=_tdp_position, component=1,
            lazy=True),
    Channel("tdp_z", "m", "touchdown point, z (the mudline; the padeye when the line never "
            "touches)", read=_tdp_position, component=2, lazy=True),
    Channel("tdp_tension", "N", "tension of the line at the touchdown point",
            read=attrgetter("tdp_tension"), lazy=True),
])


def solver_parameters(integrator: str = "the integrator") -> tuple[Parameter, ...]:
    """The solver's parameters of both FMUs (``integrator``: whose internal steps, in
    ``dt_max``'s description), their defaults the solver's own (one source of truth):
    ``dt_max``, ``scheme``, ``rho_inf``, ``newton_tolerance`` and the error control's
    ``adaptive`` and ``rtol`` (issue 15)."""
    from ..dynamics.control import DEFAULT_RTOL
    from ..dynamics.simulator import (DEFAULT_ADAPTIVE, DEFAULT_DT_MAX, DEFAULT_RHO_INF,
                                      DEFAULT_SCHEME)
    from ..statics import TOLERANCE

    return (
        Parameter("dt_max", float, f"longest internal time step of {integrator}",
                  float(DEFAULT_DT_MAX), "s"),
        Parameter("scheme", str, "time integration: newmark (average acceleration) or "
                  "generalized-alpha", str(DEFAULT_SCHEME)),
        Parameter("rho_inf", float, "generalized-alpha spectral radius at infinite "
                  "frequency, in [0, 1] (1: no numerical damping)", float(DEFAULT_RHO_INF)),
        Parameter("newton_tolerance", float, "Newton convergence: largest nodal residual "
                  "over the largest segment tension, in (0, 1)", float(TOLERANCE)),
        Parameter("adaptive", bool, "choose the internal steps by local error control "
                  "(rtol; at most dt_max long) instead of equal steps of dt_max",
                  DEFAULT_ADAPTIVE),
        Parameter("rtol", float, "relative tolerance of the error control (used when "
                  "adaptive)", DEFAULT_RTOL),
    )


def line_parameters() -> tuple[Parameter, ...]:
    """The FMU's parameters: the line's config and :func:`solver_parameters`."""
    return (
        Parameter("config", str, "line configuration: a bundled case name (xiong2016-A..D), "
                  "a config file bundled at build time, or a path to a .toml file",
                  "xiong2016-A"),
        *solver_parameters(),
    )


def simulator_options(params: dict) -> dict:
    """The solver keywords of an FMU's parameter values."""
    return {"dt_max": params["dt_max"], "scheme": params["scheme"],
            "rho_inf": params["rho_inf"], "tolerance": params["newton_tolerance"],
            "adaptive": params["adaptive"], "rtol": params["rtol"]}


class LineEngine:
    """One line's solver behind the adapter (see :class:`moorline.fmu.adapter.Engine`).

    Parameters
    ----------
    params : dict  the values of :func:`line_parameters`.
    model : LineModel  the line (resolved from ``params["config"]`` by the adapter).
    """

    channels = LINE_CHANNELS
    parameters = staticmethod(line_parameters)

    def __init__(self, params: dict, model):
        from ..dynamics import LineSimulator

        self.sim = LineSimulator(model, **simulator_options(params))

    @staticmethod
    def load_model(source):
        """The line of a bundled case name or a config file (ConfigError otherwise)."""
        from ..io.config import load_config
        return load_config(source)

    @staticmethod
    def default_inputs(model) -> np.ndarray:
        """The position inputs' start values [m]: the config's fairlead."""
        return np.asarray(model.fairlead, dtype=float).copy()

    @property
    def time(self) -> float:
        return self.sim.state.time

    def initialise(self, positions: np.ndarray, time: float):
        return self.sim.initialise(positions, time=time)

    def advance(self, time: float, positions: np.ndarray, velocities: np.ndarray):
        return self.sim.advance(time, positions, velocity=velocities)

    def retime(self, time: float) -> None:
        state = self.sim.get_state()
        state.time = time
        self.sim.set_state(state)

    def get_state(self):
        return self.sim.get_state()

    def checkpoint(self):
        """The present state, before a step. A LineSimulator's without a copy: its steps
        replace the state object instead of changing it, and a failed one leaves it alone;
        other simulators' (a subclass's) as a copy."""
        present = getattr(self.sim, "state", None)
        return present if present is not None else self.sim.get_state()

    def restore(self, checkpoint) -> None:
        """Back to a :meth:`checkpoint` after a failed step (nothing to do when the failed
        step left the state object in place)."""
        if getattr(self.sim, "state", None) is not checkpoint:
            self.sim.set_state(checkpoint)

    def set_state(self, state):
        return self.sim.set_state(state)

    @staticmethod
    def state_to_bytes(state) -> bytes:
        return state.to_bytes()

    @staticmethod
    def state_from_bytes(data: bytes):
        from ..dynamics import SimulatorState
        return SimulatorState.from_bytes(data)
