"""One MoorDyn deck in MoorDyn and in moorline: static forces and a prescribed surge.

Not part of the package (it runs MoorDyn and redirects the process's stdout descriptor
while MoorDyn prints): tests and benchmarks import it as ``validation.crosscheck``.

Needs the optional ``moordyn`` package (``pip install moorline[moordyn]``), imported when a
MoorDyn function is called. Both tools read the same file (:mod:`moorline.io.moordyn`) and
follow the same fairlead motion (:mod:`moorline.motions`) about the deck's fairlead:
MoorDyn is given, at each coupling step ``[t, t + dt]``, the position at ``t`` and the chord
velocity to the position at ``t + dt`` (it moves the coupled point linearly from there);
moorline the position and exact velocity at ``t + dt`` (:func:`surge_case`, a cubic Hermite
path). Forces are the line's forces on the fairlead and on the padeye [N]: for MoorDyn the
coupled point's force and the net force on the padeye end node of the first line (its
tension plus the loads lumped on it, as moorline's reactions). Both runs are recorded as a
:class:`~moorline.runs.TimeSeries`.
"""
from __future__ import annotations

import contextlib
import ctypes
import os
import sys
import time
from pathlib import Path

import numpy as np

from moorline.io.moordyn import MoorDynDeck
from moorline.motions import Surge
from moorline.runs import LoadCase, SolverOptions, TimeSeries

#: The channels of a MoorDyn run's series.
MOORDYN_COLUMNS = ("time", "fairlead_x", "fairlead_y", "fairlead_z", "fairlead_fx",
                   "fairlead_fy", "fairlead_fz", "fairlead_tension")


@contextlib.contextmanager
def quiet_stdout():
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

    with quiet_stdout():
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
                  dt: float, *, dtm: float | None = None) -> TimeSeries:
    """MoorDyn from its initial condition along ``surge`` for ``duration`` [s].

    Parameters
    ----------
    path, deck : as :func:`moordyn_static`.
    surge : Surge  the fairlead motion about ``deck.model.fairlead``.
    dt : float  [s]  coupling step (MoorDyn steps with ``dtM`` within it).
    dtm : float, optional  [s]  overrides the deck's ``dtM``.

    Returns
    -------
    TimeSeries  :data:`MOORDYN_COLUMNS` at every coupling point, t = 0 first; ``wall_time``
    excludes MoorDyn's initial conditions.
    """
    import moordyn

    motion = surge.path(deck.model.fairlead)
    system = _moordyn_system(Path(path), motion(0.0)[0], dtm)
    steps = int(round(duration / dt))
    rows = np.empty((steps + 1, len(MOORDYN_COLUMNS)))
    first = np.array(moordyn.GetPointForce(moordyn.GetPoint(system, deck.fairlead_point)))
    rows[0] = [0.0, *motion(0.0)[0], *first, np.linalg.norm(first)]
    start = time.perf_counter()
    try:
        with quiet_stdout():
            for k in range(1, steps + 1):
                t0, t1 = (k - 1) * dt, k * dt
                x0, x1 = motion(t0)[0], motion(t1)[0]
                force = np.array(moordyn.Step(system, x0.tolist(), ((x1 - x0) / dt).tolist(),
                                              t0, dt))
                rows[k] = [t1, *x1, *force, np.linalg.norm(force)]
    finally:
        moordyn.Close(system)
    return TimeSeries(rows, MOORDYN_COLUMNS, wall_time=time.perf_counter() - start)


def surge_case(deck: MoorDynDeck, surge: Surge, duration: float, dt: float,
               **solver) -> LoadCase:
    """The moorline side of the cross-check as a load case for :func:`moorline.runs.run_case`:
    the deck's line from its static equilibrium along ``surge`` for ``duration`` [s], told
    the motion at every coupling step ``dt`` [s] only (``fairlead_path="hermite"``).

    Parameters
    ----------
    **solver
        :class:`~moorline.runs.SolverOptions` (``dt_max``, ``scheme``, ``rho_inf``, ...).
    """
    return LoadCase(line=deck.model, motion=surge, duration=duration, output_dt=dt,
                    solver=SolverOptions(**solver), fairlead_path="hermite",
                    name=f"{deck.model.name} (moorline)")
