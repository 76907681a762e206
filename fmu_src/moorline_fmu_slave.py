"""FMI 2.0 co-simulation adapter for one moorline mooring line (issue 4).

A thin :class:`pythonfmu.Fmi2Slave` around :class:`moorline.dynamics.LineSimulator`:

- initialisation mode: load ``config`` and solve the statics with the fairlead at the inputs'
  values (the config's fairlead for the coordinates the master did not set); the outputs are
  valid right after exitInitializationMode (and on request during initialisation mode);
- doStep(t, h): advance to t + h with the fairlead moving from its last position to the new
  input along the C1 path of :mod:`moorline_fmu_path` (cubic Hermite, velocity at the new
  point from the quadratic through the last three inputs);
- FMU state: the solver state, the path history and the output cache, in memory and as bytes.

Errors never leave a callback: pythonfmu 0.7 turns any Python exception into fmi2Fatal and
drops the Python object, so the instance would be dead. A failed step (non-finite input,
fairlead out of reach, Newton failure) returns False, which pythonfmu maps to fmi2Discard,
and leaves the instance at the last good communication point, so the master can retry from
there or restore a state. pythonfmu 0.7 has no way for a setter to return fmi2Error without
the instance dying: setters accept every value and doStep rejects the bad ones. A failed
initialisation (unknown config, bad parameter, no static equilibrium) is logged as an error
and every later doStep is discarded with its reason. Messages go to the master's logger
(only when the master switched logging on: pythonfmu forwards nothing otherwise), with
``%`` written ``%%`` because C masters use the message as a printf format; the last message
is also readable as the String variable ``last_message``.

The module and class names are unique on purpose (``moorline_fmu_slave.MooringLine``):
pythonfmu imports the module by name into the host's one Python interpreter, next to other
Python FMUs.
"""
from __future__ import annotations

import inspect
import json
import math
import struct
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement

import numpy as np
from pythonfmu import DefaultExperiment, Fmi2Causality, Fmi2Slave, Fmi2Variability
from pythonfmu.enums import Fmi2Initial, Fmi2Status
from pythonfmu.variables import Real, String

import moorline
from moorline.dynamics import LineSimulator, SimulatorState
from moorline.io.config import load_config
from moorline.prescribed import COLUMNS, result_row
from moorline_fmu_path import HISTORY, point_velocity

#: Written by build_fmu.py into the FMU's resources: the build's default config and its
#: fairlead (the inputs' start values).
DEFAULTS_FILE = "moorline_fmu_defaults.json"
#: Config files bundled by build_fmu.py (``--config FILE``) live here in the resources.
CONFIGS_DIR = "configs"
FALLBACK_DEFAULTS = {"config": "xiong2016-A", "fairlead": [200.0, 0.0, 0.0]}

INPUTS = (
    ("fairlead_x", "m", "fairlead position x, global frame (z = 0 at still water, z up)"),
    ("fairlead_y", "m", "fairlead position y, global frame"),
    ("fairlead_z", "m", "fairlead position z, global frame (z = 0 at still water, z up)"),
)
OUTPUTS = (
    ("fairlead_fx", "N", "force of the line on the fairlead, x (global axes)"),
    ("fairlead_fy", "N", "force of the line on the fairlead, y (global axes)"),
    ("fairlead_fz", "N", "force of the line on the fairlead, z (global axes)"),
    ("fairlead_tension", "N", "magnitude of the fairlead force"),
    ("anchor_fx", "N", "force of the line on the padeye, x (global axes)"),
    ("anchor_fy", "N", "force of the line on the padeye, y (global axes)"),
    ("anchor_fz", "N", "force of the line on the padeye, z (global axes)"),
    ("anchor_tension", "N", "magnitude of the padeye force"),
    ("tdp_x", "m", "touchdown point (line crossing the mudline nearest the fairlead), x"),
    ("tdp_y", "m", "touchdown point, y"),
    ("tdp_z", "m", "touchdown point, z (the mudline; the padeye when the line never touches)"),
    ("tdp_tension", "N", "tension of the line at the touchdown point"),
)
#: Where each output stands in a moorline time-series row (the outputs are named after its
#: columns).
_OUTPUT_COLUMNS = [COLUMNS.index(name) for name, _, _ in OUTPUTS]
#: The solver's own defaults (one source of truth: LineSimulator's signature).
_SOLVER_DEFAULTS = {name: p.default
                    for name, p in inspect.signature(LineSimulator).parameters.items()}
#: Parameters: name -> (type, unit, description, default).
PARAMETERS = {
    "config": (str, None, "line configuration: a bundled case name (xiong2016-A..D) or a "
               "path to a .toml file", None),
    "dt_max": (float, "s", "longest internal time step of the integrator",
               float(_SOLVER_DEFAULTS["dt_max"])),
    "scheme": (str, None, "time integration: newmark (average acceleration) or "
               "generalized-alpha", str(_SOLVER_DEFAULTS["scheme"])),
    "rho_inf": (float, None, "generalized-alpha spectral radius at infinite frequency, "
                "in [0, 1] (1: no numerical damping)", float(_SOLVER_DEFAULTS["rho_inf"])),
    "newton_tolerance": (float, None, "Newton convergence: largest nodal residual over the "
                         "largest segment tension, in (0, 1)",
                         float(_SOLVER_DEFAULTS["tolerance"])),
}
UNITS = {"N": {"kg": "1", "m": "1", "s": "-2"}, "m": {"m": "1"}, "s": {"s": "1"}}

_STATE_MAGIC = b"MOORLINE-FMU-STATE-1\n"


class MooringLine(Fmi2Slave):
    """One mooring line (moorline, Xiong, Yang & Zhao 2016) as an FMI 2.0 co-simulation slave."""

    author = "moorline"
    license = "MIT"
    version = moorline.__version__
    description = (
        "Lumped-mass mooring line with embedded anchor chain (Xiong, Yang & Zhao 2016, "
        "moorline). Input: fairlead position; outputs: fairlead and padeye forces, "
        "touchdown point and its tension. Between communication points the fairlead follows "
        "a cubic Hermite path whose velocity at the new point is the slope of the quadratic "
        "through the last three inputs (C1; chord velocity on the first step from rest).")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=100.0, step_size=0.1)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        defaults = _read_defaults(self.resources)
        for name, (_, _, _, default) in PARAMETERS.items():
            setattr(self, name, default)
        self.config = defaults["config"]
        self._last_message = ""
        self._inputs = np.array(defaults["fairlead"], dtype=float)
        self._inputs_set = [False, False, False]
        self._outputs = np.full(len(OUTPUTS), np.nan)
        self._sim: LineSimulator | None = None
        self._sim_key: tuple | None = None
        self._history: list[tuple[float, list[float]]] = []
        self._start_time = 0.0
        self._stale = True                 # statics to (re)do before the first step
        self._stepping = False             # past exitInitializationMode
        self._init_error: str | None = None

        for k, (name, unit, text) in enumerate(INPUTS):
            self.register_variable(Real(
                name, causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                description=f"{text} [{unit}]",
                getter=lambda k=k: float(self._inputs[k]),
                setter=lambda value, k=k: self._set_input(k, value)))
        for k, (name, unit, text) in enumerate(OUTPUTS):
            self.register_variable(Real(
                name, causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
                initial=Fmi2Initial.calculated, description=f"{text} [{unit}]",
                getter=lambda k=k: self._output(k)))
        for name, (kind, unit, text, _) in PARAMETERS.items():
            variable = Real if kind is float else String
            self.register_variable(variable(
                name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed,
                description=text + (f" [{unit}]" if unit else ""),
                getter=lambda name=name: getattr(self, name),
                setter=lambda value, name=name: self._set_parameter(name, value)))
        self.register_variable(String(
            "last_message", causality=Fmi2Causality.local,
            variability=Fmi2Variability.discrete, initial=Fmi2Initial.calculated,
            description="the last error or warning reported (empty when none)",
            getter=lambda: self._last_message))

    # ------------------------------------------------------------ FMI callbacks
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        # pythonfmu 0.7 keeps fmi2SetupExperiment in C: the start time is taken from the
        # first doStep instead; kept for hosts that do call it.
        try:
            self._start_time = float(start_time)
        except Exception as exc:  # noqa: BLE001 - nothing may escape into the C layer
            self._report(f"setupExperiment: {exc}", Fmi2Status.warning)

    def enter_initialization_mode(self):
        self._stale = True

    def exit_initialization_mode(self):
        try:
            if self._stale or self._sim is None:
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

    # Getters and setters: pythonfmu raises on a wrong value reference or type, which would
    # be fatal; report an error instead and go on.
    def get_real(self, vrs):
        return self._guarded_get(super().get_real, vrs, math.nan)

    def get_string(self, vrs):
        return self._guarded_get(super().get_string, vrs, "")

    def get_integer(self, vrs):
        return self._guarded_get(super().get_integer, vrs, 0)

    def get_boolean(self, vrs):
        return self._guarded_get(super().get_boolean, vrs, False)

    def set_real(self, vrs, values):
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
            return {
                "format": 1,
                "params": self._params(),
                "inputs": [float(v) for v in self._inputs],
                "inputs_set": list(self._inputs_set),
                "outputs": [float(v) for v in self._outputs],
                "history": [(float(t), [float(c) for c in p]) for t, p in self._history],
                "start_time": self._start_time,
                "stale": self._stale,
                "stepping": self._stepping,
                "init_error": self._init_error,
                "last_message": self._last_message,
                "sim": None if self._sim is None else self._sim.get_state(),
            }
        except Exception as exc:  # noqa: BLE001
            self._report(f"getFMUstate failed: {exc}", Fmi2Status.error)
            return {"format": -1, "error": f"state not captured: {exc}"}

    def _set_fmu_state(self, state):
        try:
            if not isinstance(state, dict) or state.get("format") != 1:
                reason = state.get("error") if isinstance(state, dict) else None
                raise ValueError(reason or f"not a {type(self).__name__} state")
            params = {name: PARAMETERS[name][0](state["params"][name]) for name in PARAMETERS}
            inputs = np.array(state["inputs"], dtype=float).reshape(3)
            inputs_set = [bool(v) for v in state["inputs_set"]][:3]
            outputs = np.array(state["outputs"], dtype=float).reshape(len(OUTPUTS))
            history = [(float(t), [float(c) for c in p]) for t, p in state["history"]]
            sim, key = None, None
            if state["sim"] is not None:             # the solver last: it may refuse
                sim, key = self._sim, self._sim_key
                if sim is None or key != _sim_key(params):
                    sim, key = _make_simulator(params, self.resources), _sim_key(params)
                sim.set_state(state["sim"])
            for name, value in params.items():
                setattr(self, name, value)
            self._sim, self._sim_key = sim, key
            self._inputs, self._inputs_set, self._outputs = inputs, inputs_set, outputs
            self._history = history
            self._start_time = float(state["start_time"])
            self._stale = bool(state["stale"])
            self._stepping = bool(state["stepping"])
            self._init_error = state["init_error"]
            self._last_message = str(state["last_message"])
        except Exception as exc:  # noqa: BLE001
            self._report(f"setFMUstate failed, the instance is unchanged: {exc}",
                         Fmi2Status.error)

    @staticmethod
    def _fmu_state_to_bytes(state) -> bytes:
        """Header (JSON, exact floats) + the solver state (numpy .npz, exact)."""
        try:
            header = {k: v for k, v in state.items() if k != "sim"}
            sim = state.get("sim")
            text = json.dumps(header, allow_nan=True).encode("utf-8")
            body = b"" if sim is None else sim.to_bytes()
            return _STATE_MAGIC + struct.pack("<Q", len(text)) + text + body
        except Exception as exc:  # noqa: BLE001
            text = json.dumps({"format": -1, "error": f"state not serialised: {exc}"})
            return _STATE_MAGIC + struct.pack("<Q", len(text)) + text.encode("utf-8")

    @staticmethod
    def _fmu_state_from_bytes(data) -> dict:
        try:
            data = bytes(data)
            if not data.startswith(_STATE_MAGIC):
                raise ValueError("not a serialised MooringLine state")
            at = len(_STATE_MAGIC)
            (size,) = struct.unpack("<Q", data[at:at + 8])
            header = json.loads(data[at + 8:at + 8 + size].decode("utf-8"))
            body = data[at + 8 + size:]
            header["sim"] = SimulatorState.from_bytes(body) if body else None
            header["history"] = [(t, p) for t, p in header.get("history", [])]
            return header
        except Exception as exc:  # noqa: BLE001
            return {"format": -1, "error": f"state not deserialised: {exc}"}

    # ------------------------------------------------------------ model description
    def to_xml(self, model_options=dict()):
        """pythonfmu's XML plus what it does not write: units, state capabilities,
        Outputs without direct feedthrough, InitialUnknowns."""
        root = super().to_xml(model_options)
        cosim = root.find("CoSimulation")
        for option in ("canHandleVariableCommunicationStepSize", "canGetAndSetFMUstate",
                       "canSerializeFMUstate"):
            cosim.set(option, "true")
        units = Element("UnitDefinitions")
        for name, exponents in UNITS.items():
            SubElement(SubElement(units, "Unit", name=name), "BaseUnit", exponents)
        root.insert(list(root).index(cosim) + 1, units)

        unit_of = {name: unit for name, unit, _ in INPUTS + OUTPUTS}
        unit_of.update({name: p[1] for name, p in PARAMETERS.items() if p[1]})
        index, knowns = {}, []
        for i, node in enumerate(root.find("ModelVariables"), start=1):
            name = node.get("name")
            index[name] = i
            if name in unit_of:
                node.find("Real").set("unit", unit_of[name])
            if node.get("causality") in ("input", "parameter"):
                knowns.append(str(i))
        structure = root.find("ModelStructure")
        for unknown in structure.find("Outputs"):
            unknown.set("dependencies", "")      # no direct feedthrough in doStep
        initial = SubElement(structure, "InitialUnknowns")
        for name, _, _ in OUTPUTS:               # the statics depend on inputs and parameters
            SubElement(initial, "Unknown", index=str(index[name]),
                       dependencies=" ".join(knowns))
        return root

    # ------------------------------------------------------------ internals
    def _params(self) -> dict:
        return {name: getattr(self, name) for name in PARAMETERS}

    def _set_input(self, k: int, value) -> None:
        self._inputs[k] = float(value)
        self._inputs_set[k] = True
        if not self._stepping:
            self._stale = True

    def _set_parameter(self, name: str, value) -> None:
        kind = PARAMETERS[name][0]
        if self._stepping:
            self._report(f"parameter {name} is fixed: {value!r} ignored after initialisation",
                         Fmi2Status.warning)
            return
        setattr(self, name, kind(value))
        self._stale = True

    def _output(self, k: int) -> float:
        if not self._stepping and self._stale:   # asked during initialisation mode
            try:
                self._initialise()
            except Exception as exc:  # noqa: BLE001
                self._fail_init(f"unexpected {type(exc).__name__}: {exc}")
        return float(self._outputs[k])

    def _initialise(self) -> None:
        """Load the config and solve the statics (initialisation mode)."""
        self._stale = False
        params = self._params()
        try:
            sim = _make_simulator(params, self.resources)
            fairlead = sim.model.fairlead.copy()
            for k in range(3):
                if self._inputs_set[k]:
                    fairlead[k] = self._inputs[k]
            result = sim.initialise(fairlead, time=self._start_time)
        except (ValueError, RuntimeError, OSError, ArithmeticError) as exc:
            self._fail_init(str(exc))
            return
        self._sim, self._sim_key = sim, _sim_key(params)
        self._inputs = np.array(fairlead, dtype=float)
        self._history = [(self._start_time, [float(c) for c in fairlead])]
        self._outputs = _outputs_of(result)
        self._init_error = None

    def _fail_init(self, reason: str) -> None:
        self._sim, self._sim_key = None, None
        self._outputs = np.full(len(OUTPUTS), np.nan)
        self._history = []
        self._init_error = reason
        self._report(f"initialisation failed (config {self.config!r}): {reason}",
                     Fmi2Status.error)

    def _step(self, t0: float, h: float) -> str:
        """One communication step; returns '' on success, else why it was refused."""
        sim = self._sim
        if sim is None:
            return f"the line is not initialised: {self._init_error or 'no initialisation'}"
        if not (math.isfinite(t0) and math.isfinite(h) and h > 0.0):
            return "the communication step must be finite and positive"
        for (name, _, _), value in zip(INPUTS, self._inputs):
            if not math.isfinite(value):
                return f"input {name} = {float(value)!r} is not a finite number"
        t_now = sim.state.time
        if abs(t0 - t_now) > 1e-9 * max(1.0, abs(t_now)):
            if len(self._history) != 1:
                return (f"the FMU is at t = {t_now!r} s; set an FMU state to step from "
                        f"another time")
            self._retime(t0)               # first step: the start time the master uses
        target = [float(v) for v in self._inputs]
        t1 = t0 + h
        history = (self._history + [(t1, target)])[-HISTORY:]
        velocity = point_velocity([t for t, _ in history], [p for _, p in history])
        saved = sim.get_state()
        try:
            result = sim.advance(t1, target, velocity=velocity)
        except (ValueError, RuntimeError, ArithmeticError, np.linalg.LinAlgError) as exc:
            return f"fairlead {target} m at t = {t1!r} s: {exc}"
        outputs = _outputs_of(result)
        if not np.all(np.isfinite(outputs)):
            sim.set_state(saved)
            return f"fairlead {target} m at t = {t1!r} s: the solution is not finite"
        self._history = history
        self._outputs = outputs
        return ""

    def _retime(self, t0: float) -> None:
        state = self._sim.get_state()
        state.time = t0
        self._sim.set_state(state)
        self._history = [(t0, self._history[0][1])]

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


# ---------------------------------------------------------------- helpers (no FMI state)
def _read_defaults(resources) -> dict:
    try:
        text = (Path(resources) / DEFAULTS_FILE).read_text(encoding="utf-8")
        data = json.loads(text)
        return {"config": str(data["config"]),
                "fairlead": [float(v) for v in data["fairlead"]]}
    except Exception:  # noqa: BLE001 - a bare source checkout has no defaults file
        return dict(FALLBACK_DEFAULTS)


def _resolve_config(value: str, resources):
    """A config file bundled in the resources, a path, or a bundled case name."""
    if resources:
        bundled = Path(resources) / CONFIGS_DIR / value
        if value and bundled.is_file():
            return load_config(bundled)
    return load_config(value)


def _sim_key(params: dict) -> tuple:
    return tuple(params[name] for name in PARAMETERS)


def _make_simulator(params: dict, resources) -> LineSimulator:
    model = _resolve_config(str(params["config"]), resources)
    return LineSimulator(model, dt_max=params["dt_max"], scheme=params["scheme"],
                         rho_inf=params["rho_inf"], tolerance=params["newton_tolerance"])


def _outputs_of(result) -> np.ndarray:
    return np.array(result_row(result), dtype=float)[_OUTPUT_COLUMNS]
