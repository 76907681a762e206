"""One MoorDyn deck in MoorDyn and in moorline: static forces and a prescribed surge.

Needs the optional ``moordyn`` package (``pip install moorline[moordyn]``), imported when a
MoorDyn function is called. Both tools read the same file (:mod:`moorline.io.moordyn`) and
follow the same fairlead path, a :class:`~moorline.prescribed.Surge` about the deck's
fairlead: MoorDyn is given, at each coupling step ``[t, t + dt]``, the position at ``t`` and
the chord velocity to the position at ``t + dt`` (it moves the coupled point linearly from
there), moorline the position and exact velocity at ``t + dt`` (a cubic Hermite path). Forces are the line's forces on the fairlead and on the padeye [N]:
for MoorDyn the coupled point's force and the net force on the padeye end node of the first
line (its tension plus the loads lumped on it, as moorline's reactions).
"""
from __future__ import annotations

import contextlib
import ctypes
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .dynamics import LineSimulator
from .io.moordyn import MoorDynDeck
from .prescribed import Surge


@dataclass
class SurgeRun:
    """Fairlead tension time series of one run.

    Attributes
    ----------
    time : ndarray  [s]
    fairlead_tension : ndarray  [N]
    wall : float  [s]  wall-clock time of the run (initial conditions excluded).
    """

    time: np.ndarray
    fairlead_tension: np.ndarray
    wall: float

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        return float(self.time[-1] - self.time[0]) / self.wall

    def last_period(self, period: float) -> tuple[float, float]:
        """Max and mean fairlead tension over the last ``period`` [N]."""
        last = self.time > self.time[-1] - period + 1e-9
        tension = self.fairlead_tension[last]
        return float(tension.max()), float(tension.mean())


@contextlib.contextmanager
def _quiet_stdout():
    """Send file descriptor 1 to /dev/null: MoorDyn prints its banner and a progress line
    at every step there, whatever its verbosity."""
    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        ctypes.CDLL(None).fflush(None)
        os.dup2(saved, 1)
        os.close(devnull)
        os.close(saved)


def _moordyn_system(path: Path, x0: np.ndarray, dtm: float | None):
    """A MoorDyn system of ``path`` at its initial conditions with the fairlead at ``x0``."""
    import moordyn

    with _quiet_stdout():
        system = moordyn.Create(str(path))
        moordyn.SetVerbosity(system, moordyn.LEVEL_ERR)
        if dtm is not None:
            moordyn.SetDt(system, float(dtm))
        moordyn.Init(system, x0.tolist(), [0.0, 0.0, 0.0])
    return system


def _anchor_force(system, deck: MoorDynDeck) -> np.ndarray:
    """Net force on the padeye end node of the first line [N] (the line's force on the
    padeye)."""
    import moordyn

    line = moordyn.GetLine(system, deck.line_ids[0])
    node = moordyn.GetLineN(line) if deck.flipped[0] else 0
    return np.array(moordyn.GetLineNodeForce(line, node))


def moordyn_static(path: str | Path, deck: MoorDynDeck, *, dtm: float | None = None
                   ) -> tuple[np.ndarray, np.ndarray]:
    """MoorDyn's initial condition (its static solution) for the deck at ``path``.

    Parameters
    ----------
    path : str or Path
        The MoorDyn input file; MoorDyn writes its output files beside it.
    deck : MoorDynDeck
        The same file read by :func:`moorline.io.moordyn.read_moordyn_deck`.
    dtm : float, optional  [s]
        Overrides the deck's ``dtM`` (MoorDyn's initial-condition solvers step with it).

    Returns
    -------
    fairlead_force, anchor_force : ndarray (3,)  [N]
    """
    import moordyn

    system = _moordyn_system(Path(path), deck.model.fairlead, dtm)
    try:
        fairlead = np.array(moordyn.GetPointForce(moordyn.GetPoint(system, deck.fairlead_point)))
        return fairlead, _anchor_force(system, deck)
    finally:
        moordyn.Close(system)


def moordyn_surge(path: str | Path, deck: MoorDynDeck, surge: Surge, duration: float,
                  dt: float, *, dtm: float | None = None) -> SurgeRun:
    """MoorDyn from its initial condition along ``surge`` for ``duration`` [s].

    Parameters
    ----------
    path, deck : as :func:`moordyn_static`.
    surge : Surge  the fairlead motion about ``deck.model.fairlead``.
    dt : float  [s]  coupling step (MoorDyn steps with ``dtM`` within it).
    dtm : float, optional  [s]  overrides the deck's ``dtM``.
    """
    import moordyn

    motion = surge.path(deck.model.fairlead)
    system = _moordyn_system(Path(path), motion(0.0)[0], dtm)
    steps = int(round(duration / dt))
    times = dt * np.arange(1, steps + 1)
    tension = np.empty(steps)
    start = time.perf_counter()
    try:
        with _quiet_stdout():
            for k, t1 in enumerate(times):
                t0 = t1 - dt
                x0 = motion(t0)[0]
                chord = (motion(t1)[0] - x0) / dt
                force = moordyn.Step(system, x0.tolist(), chord.tolist(), t0, dt)
                tension[k] = math.sqrt(sum(f * f for f in force))
    finally:
        moordyn.Close(system)
    return SurgeRun(times, tension, time.perf_counter() - start)


def moorline_surge(deck: MoorDynDeck, surge: Surge, duration: float, dt: float,
                   **simulator) -> SurgeRun:
    """moorline from the static equilibrium along ``surge`` for ``duration`` [s].

    Parameters
    ----------
    deck : MoorDynDeck  the deck read by moorline.
    surge : Surge  the fairlead motion about ``deck.model.fairlead``.
    dt : float  [s]  coupling step (one :meth:`LineSimulator.advance` call).
    **simulator
        Keyword arguments of :class:`~moorline.dynamics.LineSimulator` (``dt_max``,
        ``scheme``, ``rho_inf``, ...).
    """
    motion = surge.path(deck.model.fairlead)
    sim = LineSimulator(deck.model, **simulator)
    sim.initialise(motion(0.0)[0])
    steps = int(round(duration / dt))
    times = dt * np.arange(1, steps + 1)
    tension = np.empty(steps)
    start = time.perf_counter()
    for k, t1 in enumerate(times):
        position, velocity, _ = motion(t1)
        tension[k] = sim.advance(t1, position, velocity).fairlead_tension
    return SurgeRun(times, tension, time.perf_counter() - start)
