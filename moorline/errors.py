"""Exceptions raised by moorline."""
from __future__ import annotations

from typing import Any


class ConfigError(ValueError):
    """An invalid configuration field.

    Parameters
    ----------
    field : str
        Dotted path of the offending field, e.g. ``sections[1].axial_stiffness``.
    value : Any
        The value that was given.
    allowed : str
        What the field accepts.
    """

    def __init__(self, field: str, value: Any, allowed: str):
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field} = {value!r}: {allowed}")


class ConvergenceError(RuntimeError):
    """A Newton iteration that did not reach its tolerance.

    Attributes
    ----------
    iterations : int
        Iterations taken.
    residual : float
        Largest nodal force residual reached [N].
    time : float or None
        Simulation time of the failed step [s] (dynamics only).
    """

    def __init__(self, message: str, *, iterations: int, residual: float, time: float | None = None):
        self.iterations = iterations
        self.residual = residual
        self.time = time
        super().__init__(message)
