"""Drive a moorline FMU from Python through fmpy (host side; not part of what runs inside).

Two layers:

- :func:`simulate`: fmpy's ``simulate_fmu`` for a whole run that *raises*
  :class:`FmuRunError` with the FMU's own reason when the FMU ends the run (a failed
  initialisation, a discarded and terminated doStep). Plain ``simulate_fmu`` then returns
  the rows up to the stop silently; ``moorline fmu run`` is this function on the command line.
- :class:`FmuFile` / :class:`FmuInstance`: one extracted FMU and its instances through
  fmpy's ``FMU2Slave``, stepped by hand, with the channels of a
  :class:`~moorline.fmu.channels.ChannelTable`; :func:`run_series` records a run as a
  :class:`~moorline.runs.TimeSeries`. Used by the demo, the benchmark and the tests::

      fmu = FmuFile.open("MooringLine.fmu")
      line = FmuInstance(fmu, config="xiong2016-D", dt_max=0.1)
      outputs = line.step(0.0, 0.1, [200.0, 0.0, 0.0])   # inputs at t = 0 (standard timing)
      line.close()

:func:`path_reference` is the FMU's computation without the FMU (the same engine, steps and
input path), for tests that compare the FMU with the code it bundles.
"""
from __future__ import annotations

import time as _clock
from ctypes import byref
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .channels import ChannelTable
from .line import LINE_CHANNELS
from .timing import END_OF_STEP, STANDARD, InputHistory

FMI2_DISCARD = 2


class FmuRunError(RuntimeError):
    """The FMU ended the run: ``reason`` is its message, ``time`` [s] where it stopped."""

    def __init__(self, reason: str, time: float | None = None):
        self.reason, self.time = reason, time
        at = "" if time is None else f" at t = {time:.6g} s"
        super().__init__(f"the FMU stopped the run{at}: {reason}")

    def __reduce__(self):
        return (type(self), (self.reason, self.time))


def simulate(fmu_path, *, stop_time: float, step_size: float, start_time: float = 0.0,
             start_values: dict | None = None, input=None, output=None, **options):
    """``fmpy.simulate_fmu`` that raises when the FMU ends the run.

    Parameters
    ----------
    fmu_path : path  the FMU.
    stop_time, step_size, start_time : float  [s]  the communication grid.
    start_values : dict  parameter and input start values by name.
    input : numpy structured array, optional  fmpy's input signal (time, then inputs).
    output : list of str, optional  the variables to record (default: the outputs).
    **options : other keywords of ``simulate_fmu``.

    Returns
    -------
    numpy structured array  fmpy's result, one row per communication point.

    Raises
    ------
    FmuRunError  with the FMU's last error or discard message, when the run stopped before
        ``stop_time`` (fmpy stops at the first doStep the FMU discards as terminated).
    """
    from fmpy import simulate_fmu

    messages: list[tuple[int, str]] = []

    def logger(env, instance, status, category, message):
        messages.append((int(status), message.decode("utf-8", "replace")))

    result = simulate_fmu(str(fmu_path), start_time=start_time, stop_time=stop_time,
                          step_size=step_size, output_interval=step_size,
                          start_values=dict(start_values or {}), input=input, output=output,
                          debug_logging=True, logger=logger, **options)
    reached = float(result["time"][-1]) if len(result) else start_time
    if reached < stop_time - 1e-9 * max(1.0, abs(stop_time)) - 0.5 * step_size:
        reasons = [m for status, m in messages if status >= FMI2_DISCARD]
        raise FmuRunError(reasons[-1] if reasons else "no message from the FMU", reached)
    return result


@dataclass
class FmuFile:
    """An FMU extracted once; its instances share the extracted folder."""

    path: Path
    unzipdir: str
    md: object
    vr: dict

    @classmethod
    def open(cls, path) -> "FmuFile":
        from fmpy import extract, read_model_description
        md = read_model_description(str(path))
        return cls(Path(path), extract(str(path)), md,
                   {v.name: v.valueReference for v in md.modelVariables})

    def start(self, name: str) -> str:
        """The start value of variable ``name`` in the model description."""
        return next(v.start for v in self.md.modelVariables if v.name == name)

    def package(self):
        """The moorline package copy the instances of this FMU run (once one exists)."""
        import sys

        from .bundle import package_name
        return sys.modules[package_name(Path(self.unzipdir) / "resources")]


class FmuInstance:
    """One instance through fmpy's FMU2Slave.

    Parameters are set after instantiation, ``inputs`` (the position inputs at the start) in
    initialisation mode. Log messages are kept in ``messages`` as (status, text), formatted
    by fmpy's native proxy as a C master's printf would. ``timing`` is the FMU's
    ``input_timing`` (passed on as a parameter unless left at None).
    """

    def __init__(self, fmu: FmuFile, name: str = "line", *, start: float = 0.0, inputs=None,
                 initialise: bool = True, channels: ChannelTable = LINE_CHANNELS,
                 **params):
        from fmpy import calloc, free
        from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE,
                               fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                               fmi2CallbackLoggerTYPE)
        self.fmu, self.vr, self.messages = fmu, fmu.vr, []
        self.channels = channels
        self.timing = params.get("input_timing", STANDARD)
        self._in = [self.vr[n] for n in channels.position_names]
        self._out = [self.vr[n] for n in channels.output_names]
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:
            from fmpy.logging import addLoggerProxy
            addLoggerProxy(byref(self.callbacks))
        except Exception:  # noqa: BLE001 - the messages then arrive unformatted
            pass
        self.slave = FMU2Slave(guid=fmu.md.guid, unzipDirectory=fmu.unzipdir,
                               modelIdentifier=fmu.md.coSimulation.modelIdentifier,
                               instanceName=name)
        self.slave.instantiate(callbacks=self.callbacks, loggingOn=True)
        for key, value in params.items():
            if isinstance(value, str):
                self.slave.setString([self.vr[key]], [value])
            elif isinstance(value, (bool, np.bool_)):
                self.slave.setBoolean([self.vr[key]], [bool(value)])
            else:
                self.slave.setReal([self.vr[key]], [float(value)])
        self.slave.setupExperiment(startTime=start)
        self.slave.enterInitializationMode()
        if inputs is not None:
            self.set_inputs(inputs)
        if initialise:
            self.slave.exitInitializationMode()

    def _log(self, env, instance, status, category, message) -> None:
        self.messages.append((status, message.decode("utf-8", "replace")))

    def set_inputs(self, values) -> None:
        self.slave.setReal(self._in, [float(v) for v in values])

    def outputs(self) -> np.ndarray:
        """The outputs [SI] in the channel table's order."""
        return np.array(self.slave.getReal(self._out))

    def step(self, t: float, h: float, inputs) -> np.ndarray:
        """Set the inputs, doStep(t, h); the outputs at t + h."""
        self.set_inputs(inputs)
        self.slave.doStep(t, h)
        return self.outputs()

    def run(self, times, positions, first: int = 1) -> np.ndarray:
        """Steps from ``times[first - 1]`` to ``times[-1]`` along ``positions`` (the values
        at ``times``), given as this instance's timing wants them; the outputs after each."""
        late = self.timing == END_OF_STEP
        return np.array([self.step(times[k - 1], times[k] - times[k - 1],
                                   positions[k] if late else positions[k - 1])
                         for k in range(first, len(times))])

    def text(self) -> str:
        return "\n".join(message for _, message in self.messages)

    def close(self) -> None:
        self.slave.terminate()
        self.slave.freeInstance()


def run_series(fmu: FmuFile, times, positions, **params):
    """A whole run from rest at ``positions[0]``, recorded as a time series; a discarded
    doStep ends it early.

    Parameters
    ----------
    fmu : FmuFile
    times : sequence of float  [s]  communication points, the start first.
    positions : (n, 3) array_like  [m]  the position inputs' values at ``times``.
    **params : the FMU's parameters (its defaults otherwise).

    Returns
    -------
    series : moorline.runs.TimeSeries  rows up to the last good step (the recorded
        positions are the master's values); ``wall_time`` [s] is that of the steps.
    error : str or None  the FMU's message for the discarded step.
    """
    from fmpy.fmi1 import FMICallException

    from ..runs import TimeSeries

    line = FmuInstance(fmu, start=float(times[0]), inputs=positions[0], **params)
    late = line.timing == END_OF_STEP
    rows, error = [line.outputs()], None
    t0 = _clock.perf_counter()
    try:
        for k in range(1, len(times)):
            rows.append(line.step(times[k - 1], times[k] - times[k - 1],
                                  positions[k] if late else positions[k - 1]))
    except FMICallException:
        error = line.messages[-1][1] if line.messages else "doStep discarded"
    finally:
        wall = _clock.perf_counter() - t0
        line.close()
    n = len(rows)
    table = np.column_stack([np.asarray(times)[:n], np.asarray(positions)[:n], rows])
    return TimeSeries(rows=table.tolist(), wall_time=wall), error


def run_fmu(fmu: FmuFile, times, positions, **params) -> np.ndarray:
    """The outputs of :func:`run_series` at every time, the initial ones first;
    FmuRunError when a doStep is discarded."""
    series, error = run_series(fmu, times, positions, **params)
    if error is not None:
        raise FmuRunError(error, series.rows[-1][0])
    n_in = len(LINE_CHANNELS.positions)
    return np.array(series.rows)[:, 1 + n_in:]


def path_reference(config: str, times, positions, *, timing: str = STANDARD,
                   **solver) -> np.ndarray:
    """The line FMU's computation without the FMU: the same engine, communication points
    and input path (:class:`~moorline.fmu.timing.InputHistory`).

    Parameters
    ----------
    config : str  bundled case name or config file.
    times : sequence of float  [s]  communication points, the start first.
    positions : (n, 3) array_like  [m]  the master's values at ``times``; the run starts at
        rest at ``positions[0]``.
    timing : "standard" or "end_of_step".
    **solver : the FMU's solver parameters (its defaults otherwise).

    Returns
    -------
    ndarray (n, outputs)  [SI]  the outputs at every time, the initial ones first.
    """
    from .line import LineEngine
    return engine_reference(LineEngine, config, times, positions, timing=timing, **solver)


def engine_reference(engine, config: str, times, positions, *, timing: str = STANDARD,
                     **solver) -> np.ndarray:
    """:func:`path_reference` for any FMU engine (:class:`moorline.fmu.adapter.Engine`,
    e.g. a :func:`moorline.fmu.system.system_engine`): its outputs at every time, with
    ``positions`` (n, inputs) the master's values of its position inputs."""
    params = {p.name: p.default for p in engine.parameters()}
    params.update(solver, config=config)
    model = engine.load_model(config)
    sim = engine(params, model)
    channels = engine.channels
    history = InputHistory(timing)
    history.start(float(times[0]), positions[0])
    rows = [channels.output_values(sim.initialise(np.asarray(positions[0], float),
                                                  float(times[0])))]
    late = timing == END_OF_STEP
    for k in range(1, len(times)):
        t0, h = float(times[k - 1]), float(times[k] - times[k - 1])
        target, velocity, entries = history.step_end(
            t0, h, positions[k] if late else positions[k - 1])
        rows.append(channels.output_values(sim.advance(t0 + h, target, velocity)))
        history.commit(entries)
    return np.array(rows)
