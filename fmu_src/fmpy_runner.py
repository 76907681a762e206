"""Drive MooringLine.fmu from Python through fmpy (host side; not part of the FMU).

Used by the demo, the FMU benchmark and the tests::

    fmu = FmuFile.open("MooringLine.fmu")
    line = FmpyLine(fmu, config="xiong2016-D", dt_max=0.1)
    forces = line.step(0.0, 0.1, [200.1, 0.0, 0.0])      # fairlead position at t = 0.1 s
    line.close()

Input timing: the fairlead position set before ``doStep(t, h)`` is where the fairlead is at
``t + h`` (the end of the step); see ``moorline_fmu_path`` for the path in between. fmpy's
``simulate_fmu`` and libcosim set the inputs to their values at ``t``, which makes the line
follow them one communication step late; these helpers pass the position at ``t + h``.

The FMU's variables are named after moorline's time-series columns
(:data:`moorline.prescribed.COLUMNS`): a run is recorded as a
:class:`moorline.prescribed.TimeSeries` row by row, time, inputs, outputs.
"""
from __future__ import annotations

import time as _clock
from ctypes import byref
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from moorline.dynamics import LineSimulator
from moorline.io.config import load_config
from moorline.prescribed import COLUMNS, Surge, TimeSeries, result_row
from moorline.results import LineResult
from moorline_fmu_path import point_velocity

#: The FMU's inputs and outputs: the time-series columns after ``time``, in their order.
INPUTS = COLUMNS[1:4]
#: Where the outputs stand in a time-series row.
OUTPUT_COLUMNS = slice(4, None)
OUTPUTS = COLUMNS[OUTPUT_COLUMNS]


def fairlead_positions(surge: Surge, x0, times) -> np.ndarray:
    """Fairlead positions along a surge at sample times.

    Parameters
    ----------
    surge : moorline.prescribed.Surge
    x0 : (3,) array_like  [m]  fairlead at rest.
    times : sequence of float  [s]

    Returns
    -------
    ndarray (n, 3)  [m]  the exact positions of ``surge.path(x0)``.
    """
    path = surge.path(np.asarray(x0, dtype=float))
    return np.array([path(float(t))[0] for t in times])


def outputs_of(result: LineResult) -> np.ndarray:
    """The FMU's outputs [N, m] of a moorline result, in :data:`OUTPUTS` order."""
    return np.array(result_row(result)[OUTPUT_COLUMNS])


def direct_run(config: str, times, positions, *, c1: bool = True, **solver) -> np.ndarray:
    """The FMU's computation without the FMU: the same steps and the same fairlead path.

    Parameters
    ----------
    config : str  bundled case name or config file.
    times : sequence of float  [s]  communication points, the start first.
    positions : (n, 3) array_like  [m]  fairlead at ``times``; the run starts at rest there.
    c1 : bool  the FMU's C1 path (:func:`moorline_fmu_path.point_velocity`); False: straight
        lines between the points.
    **solver : keywords of :class:`~moorline.dynamics.LineSimulator` (its defaults otherwise,
        as the FMU's parameters).

    Returns
    -------
    ndarray (n, len(OUTPUTS))  [N, m]  the outputs at every time, the initial ones first.
    """
    sim = LineSimulator(load_config(config), **solver)
    rows = [outputs_of(sim.initialise(positions[0], time=float(times[0])))]
    for k in range(1, len(times)):
        lo = max(0, k - 2)
        velocity = point_velocity(times[lo:k + 1], positions[lo:k + 1]) if c1 else None
        rows.append(outputs_of(sim.advance(float(times[k]), positions[k], velocity=velocity)))
    return np.array(rows)


@dataclass
class FmuFile:
    """An FMU extracted once; instances share the extracted folder."""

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


class FmpyLine:
    """One MooringLine instance through fmpy's FMU2Slave.

    Parameters are set after instantiation, ``inputs`` (the initial fairlead) in
    initialisation mode. Log messages are kept in ``messages`` as (status, text), formatted
    by fmpy's native proxy as a C master's printf would.
    """

    def __init__(self, fmu: FmuFile, name: str = "line", *, start: float = 0.0, inputs=None,
                 initialise: bool = True, **params):
        from fmpy import calloc, free
        from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE,
                               fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                               fmi2CallbackLoggerTYPE)
        self.fmu, self.vr, self.messages = fmu, fmu.vr, []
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

    def set_inputs(self, position) -> None:
        self.slave.setReal([self.vr[n] for n in INPUTS], [float(v) for v in position])

    def outputs(self) -> np.ndarray:
        """The outputs [N, m] in :data:`OUTPUTS` order."""
        return np.array(self.slave.getReal([self.vr[n] for n in OUTPUTS]))

    def step(self, t: float, h: float, position) -> np.ndarray:
        """doStep(t, h) with the fairlead arriving at ``position`` at t + h; the outputs."""
        self.set_inputs(position)
        self.slave.doStep(t, h)
        return self.outputs()

    def run(self, times, positions, first: int = 1) -> np.ndarray:
        """Steps from ``times[first - 1]`` to ``times[-1]``; the outputs after each."""
        return np.array([self.step(times[k - 1], times[k] - times[k - 1], positions[k])
                         for k in range(first, len(times))])

    def text(self) -> str:
        return "\n".join(message for _, message in self.messages)

    def close(self) -> None:
        self.slave.terminate()
        self.slave.freeInstance()


def run_series(fmu: FmuFile, times, positions, **params) -> tuple[TimeSeries, str | None]:
    """A whole run from rest at ``positions[0]``, recorded as a time series; a discarded
    doStep ends it early.

    Parameters
    ----------
    fmu : FmuFile
    times : sequence of float  [s]  communication points, the start first.
    positions : (n, 3) array_like  [m]  fairlead at ``times``.
    **params : the FMU's parameters (its defaults otherwise).

    Returns
    -------
    series : moorline.prescribed.TimeSeries  rows up to the last good step; ``wall_time``
        [s] is that of the steps (not of instantiation and statics).
    error : str or None  the FMU's message for the discarded step.
    """
    from fmpy.fmi1 import FMICallException

    line = FmpyLine(fmu, start=float(times[0]), inputs=positions[0], **params)
    rows, error = [line.outputs()], None
    t0 = _clock.perf_counter()
    try:
        for k in range(1, len(times)):
            rows.append(line.step(times[k - 1], times[k] - times[k - 1], positions[k]))
    except FMICallException:
        error = line.messages[-1][1] if line.messages else "doStep discarded"
    finally:
        wall = _clock.perf_counter() - t0
        line.close()
    n = len(rows)
    table = np.column_stack([times[:n], positions[:n], rows])
    return TimeSeries(rows=table.tolist(), wall_time=wall), error


def run_fmu(fmu: FmuFile, times, positions, **params) -> np.ndarray:
    """The outputs [N, m] of :func:`run_series` at every time, the initial ones first;
    RuntimeError when a doStep is discarded."""
    series, error = run_series(fmu, times, positions, **params)
    if error is not None:
        raise RuntimeError(f"doStep discarded: {error}")
    return np.array(series.rows)[:, OUTPUT_COLUMNS]
