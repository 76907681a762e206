"""Declared channel tables: each FMU variable, CSV column and harness column declared once.

A :class:`Channel` is a real-valued signal with its name, unit, description, causality and,
for outputs, how it is read from a result object. A :class:`ChannelTable` is the ordered
tuple of a model's channels; the FMU adapter (:mod:`moorline.fmu.adapter`) registers its
variables from it, the time-series CSV writes its columns from it and the fmpy harness
(:mod:`moorline.fmu.host`) gets and sets values by its names. A :class:`Parameter` is a
fixed FMU parameter (a Real or a String) with its default.

Nothing here imports pythonfmu or the solver: the core (``moorline.runs``) uses the
tables too.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Iterable

import numpy as np

INPUT = "input"
OUTPUT = "output"


@dataclass(frozen=True)
class Channel:
    """One real-valued signal.

    Attributes
    ----------
    name : str  variable and column name.
    unit : str  SI unit ("m", "N", "m/s", ...).
    description : str  one line, without the unit.
    causality : str  "input" (set by the master) or "output" (read from a result).
    read : callable(result) -> float, optional  how the value is read from a result: required
        for an output; for an input, where the model actually is (the recorded column).
    derivative_of : str, optional  for a velocity input: the name of the position input it
        is the time derivative of (used only when the master connects it).
    lazy : bool  an output whose value the result computes when first read (the touchdown
        point): an FMU reads it when a master asks for it, not after every step.
    component : int, optional  ``read`` gives a vector (a 3-vector of the result) and the
        channel's value is this component of it. Channels that share one ``read`` function
        object (x, y and z of a force) are then read with one call per result
        (:meth:`ChannelTable.reader`).
    """

    name: str
    unit: str
    description: str
    causality: str = OUTPUT
    read: Callable[[Any], float] | None = None
    derivative_of: str | None = None
    lazy: bool = False
    component: int | None = None

    def __post_init__(self):
        if self.causality not in (INPUT, OUTPUT):
            raise ValueError(f"channel {self.name}: causality {self.causality!r} is not "
                             f"'input' or 'output'")
        if self.causality == OUTPUT and self.read is None:
            raise ValueError(f"output channel {self.name} needs a read function")

    def value(self, result) -> float:
        """The channel's value in ``result`` (a Python float)."""
        value = self.read(result)
        return float(value if self.component is None else value[self.component])


@dataclass(frozen=True)
class Parameter:
    """A fixed FMU parameter: ``kind`` is float (an FMI Real), bool (an FMI Boolean) or
    str (an FMI String)."""

    name: str
    kind: type
    description: str
    default: Any
    unit: str | None = None


class ChannelTable:
    """An ordered, immutable table of channels.

    Parameters
    ----------
    channels : iterable of Channel  unique names; inputs and outputs in any order.
    """

    def __init__(self, channels: Iterable[Channel]):
        self.channels: tuple[Channel, ...] = tuple(channels)
        names = [c.name for c in self.channels]
        if len(set(names)) != len(names):
            raise ValueError(f"duplicate channel names in {names}")
        self.names: tuple[str, ...] = tuple(names)
        self.inputs: tuple[Channel, ...] = tuple(c for c in self.channels
                                                 if c.causality == INPUT)
        self.outputs: tuple[Channel, ...] = tuple(c for c in self.channels
                                                  if c.causality == OUTPUT)
        #: position inputs (the path the FMU follows) and their optional velocity inputs
        self.positions: tuple[Channel, ...] = tuple(c for c in self.inputs
                                                    if c.derivative_of is None)
        by_position = {c.derivative_of: c for c in self.inputs if c.derivative_of}
        unknown = set(by_position) - {c.name for c in self.positions}
        if unknown:
            raise ValueError(f"velocity inputs of unknown positions: {sorted(unknown)}")
        self.velocities: tuple[Channel | None, ...] = tuple(by_position.get(c.name)
                                                            for c in self.positions)
        #: the channels a result has a value for: the time-series columns after ``time``
        self.recorded: tuple[Channel, ...] = tuple(c for c in self.channels if c.read)
        self._read_all = self.reader(range(len(self.outputs)))
        #: positions in :attr:`outputs` of the outputs read after every step, and of the lazy
        self.eager_indices: tuple[int, ...] = tuple(k for k, c in enumerate(self.outputs)
                                                    if not c.lazy)
        self.lazy_indices: tuple[int, ...] = tuple(k for k, c in enumerate(self.outputs)
                                                   if c.lazy)
        self._read_recorded = _reader(self.recorded)

    def __iter__(self):
        return iter(self.channels)

    def __len__(self) -> int:
        return len(self.channels)

    def __getitem__(self, name: str) -> Channel:
        return self.channels[self.names.index(name)]

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.outputs)

    @property
    def position_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.positions)

    @property
    def recorded_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.recorded)

    def output_values(self, result) -> np.ndarray:
        """The outputs of ``result``, in table order [SI]."""
        return np.array(self.output_list(result), dtype=float)

    def output_list(self, result, indices=None) -> list[float]:
        """:meth:`output_values` as a list of Python floats (what an FMU serves); only the
        outputs at ``indices`` (positions in :attr:`outputs`) when given."""
        if indices is None:
            return self._read_all(result)
        return self.reader(indices)(result)

    def reader(self, indices) -> Callable[[Any], list[float]]:
        """A function of a result giving the outputs at ``indices`` (positions in
        :attr:`outputs`) as Python floats: what :meth:`output_list` gives, with each read
        function called once per result (the components of a vector read from one
        ``tolist``). Make it once; call it per step."""
        return _reader([self.outputs[k] for k in indices])

    def recorded_values(self, result) -> list[float]:
        """The :attr:`recorded` channels of ``result`` (a time-series row after its time)."""
        return self._read_recorded(result)

    def subset(self, names: Iterable[str]) -> "ChannelTable":
        """The channels named, in the order given."""
        return ChannelTable(self[name] for name in names)


def _reader(channels) -> Callable[[Any], list[float]]:
    """The values of ``channels`` in a result, as :meth:`Channel.value` gives them one by
    one, with one call of a vector's read function for each run of its components
    (channels next to each other that share the read function, components ascending)."""
    runs: list[list] = []       # [read, first component, last + 1] or [read, None, None]
    for channel in channels:
        run = runs[-1] if runs else None
        if (channel.component is not None and run is not None and run[0] is channel.read
                and run[2] == channel.component):
            run[2] += 1
        else:
            runs.append([channel.read, channel.component,
                         None if channel.component is None else channel.component + 1])
    runs = tuple((read, start, stop) for read, start, stop in runs)

    def read_all(result) -> list[float]:
        out = []                # a loop, not comprehensions (this runs per step)
        for read, start, stop in runs:
            value = read(result)
            if start is None:
                out.append(float(value))
            elif type(value) is np.ndarray and value.dtype.kind == "f":
                out += value.tolist()[start:stop]
            else:
                out += map(float, value[start:stop])
        return out
    return read_all
