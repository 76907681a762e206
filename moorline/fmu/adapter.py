"""The generic pythonfmu slave: FMI 2.0 co-simulation over a declared channel table.

:func:`declare` makes the :class:`pythonfmu.Fmi2Slave` class of one FMU from an *engine*
(see :class:`Engine`); the slave module in ``fmu_src/`` calls it on the moorline package
bundled in the instance's own resources (:mod:`moorline.fmu.bundle`). What every FMU made
this way does:

- variables: one Real per channel of ``engine.channels`` (inputs, outputs, with units), one
  per :class:`~moorline.fmu.channels.Parameter` of ``engine.parameters()`` plus
  ``input_timing`` (:mod:`moorline.fmu.timing`), and the String ``last_message``;
- instantiation (``fmi2Instantiate``): the build's default config is loaded and checked; a
  bad one raises, which pythonfmu turns into a NULL instance (a clean failure for the host);
- initialisation mode: the model is built from the parameters and initialised at the
  inputs' values (the config's for those the master did not set); the outputs are valid
  right after exitInitializationMode, and on request during initialisation mode;
- ``doStep(t, h)``: the position inputs' path over [t, t + h] from
  :class:`~moorline.fmu.timing.InputHistory`, then ``engine.advance``;
- FMU state: the engine's state, the input history and the outputs, in memory and as bytes.

Failures never leave a callback: pythonfmu 0.7 turns any Python exception after
instantiation into fmi2Fatal and then releases the instance's Python objects twice (the host
crashes later). A step that cannot be made (non-finite input, input out of the model's
reach, solver failure) returns False, which pythonfmu maps to fmi2Discard; the master's
``fmi2GetBooleanStatus(fmi2Terminated)`` then reads true, and the instance stays at the last
good communication point, so the master can retry from there or restore a state. A failed
initialisation (unknown config, bad parameter, no equilibrium) returns fmi2OK from
exitInitializationMode (pythonfmu cannot return fmi2Error), logs an error-status message,
sets ``last_message``, leaves the outputs NaN and discards every doStep with its reason.
Messages reach the master's logger when it switched logging on, with ``%`` written ``%%``
(C masters use them as printf formats).

The engine
----------
An engine class gives the model behind the channels (:class:`moorline.fmu.line.LineEngine`
is the line's); its instances hold the solver.
"""
from __future__ import annotations

import json
import math
import struct
from math import isfinite
from pathlib import Path
from typing import Protocol
from xml.etree.ElementTree import Element, SubElement

import numpy as np
from pythonfmu import DefaultExperiment, Fmi2Causality, Fmi2Slave, Fmi2Variability
from pythonfmu.enums import Fmi2Initial, Fmi2Status
from pythonfmu.variables import Boolean, Real, String

from .bundle import captured_logs
from .channels import ChannelTable, Parameter
from .timing import STANDARD, TIMINGS, InputHistory

#: Written by the build into the FMU's resources: the default config and the inputs' start.
DEFAULTS_FILE = "moorline_fmu_defaults.json"
#: Config files bundled at build time live here in the resources.
CONFIGS_DIR = "configs"
#: Base units of the unit names the channels use (FMI 2.0 UnitDefinitions).
BASE_UNITS = {"N": {"kg": "1", "m": "1", "s": "-2"}, "m": {"m": "1"}, "s": {"s": "1"},
              "m/s": {"m": "1", "s": "-1"}, "rad": {"rad": "1"}, "N.m": {"kg": "1", "m": "2",
                                                                         "s": "-2"},
              "rad/s": {"rad": "1", "s": "-1"}}
TIMING_PARAMETER = Parameter(
    "input_timing", str, "what the inputs set before doStep(t, h) are: 'standard' (FMI 2.0: "
    "the values at t; the path to t + h is extrapolated, C1) or 'end_of_step' (the values at "
    "t + h)", STANDARD)
_STATE_MAGIC = b"MOORLINE-FMU-STATE-2\n"


class Engine(Protocol):
    """What :func:`declare` needs from a model (class attributes and methods).

    ``channels``: the :class:`~moorline.fmu.channels.ChannelTable`;
    ``parameters() -> tuple[Parameter]`` (one named ``config``: the model's source);
    ``load_model(source) -> model`` (raises on a bad config);
    ``default_inputs(model) -> ndarray``: the position inputs at rest;
    ``Engine(params, model)``; then ``initialise(positions, time) -> result``,
    ``advance(time, positions, velocities) -> result`` (C1 path from the present state;
    the end point's positions and velocities as lists of floats; raises ValueError,
    e.g. a ConfigError, when the model cannot be driven there, RuntimeError or
    ArithmeticError when its solver fails: the step is then discarded),
    ``time``, ``retime(time)``, ``get_state()`` (a copy), ``set_state(state)``,
    optionally ``checkpoint()`` (the present state, cheaply, before a step) and
    ``restore(checkpoint)`` (after a failed step; without them get_state/set_state are used),
    ``state_to_bytes(state) -> bytes``, ``state_from_bytes(bytes) -> state``.
    Results are read by the channels' ``read`` functions.
    """

    channels: ChannelTable


class SlaveState:
    """An FMU state: a JSON-able header and the engine's state; :meth:`to_bytes` is what the
    slave module's ``_fmu_state_to_bytes`` calls (pythonfmu calls that on the class)."""

    def __init__(self, header: dict, engine_state, to_bytes):
        self.header, self.engine_state, self._to_bytes = header, engine_state, to_bytes

    def to_bytes(self) -> bytes:
        text = json.dumps(self.header, allow_nan=True).encode("utf-8")
        body = b"" if self.engine_state is None else self._to_bytes(self.engine_state)
        return _STATE_MAGIC + struct.pack("<Q", len(text)) + text + body


def declare(name: str, engine: type, description: str, *, author: str = "moorline",
            version: str = "", license: str = "MIT") -> type:
    """The Fmi2Slave class of one FMU, named ``name`` (the model identifier).

    Parameters
    ----------
    name : str  the class's and FMU's name (e.g. "MooringLine").
    engine : type  see :class:`Engine`.
    description : str  the model description's description.
    """
    key = (name, engine, description, author, version, license)
    if key not in _DECLARED:
        _DECLARED[key] = type(name, (ChannelSlave,), _attributes(
            engine, description, author, version, license))
    return _DECLARED[key]


_DECLARED: dict = {}


def _attributes(engine, description, author, version, license) -> dict:
    return {"author": author, "license": license, "version": version,
                  "description": description, "engine": engine,
                  "default_experiment": DefaultExperiment(start_time=0.0, stop_time=100.0,
                                                          step_size=0.1)}


class ChannelSlave(Fmi2Slave):
    """The generic slave; make a concrete one with :func:`declare`."""

    engine: type = None

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        engine = self.engine
        self._channels: ChannelTable = engine.channels
        self._parameters = tuple(engine.parameters()) + (TIMING_PARAMETER,)
        self._param_kind = {p.name: p.kind for p in self._parameters}
        for p in self._parameters:
            setattr(self, p.name, p.default)
        defaults = _read_defaults(self.resources)
        if defaults.get("config") is not None:
            self.config = defaults["config"]
        # checked now: a failure here is a NULL instance, clean for the host
        self._model = self._load_model(self.config)
        self._model_source = self.config
        self._positions = self._channels.positions
        self._layout()
        start = defaults.get("inputs")
        self._inputs = [float(v) for v in (start if start is not None
                                           else engine.default_inputs(self._model))]
        self._inputs_set = [False] * len(self._positions)
        self._all_inputs_set = False
        self._velocities_set = False
        self._last_message = ""
        self._use_engine(None, None)
        self._history = InputHistory(STANDARD)
        self._start_time = 0.0
        self._stale = True                 # initialisation to (re)do before the first step
        self._stepping = False             # past exitInitializationMode
        self._init_error: str | None = None
        self._register()
        for message in _load_messages():  # the first instance of a package copy says them
            self._report(message, Fmi2Status.warning)

    # ------------------------------------------------------------ variables
    def _layout(self) -> None:
        """The value table: one list, ``self._values``, holds every channel's present value
        at its value reference (the channels are registered first, inputs then outputs,
        so their references are 0 .. n - 1), and a zero for each position input without a
        velocity input after them. getReal and setReal of channels read and write it
        directly (pythonfmu 0.7 hands the slave's get_real/set_real a list of references
        per fmi2GetReal/fmi2SetReal call); doStep writes the outputs into it once."""
        table = self._channels
        inputs, outputs = table.inputs, table.outputs
        vr_of = {c.name: vr for vr, c in enumerate(inputs + outputs)}
        n = len(vr_of)
        self._values = [0.0] * n
        self._position_vrs = tuple(vr_of[c.name] for c in self._positions)
        self._position_slice = _slice_of(self._position_vrs)
        # the position inputs' references as pythonfmu hands them over (set_real's fast
        # path, which writes them as a slice of the table)
        self._position_list = (list(self._position_vrs) if self._position_slice is not None
                               else None)
        padding = iter(range(n, n + len(self._positions)))
        self._velocity_vrs = tuple(next(padding) if v is None else vr_of[v.name]
                                   for v in table.velocities)
        self._values += [0.0] * (max(self._velocity_vrs + (n - 1,)) + 1 - n)
        self._output_slice = slice(len(inputs), n)
        self._n_outputs = len(outputs)
        self._eager = table.eager_indices
        self._eager_vrs = tuple(len(inputs) + k for k in self._eager)
        self._eager_slice = _slice_of(self._eager_vrs)
        self._read_eager = table.reader(self._eager)     # made once, called per step
        self._lazy = table.lazy_indices
        self._lazy_vrs = tuple(len(inputs) + k for k in self._lazy)
        self._lazy_slice = _slice_of(self._lazy_vrs)
        self._read_lazy_values = table.reader(self._lazy)
        self._lazy_set = frozenset(self._lazy_vrs)
        self._due = None        # the last step's result while its lazy outputs are unread
        # the references of the last getReal of channels while stepping, and how to serve
        # them again: a master asks for the same ones after every step
        self._served: list | None = None
        self._served_slice: slice | None = None
        self._served_lazy = False
        self._input_vrs = frozenset(range(len(inputs)))
        self._connected_velocities = frozenset(vr for vr in self._velocity_vrs if vr < n)
        self._channel_vrs = frozenset(range(n))

    @property
    def _inputs(self) -> list[float]:
        values = self._values
        return [values[vr] for vr in self._position_vrs]

    @_inputs.setter
    def _inputs(self, inputs) -> None:
        for vr, value in zip(self._position_vrs, inputs, strict=True):
            self._values[vr] = float(value)

    @property
    def _velocities(self) -> list[float]:
        values = self._values
        return [values[vr] for vr in self._velocity_vrs]

    @_velocities.setter
    def _velocities(self, velocities) -> None:
        for vr, value in zip(self._velocity_vrs, velocities, strict=True):
            if vr in self._connected_velocities:
                self._values[vr] = float(value)

    @property
    def _outputs(self) -> list[float]:
        self._read_lazy()
        return self._values[self._output_slice]

    @_outputs.setter
    def _outputs(self, outputs) -> None:
        outputs = [float(v) for v in outputs]
        if len(outputs) != self._n_outputs:
            raise ValueError(f"{len(outputs)} outputs, not {self._n_outputs}")
        self._values[self._output_slice] = outputs
        self._due = None

    def _read_lazy(self) -> None:
        """The lazy outputs (:attr:`Channel.lazy`, e.g. the touchdown point) of the last
        step, read from its result when a master first asks for one of them (or for the
        FMU state): a master that never reads them does not pay for them."""
        result, self._due = self._due, None
        if result is None:
            return
        try:
            values = self._read_lazy_values(result)
        except Exception as exc:  # noqa: BLE001 - nothing may escape into the C layer
            values = [math.nan] * len(self._lazy)
            self._report(f"outputs {[self.vars[vr].name for vr in self._lazy_vrs]} could "
                         f"not be read: {exc}", Fmi2Status.warning)
        else:
            # the step was accepted on its finite eager outputs; a non-finite lazy one is
            # served as it is, with a warning naming it
            if not isfinite(sum(values)) and not all(map(isfinite, values)):
                bad = {self.vars[vr].name: value for vr, value in zip(self._lazy_vrs, values)
                       if not isfinite(value)}
                self._report(f"outputs of the last step are not finite: {bad}",
                             Fmi2Status.warning)
        _put(self._values, self._lazy_vrs, self._lazy_slice, values)

    def _register(self) -> None:
        values = self._values
        for channel in self._channels.inputs:
            k = self._channels.positions.index(self._channels[channel.derivative_of or
                                                              channel.name])
            if channel.derivative_of is None:
                getter = (lambda vr=self._position_vrs[k]: values[vr])
                setter = (lambda value, k=k: self._set_input(k, value))
            else:
                getter = (lambda vr=self._velocity_vrs[k]: values[vr])
                setter = (lambda value, k=k: self._set_velocity(k, value))
            self.register_variable(Real(
                channel.name, causality=Fmi2Causality.input,
                variability=Fmi2Variability.continuous,
                description=f"{channel.description} [{channel.unit}]",
                getter=getter, setter=setter))
        first = self._output_slice.start
        for k, channel in enumerate(self._channels.outputs):
            self.register_variable(Real(
                channel.name, causality=Fmi2Causality.output,
                variability=Fmi2Variability.continuous, initial=Fmi2Initial.calculated,
                description=f"{channel.description} [{channel.unit}]",
                getter=lambda vr=first + k: self._output(vr)))
        for p in self._parameters:
            variable = {float: Real, bool: Boolean, str: String}[p.kind]
            self.register_variable(variable(
                p.name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed,
                description=p.description + (f" [{p.unit}]" if p.unit else ""),
                getter=lambda name=p.name: getattr(self, name),
                setter=lambda value, name=p.name: self._set_parameter(name, value)))
        self.register_variable(String(
            "last_message", causality=Fmi2Causality.local,
            variability=Fmi2Variability.discrete, initial=Fmi2Initial.calculated,
            description="the last error or warning reported (empty when none)",
            getter=lambda: self._last_message))
        names = [self.vars[vr].name for vr in sorted(self._channel_vrs)]
        if names != [c.name for c in self._channels.inputs + self._channels.outputs]:
            raise RuntimeError("the channels' value references are not the table's")

    # ------------------------------------------------------------ FMI callbacks
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        try:
            self._start_time = float(start_time)
        except Exception as exc:  # noqa: BLE001 - nothing may escape into the C layer
            self._report(f"setupExperiment: {exc}", Fmi2Status.warning)

    def enter_initialization_mode(self):
        self._stale = True

    def exit_initialization_mode(self):
        try:
            if self._stale or self._engine is None:
                self._initialise()
        except Exception as exc:  # noqa: BLE001
            self._fail_init(f"unexpected {type(exc).__name__}: {exc}")
        self._stepping = True

    def do_step(self, current_time, step_size):
        try:
            message = self._step(float(current_time), float(step_size))
        except Exception as exc:  # noqa: BLE001
            message = f"unexpected {type(exc).__name__}: {exc}"
        if message:
            self._report(f"doStep from t = {current_time!r} s by {step_size!r} s discarded: "
                         f"{message}", Fmi2Status.discard)
            return False
        return True

    def terminate(self):
        pass

    # getters and setters: pythonfmu raises on a wrong value reference or type (fatal):
    # report an error instead and go on
    def get_real(self, vrs):
        if vrs == self._served and self._stepping:     # the master's loop: as last time
            if self._served_lazy and self._due is not None:
                self._read_lazy()
            at = self._served_slice
            return self._values[at] if at is not None else list(
                map(self._values.__getitem__, vrs))
        if self._channel_vrs.issuperset(vrs):    # channels, from the table
            if self._stale and not self._stepping and not self._input_vrs.issuperset(vrs):
                self._initialised_outputs()
            lazy = not self._lazy_set.isdisjoint(vrs)
            if lazy and self._due is not None:
                self._read_lazy()
            if self._stepping:
                self._served, self._served_lazy = list(vrs), lazy
                self._served_slice = _slice_of(tuple(vrs))
            return list(map(self._values.__getitem__, vrs))
        return self._guarded_get(super().get_real, vrs, math.nan)

    def get_string(self, vrs):
        return self._guarded_get(super().get_string, vrs, "")

    def get_integer(self, vrs):
        return self._guarded_get(super().get_integer, vrs, 0)

    def get_boolean(self, vrs):
        return self._guarded_get(super().get_boolean, vrs, False)

    def set_real(self, vrs, values):
        if vrs == self._position_list and self._all_inputs_set and self._stepping:
            try:                                 # the master's loop: the position inputs
                new = list(map(float, values))
            except (TypeError, ValueError):      # redone below, reporting the bad one
                pass
            else:
                if len(new) == len(vrs):
                    self._values[self._position_slice] = new
                    return
        if self._input_vrs.issuperset(vrs):      # inputs, into the table
            own = self._values
            try:
                for vr, value in zip(vrs, values):
                    own[vr] = float(value)
            except (TypeError, ValueError):      # redone one by one, reporting the bad one
                pass
            else:
                if not (self._all_inputs_set and self._stepping):
                    self._mark_inputs(vrs)
                if not self._velocities_set and not self._connected_velocities.isdisjoint(vrs):
                    self._velocities_set = True
                return
        self._guarded_set(super().set_real, vrs, values)

    def set_string(self, vrs, values):
        self._guarded_set(super().set_string, vrs, values)

    def set_integer(self, vrs, values):
        self._guarded_set(super().set_integer, vrs, values)

    def set_boolean(self, vrs, values):
        self._guarded_set(super().set_boolean, vrs, values)

    # ------------------------------------------------------------ FMU state
    def _get_fmu_state(self):
        try:
            header = {
                "format": 2,
                "params": self._params(),
                "inputs": self._inputs,
                "inputs_set": list(self._inputs_set),
                "velocities": self._velocities,
                "velocities_set": self._velocities_set,
                "outputs": self._outputs,
                "history": self._history.entries,
                "stepped": self._history.stepped,
                "start_time": self._start_time,
                "stale": self._stale,
                "stepping": self._stepping,
                "init_error": self._init_error,
                "last_message": self._last_message,
            }
            engine_state = None if self._engine is None else self._engine.get_state()
            return SlaveState(header, engine_state, self.engine.state_to_bytes)
        except Exception as exc:  # noqa: BLE001
            self._report(f"getFMUstate failed: {exc}", Fmi2Status.error)
            return SlaveState({"format": -1, "error": f"state not captured: {exc}"}, None,
                              None)

    def _set_fmu_state(self, state):
        try:
            if isinstance(state, (bytes, bytearray)):
                state = self._state_from_bytes(bytes(state))
            header, engine_state = state.header, state.engine_state
            if header.get("format") != 2:
                raise ValueError(header.get("error") or f"not a {type(self).__name__} state")
            params = {name: self._param_kind[name](header["params"][name])
                      for name in self._param_kind}
            n = len(self._positions)
            inputs = np.array(header["inputs"], dtype=float).reshape(n).tolist()
            velocities = np.array(header["velocities"], dtype=float).reshape(n).tolist()
            outputs = np.array(header["outputs"], dtype=float).reshape(
                self._n_outputs).tolist()
            history = InputHistory(params["input_timing"])
            history.commit([(float(t), [float(c) for c in p],
                             None if v is None else [float(c) for c in v])
                            for t, p, v in header["history"]], bool(header["stepped"]))
            engine, key = None, None
            if engine_state is not None:             # the engine last: it may refuse
                engine, key = self._engine, self._engine_key
                if engine is None or key != self._key(params):
                    engine, key = self._make_engine(params), self._key(params)
                engine.set_state(engine_state)
            for name, value in params.items():
                setattr(self, name, value)
            self._use_engine(engine, key)
            self._inputs, self._outputs, self._velocities = inputs, outputs, velocities
            self._inputs_set = [bool(v) for v in header["inputs_set"]][:n]
            self._all_inputs_set = all(self._inputs_set)
            self._velocities_set = bool(header["velocities_set"])
            self._history = history
            self._start_time = float(header["start_time"])
            self._stale = bool(header["stale"])
            self._stepping = bool(header["stepping"])
            self._init_error = header["init_error"]
            self._last_message = str(header["last_message"])
        except Exception as exc:  # noqa: BLE001
            self._report(f"setFMUstate failed, the instance is unchanged: {exc}",
                         Fmi2Status.error)

    def _state_from_bytes(self, data: bytes) -> SlaveState:
        if not data.startswith(_STATE_MAGIC):
            raise ValueError(f"not a serialised {type(self).__name__} state")
        at = len(_STATE_MAGIC)
        (size,) = struct.unpack("<Q", data[at:at + 8])
        header = json.loads(data[at + 8:at + 8 + size].decode("utf-8"))
        body = data[at + 8 + size:]
        engine_state = self.engine.state_from_bytes(body) if body else None
        return SlaveState(header, engine_state, self.engine.state_to_bytes)

    # ------------------------------------------------------------ model description
    def to_xml(self, model_options=dict()):
        """pythonfmu's XML plus what it does not write: units, state capabilities,
        Outputs without direct feedthrough, InitialUnknowns."""
        root = super().to_xml(model_options)
        cosim = root.find("CoSimulation")
        for option in ("canHandleVariableCommunicationStepSize", "canGetAndSetFMUstate",
                       "canSerializeFMUstate"):
            cosim.set(option, "true")
        unit_of = {c.name: c.unit for c in self._channels}
        unit_of.update({p.name: p.unit for p in self._parameters if p.unit})
        used = [u for u in BASE_UNITS if u in unit_of.values()]
        if used:
            units = Element("UnitDefinitions")
            for name in used:
                SubElement(SubElement(units, "Unit", name=name), "BaseUnit", BASE_UNITS[name])
            root.insert(list(root).index(cosim) + 1, units)
        index, knowns = {}, []
        for i, node in enumerate(root.find("ModelVariables"), start=1):
            name = node.get("name")
            index[name] = i
            if unit_of.get(name) in BASE_UNITS:
                node.find("Real").set("unit", unit_of[name])
            if node.get("causality") in ("input", "parameter"):
                knowns.append(str(i))
        structure = root.find("ModelStructure")
        for unknown in structure.find("Outputs"):
            unknown.set("dependencies", "")      # no direct feedthrough in doStep
        initial = SubElement(structure, "InitialUnknowns")
        for channel in self._channels.outputs:   # initialisation depends on all of them
            SubElement(initial, "Unknown", index=str(index[channel.name]),
                       dependencies=" ".join(knowns))
        return root

    # ------------------------------------------------------------ internals
    def _params(self) -> dict:
        return {name: getattr(self, name) for name in self._param_kind}

    def _key(self, params: dict) -> tuple:
        return tuple(params[name] for name in self._param_kind if name != "input_timing")

    def _set_input(self, k: int, value) -> None:
        self._values[self._position_vrs[k]] = float(value)
        self._mark_inputs((self._position_vrs[k],))

    def _set_velocity(self, k: int, value) -> None:
        self._values[self._velocity_vrs[k]] = float(value)
        self._velocities_set = True

    def _mark_inputs(self, vrs) -> None:
        """Record that the position inputs at ``vrs`` were set (their values are the
        initialisation's; set before initialisation, they make it stale)."""
        touched = False
        for k, vr in enumerate(self._position_vrs):
            if vr in vrs:
                self._inputs_set[k] = touched = True
        if touched and not self._stepping:
            self._stale = True
        self._all_inputs_set = all(self._inputs_set)

    def _set_parameter(self, name: str, value) -> None:
        if self._stepping:
            self._report(f"parameter {name} is fixed: {value!r} ignored after initialisation",
                         Fmi2Status.warning)
            return
        setattr(self, name, self._param_kind[name](value))
        self._stale = True

    def _output(self, vr: int) -> float:
        """The value at ``vr`` (an output's), initialised first when asked during
        initialisation mode."""
        self._initialised_outputs()
        self._read_lazy()
        return self._values[vr]

    def _initialised_outputs(self) -> None:
        """Outputs asked during initialisation mode: initialise at the inputs so far."""
        if not self._stepping and self._stale:
            try:
                self._initialise()
            except Exception as exc:  # noqa: BLE001
                self._fail_init(f"unexpected {type(exc).__name__}: {exc}")

    def _load_model(self, source: str):
        """A config bundled in the resources, a path, or a bundled case name."""
        if self.resources and source:
            bundled = Path(self.resources) / CONFIGS_DIR / source
            if bundled.is_file():
                return self.engine.load_model(bundled)
        return self.engine.load_model(source)

    def _make_engine(self, params: dict):
        if params["input_timing"] not in TIMINGS:
            raise ValueError(f"input_timing {params['input_timing']!r} is not one of "
                             f"{', '.join(TIMINGS)}")
        if params["config"] != self._model_source:
            self._model = self._load_model(params["config"])
            self._model_source = params["config"]
        return self.engine(params, self._model)

    def _initialise(self) -> None:
        """Build the model from the parameters and initialise it at the inputs."""
        self._stale = False
        params = self._params()
        try:
            with captured_logs() as messages:   # the kernels' cache fallbacks, if any
                engine = self._make_engine(params)
            for message in messages:
                self._report(message, Fmi2Status.warning)
            start = np.array(self.engine.default_inputs(self._model), dtype=float)
            for k, was_set in enumerate(self._inputs_set):
                if was_set:
                    start[k] = self._inputs[k]
            result = engine.initialise(start, self._start_time)
        except (ValueError, RuntimeError, OSError, ArithmeticError) as exc:
            self._fail_init(str(exc))
            return
        self._use_engine(engine, self._key(params))
        self._inputs = start
        self._history = InputHistory(params["input_timing"])
        self._history.start(self._start_time, start)
        self._outputs = self._channels.output_list(result)
        self._init_error = None

    def _fail_init(self, reason: str) -> None:
        self._use_engine(None, None)
        self._outputs = [math.nan] * self._n_outputs
        self._init_error = reason
        self._report(f"initialisation failed (config {self.config!r}): {reason}",
                     Fmi2Status.error)

    def _step(self, t0: float, h: float) -> str:
        """One communication step; '' on success, else why it was refused (plain floats
        and lists, everything looked up once at initialisation: this runs per doStep)."""
        engine = self._engine
        if engine is None:
            return f"the model is not initialised: {self._init_error or 'no initialisation'}"
        if not (isfinite(t0) and isfinite(h) and h > 0.0):
            return "the communication step must be finite and positive"
        values = self._values
        at = self._position_slice
        inputs = (values[at] if at is not None
                  else list(map(values.__getitem__, self._position_vrs)))
        # a sum is finite when every term is (one test; an overflow looks at each)
        if not isfinite(sum(inputs)) and not all(map(isfinite, inputs)):
            k = next(k for k, value in enumerate(inputs) if not isfinite(value))
            return f"input {self._positions[k].name} = {inputs[k]!r} is not a finite number"
        velocities = None
        if self._velocities_set:
            velocities = list(map(values.__getitem__, self._velocity_vrs))
            if not isfinite(sum(velocities)) and not all(map(isfinite, velocities)):
                return f"velocity inputs {velocities} are not finite numbers"
        history = self._history
        t_now = engine.time
        if abs(t0 - t_now) > 1e-9 * max(1.0, abs(t_now)):
            if history.stepped:
                return (f"the FMU is at t = {t_now!r} s; set an FMU state to step from "
                        f"another time")
            engine.retime(t0)               # first step: the start time the master uses
            history.retime(t0)
        target, end_velocity, entries = history.step_end(t0, h, inputs, velocities)
        t1 = t0 + h
        saved = self._save()
        try:
            result = engine.advance(t1, target, end_velocity)
            outputs = self._read_eager(result)
        except (ValueError, RuntimeError, ArithmeticError, np.linalg.LinAlgError) as exc:
            self._restore_to(saved)
            return f"inputs {target} at t = {t1!r} s: {exc}"
        # the lazy ones follow from these
        if not isfinite(sum(outputs)) and not all(map(isfinite, outputs)):
            self._restore_to(saved)
            return f"inputs {target} at t = {t1!r} s: the solution is not finite"
        history.commit(entries)
        at = self._eager_slice
        if at is not None:
            values[at] = outputs
        else:
            _put(values, self._eager_vrs, None, outputs)
        self._due = result if self._lazy else None
        return ""

    def _use_engine(self, engine, key) -> None:
        """Make ``engine`` (None: none) the instance's, with how a step saves and restores
        it: its ``checkpoint``/``restore`` when it has them (cheap), else
        ``get_state``/``set_state``; looked up here, not per step."""
        self._engine, self._engine_key = engine, key
        if engine is None:
            self._save = self._restore_to = None
        elif hasattr(engine, "checkpoint"):
            self._save, self._restore_to = engine.checkpoint, engine.restore
        else:
            self._save, self._restore_to = engine.get_state, engine.set_state

    def _report(self, message: str, status: Fmi2Status) -> None:
        self._last_message = message
        self.log(message.replace("%", "%%"), status)

    def _guarded_get(self, getter, vrs, missing):
        try:
            return getter(vrs)
        except Exception as exc:  # noqa: BLE001
            self._report(f"get of value references {list(vrs)}: {exc}", Fmi2Status.error)
            return [self._safe_get(getter, vr, missing) for vr in vrs]

    @staticmethod
    def _safe_get(getter, vr, missing):
        try:
            return getter([vr])[0]
        except Exception:  # noqa: BLE001
            return missing

    def _guarded_set(self, setter, vrs, values):
        for vr, value in zip(vrs, values):
            try:
                setter([vr], [value])
            except Exception as exc:  # noqa: BLE001
                self._report(f"set of value reference {vr} to {value!r} ignored: {exc}",
                             Fmi2Status.error)


def _slice_of(vrs: tuple[int, ...]) -> slice | None:
    """``vrs`` as a slice of the value table when they are consecutive, else None."""
    if not vrs or vrs != tuple(range(vrs[0], vrs[0] + len(vrs))):
        return None
    return slice(vrs[0], vrs[0] + len(vrs))


def _put(table: list, vrs: tuple[int, ...], at: slice | None, values: list) -> None:
    """Write ``values`` into ``table`` at ``vrs`` (``at``: the same as a slice, or None)."""
    if at is not None:
        table[at] = values
    else:
        for vr, value in zip(vrs, values):
            table[vr] = value


def _load_messages() -> list[str]:
    """The log messages of this package copy's loading (:func:`moorline.fmu.bundle.load`),
    handed out once."""
    import sys
    package = sys.modules.get(__name__.split(".")[0])
    messages = getattr(package, "FMU_LOAD_MESSAGES", None) or []
    if messages:
        package.FMU_LOAD_MESSAGES = []
    return messages


def _read_defaults(resources) -> dict:
    """The build's defaults (a bare source checkout has none)."""
    try:
        return json.loads((Path(resources) / DEFAULTS_FILE).read_text(encoding="utf-8"))
    except (OSError, TypeError, ValueError):
        return {}
