"""The declarations of MooringSystem.fmu: its channels, its parameters and its engine.

The FMU is the mooring system of a floater (:mod:`moorline.system`): inputs the pose of the
vessel's reference point (x, y, z [m], roll, pitch, yaw [rad], the system's Euler sequence)
and optionally its rates; outputs the force and moment of the lines on the vessel (global
axes, about the reference point) and per line, under FMI structured names
``line[i].<name>`` (i from 1), the fairlead force and tension, the padeye tension, the
anchor uplift angle and the touchdown point. The number of lines is the build's config's:
:func:`system_engine` makes the engine class of n lines (its channel table), and the slave
(``fmu_src/moorline_system_slave.py``) picks it from the config its resources hold
(:func:`engine_for_resources`). A config with another number of lines set as the ``config``
parameter fails the initialisation with its reason.
"""
from __future__ import annotations

import json
from functools import lru_cache
from operator import attrgetter
from pathlib import Path

import numpy as np

from .channels import INPUT, Channel, ChannelTable, Parameter
from .line import LineEngine, simulator_options, solver_parameters

#: The pose inputs: name, unit, description.
POSE = (("x", "m", "surge position of the reference point (global x)"),
        ("y", "m", "sway position of the reference point (global y)"),
        ("z", "m", "heave position of the reference point (global z, 0 at still water)"),
        ("roll", "rad", "roll angle (Euler sequence of the config: zyx, or xyz for a "
                        "MoorDyn deck)"),
        ("pitch", "rad", "pitch angle"),
        ("yaw", "rad", "yaw angle"))
#: Per-line outputs: name, unit, description, the attribute of the line report
#: (:class:`moorline.system.results.LineReport`; ``result.``: of its line result, which the
#: report's properties of the same name give, read without them) and, for a vector, the
#: component.
LINE_OUTPUTS = (
    ("fairlead_fx", "N", "force of the line on the vessel at its fairlead, global x",
     "result.fairlead_force", 0),
    ("fairlead_fy", "N", "... global y", "result.fairlead_force", 1),
    ("fairlead_fz", "N", "... global z", "result.fairlead_force", 2),
    ("fairlead_tension", "N", "magnitude of the fairlead force", "result.fairlead_tension",
     None),
    ("anchor_tension", "N", "magnitude of the force on the padeye", "result.anchor_tension",
     None),
    ("uplift_angle", "rad", "angle of the padeye force above the horizontal",
     "uplift_angle", None),
    ("tdp_x", "m", "touchdown point, global x", "result.tdp_position", 0),
    ("tdp_y", "m", "touchdown point, global y", "result.tdp_position", 1),
)


def _rate_unit(unit: str) -> str:
    return {"m": "m/s", "rad": "rad/s"}[unit]


def _line(i: int, attribute: str):
    """Read ``attribute`` (dotted) of line i's report."""
    get = attrgetter(attribute)
    return lambda r: get(r.lines[i])


def _pose(result):
    return result.pose


def system_channels(n_lines: int) -> ChannelTable:
    """The channel table of a system of ``n_lines`` lines (the components of one vector
    share its read function: it is read once per result). The lines' outputs are lazy
    (:attr:`Channel.lazy`): read from a step's result when the master first asks for one
    of them, so a floater's master that reads the force and moment alone does not pay for
    the lines' reports; a step is accepted on a finite force and moment, the sums of the
    lines' fairlead forces."""
    channels = [Channel(name, unit, description, INPUT, _pose, component=k)
                for k, (name, unit, description) in enumerate(POSE)]
    channels += [Channel(f"{name}_rate", _rate_unit(unit), f"time derivative of {name} "
                         f"(optional: used when connected)", INPUT, derivative_of=name)
                 for name, unit, _ in POSE]
    for quantity, unit, text in (("force", "N", "force of the mooring on the vessel, global"),
                                 ("moment", "N.m", "moment of the mooring about the reference "
                                  "point, global")):
        read = attrgetter(quantity)
        channels += [Channel(f"{quantity}_{a}", unit, f"{text} {a}", read=read, component=k)
                     for k, a in enumerate("xyz")]
    for i in range(n_lines):
        reads = {attribute: _line(i, attribute) for *_, attribute, _ in LINE_OUTPUTS}
        channels += [Channel(f"line[{i + 1}].{name}", unit, f"line {i + 1}: {description}",
                             read=reads[attribute], component=component,
                             lazy=True)
                     for name, unit, description, attribute, component in LINE_OUTPUTS]
    return ChannelTable(channels)


def system_parameters() -> tuple[Parameter, ...]:
    """The FMU's parameters: the system's config and the lines' solver parameters."""
    return (
        Parameter("config", str, "system configuration: a bundled system (oc4-semi, "
                  "oc4-semi-moordyn, xiong2016-3line), a config file bundled at build time, "
                  "or a path to a system .toml or MoorDyn deck", "oc4-semi"),
        *solver_parameters("each line's integrator"),
    )


class _SystemEngine(LineEngine):
    """The system's solver behind the adapter (see :class:`moorline.fmu.adapter.Engine`);
    a concrete class per line count comes from :func:`system_engine`. The state plumbing
    (``get_state``, ``set_state``, ``state_to_bytes``) is the line engine's: both hold a
    simulator as ``sim``."""

    channels: ChannelTable
    n_lines: int
    parameters = staticmethod(system_parameters)

    def __init__(self, params: dict, model):
        from ..errors import ConfigError
        from ..system.simulator import SystemSimulator

        if model.n_lines != self.n_lines:
            raise ConfigError("config", params["config"],
                              f"has {model.n_lines} lines; this FMU was built for "
                              f"{self.n_lines} (rebuild it with this config)")
        self.sim = SystemSimulator(model, **simulator_options(params))

    @staticmethod
    def load_model(source):
        from ..system.config import load_system
        return load_system(source)

    @staticmethod
    def default_inputs(model) -> np.ndarray:
        """The pose inputs' start values: the config's neutral pose."""
        return np.asarray(model.neutral_pose, dtype=float).copy()

    @property
    def time(self) -> float:
        return self.sim.time

    def initialise(self, positions: np.ndarray, time: float):
        return self.sim.initialise(positions, time=time)

    def advance(self, time: float, positions, velocities):
        # arrays: the simulator's pose check takes its fast path on a float array
        return self.sim.advance(time, np.array(positions, dtype=float),
                                None if velocities is None else np.array(velocities,
                                                                          dtype=float))

    def checkpoint(self):
        """The present state before a step, without copies (the system simulator's own
        snapshot: a line simulator never writes into a state it has made)."""
        return self.sim.checkpoint()

    def restore(self, checkpoint) -> None:
        """Back to a :meth:`checkpoint` after a failed step (the simulator leaves its lines
        alone when its own step fails; not when the outputs were refused after it)."""
        if any(sim.state is not line for sim, line in zip(self.sim.lines, checkpoint.lines)):
            self.sim.set_state(checkpoint)

    def retime(self, time: float) -> None:
        state = self.sim.get_state()
        state.time = time
        for line in state.lines:
            line.time = time
        self.sim.set_state(state)

    @staticmethod
    def state_from_bytes(data: bytes):
        from ..system.simulator import SystemState
        return SystemState.from_bytes(data)


@lru_cache(maxsize=None)
def system_engine(n_lines: int) -> type:
    """The engine class of a system of ``n_lines`` lines (one per count, cached)."""
    return type(f"SystemEngine{n_lines}", (_SystemEngine,),
                {"channels": system_channels(n_lines), "n_lines": n_lines})


def engine_for_resources(resources) -> type:
    """The engine of the config an FMU's resources hold (the build's default)."""
    from .adapter import CONFIGS_DIR, DEFAULTS_FILE

    defaults = json.loads((Path(resources) / DEFAULTS_FILE).read_text(encoding="utf-8"))
    source = defaults["config"]
    bundled = Path(resources) / CONFIGS_DIR / source
    model = _SystemEngine.load_model(bundled if bundled.is_file() else source)
    return system_engine(model.n_lines)


#: Namespace of the OSP Interface Specification's model description (OSP-IS 1.0).
OSP_NAMESPACE = "https://open-simulation-platform.com/OspModelDescription/1.0.0"


def osp_model_description(channels: ChannelTable) -> str:
    """The ``<FMU>_OspModelDescription.xml`` of a system FMU: the mooring is a quasi-port
    (OSP-IS): a LinearMechanicalQuasiPort (force out, linear displacement in) and an
    AngularMechanicalQuasiPort (torque out, angular displacement in), so a floater's
    matching quasi-ports connect to it as one ``VariableGroupConnection`` each in an
    ``OspSystemStructure.xml``; the rates as Generic groups."""
    def group(tag, name, refs):
        rows = "".join(f'\n        <Variable ref="{ref}" unit="{channels[ref].unit}"/>'
                       for ref in refs)
        return f'      <{tag} name="{name}">{rows}\n      </{tag}>'

    linear = "\n".join([
        '    <LinearMechanicalQuasiPort name="linear_mechanical_quasi_port">',
        group("Force", "force", ["force_x", "force_y", "force_z"]),
        group("LinearDisplacement", "linear_displacement", ["x", "y", "z"]),
        "    </LinearMechanicalQuasiPort>"])
    angular = "\n".join([
        '    <AngularMechanicalQuasiPort name="angular_mechanical_quasi_port">',
        group("Torque", "torque", ["moment_x", "moment_y", "moment_z"]),
        group("AngularDisplacement", "angular_displacement", ["roll", "pitch", "yaw"]),
        "    </AngularMechanicalQuasiPort>"])
    rates = "\n".join([
        group("Generic", "linear_velocity", ["x_rate", "y_rate", "z_rate"]).replace(
            "      ", "    ", 1),
        group("Generic", "angular_velocity", ["roll_rate", "pitch_rate", "yaw_rate"]).replace(
            "      ", "    ", 1)])
    return "\n".join(['<?xml version="1.0" encoding="utf-8" ?>',
                      f'<OspModelDescription xmlns="{OSP_NAMESPACE}" version="1.0">',
                      "  <VariableGroups>", linear, angular, rates, "  </VariableGroups>",
                      "</OspModelDescription>", ""])
