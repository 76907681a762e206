"""Exceptions raised by moorline.

Every exception pickles and unpickles to an equal object (``==`` compares the type and the
fields), so that a failure on a worker process reaches the caller intact.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np


def equal_values(a: Any, b: Any) -> bool:
    """Equality of two field values: arrays element by element, NaN equal to NaN (a value
    that was not a finite number is what many errors report)."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        try:
            return np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True)
        except TypeError:             # not numbers: no NaN to care about
            return np.array_equal(np.asarray(a), np.asarray(b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(equal_values(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return (type(a) is type(b) and len(a) == len(b)
                and all(equal_values(x, y) for x, y in zip(a, b)))
    try:
        return bool(a == b)
    except (TypeError, ValueError):   # e.g. a list holding arrays
        return repr(a) == repr(b)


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

    def within(self, prefix: str) -> "ConfigError":
        """The same error with ``prefix`` put in front of the field: a section's own
        ``length`` becomes ``sections[2].length`` in the model that holds it."""
        return ConfigError(f"{prefix}.{self.field}" if prefix else self.field, self.value,
                           self.allowed)

    def __reduce__(self):
        return type(self), (self.field, self.value, self.allowed)

    def __eq__(self, other: object) -> bool:
        return (type(other) is type(self) and self.field == other.field
                and self.allowed == other.allowed and equal_values(self.value, other.value))

    def __hash__(self) -> int:
        return hash((type(self), self.field, self.allowed))


class ConvergenceError(RuntimeError):
    """A Newton iteration that did not reach its tolerance.

    Parameters
    ----------
    message : str
    iterations : int
        Iterations taken.
    residual : float
        Largest nodal force residual reached [N].
    time : float or None
        Simulation time of the failed step [s] (dynamics only).
    """

    def __init__(self, message: str, *, iterations: int, residual: float,
                 time: float | None = None):
        self.message = message
        self.iterations = iterations
        self.residual = residual
        self.time = time
        super().__init__(message)

    def __reduce__(self):
        return _convergence_error, (type(self), self.message, self.iterations, self.residual,
                                    self.time)

    def __eq__(self, other: object) -> bool:
        return (type(other) is type(self) and self.message == other.message
                and self.iterations == other.iterations
                and equal_values(self.residual, other.residual) and self.time == other.time)

    def __hash__(self) -> int:
        return hash((type(self), self.message, self.iterations))


def _convergence_error(cls: type, message: str, iterations: int, residual: float,
                       time: float | None) -> ConvergenceError:
    """Unpickle a :class:`ConvergenceError` (its fields are keyword-only)."""
    return cls(message, iterations=iterations, residual=residual, time=time)
