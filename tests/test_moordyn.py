"""Cross-validation against MoorDyn: both tools read the same deck.

Decks (tests/data): Case D of the paper (no soil, seabed at the padeye, 36 segments) and a
catenary of three studless chain sizes in 100 m water with 370 m of ground chain on the
seabed (55 segments). Both carry an axial damping ratio of 0.5 (``BA = -0.5``): without it
MoorDyn's explicit RK4 keeps the axial modes of the stiff chain ringing after every snap
(+-2% on the fairlead tension of Case D at 6 m / 10 s) and its peak does not converge with
dtM (5877, 5886, 5949, 5941 kN at dtM = 0.5, 0.25, 0.125, 0.0625 ms), while moorline's
generalised-alpha damps them numerically. Their OPTIONS select MoorDyn's dynamic
initial-condition solver (``ICgenDynamic 1``, ``TmaxIC 300``, ``threshIC 1e-5``), which
settles the damped lines to 2e-5 of the fairlead tension.

Forces are the line's forces on the fairlead and the padeye; MoorDyn's are the coupled
point's force and the net force on the padeye end node (see :mod:`validation.crosscheck`).
"""
from __future__ import annotations

import shutil
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest

from optional_deps import require  # noqa: E402

moordyn = require("moordyn")

from moorline import solve_static  # noqa: E402
from validation.crosscheck import moordyn_static, moordyn_surge, surge_case  # noqa: E402
from moorline.io.moordyn import read_moordyn, read_moordyn_deck  # noqa: E402
from moorline.motions import Surge  # noqa: E402
from moorline.runs import run_case  # noqa: E402

DATA = Path(__file__).parent / "data"
DECKS = {"case-D": "xiong2016-D-zeta05.dat", "catenary": "catenary-3chain.dat"}
#: Prescribed surge per deck: amplitude [m], period [s].
SURGES = {"case-D": (6.0, 10.0), "catenary": (4.0, 14.0)}
#: Coupling step of both tools [s] (the tension is sampled there).
COUPLING_DT = 0.01


@pytest.fixture
def deck_file(tmp_path):
    """Copy a deck to tmp_path (MoorDyn writes its output beside the deck)."""
    def copy(key: str) -> Path:
        return Path(shutil.copy(DATA / DECKS[key], tmp_path))
    return copy


@pytest.mark.parametrize("key", ["case-D", pytest.param("catenary", marks=pytest.mark.slow)])
def test_static_forces_match_moordyn(deck_file, key):
    """Fairlead tension within 2e-4, anchor tension within 1e-3, fairlead force components
    within 2e-4 of the fairlead tension, of MoorDyn's.

    Achieved: fairlead 2.0e-5 (Case D) and 3.9e-5 (catenary), anchor 3.5e-6 and 2.0e-4,
    components 2.8e-5 and 5.2e-5; MoorDyn's dynamic initial condition stops when the tensions
    change by less than threshIC = 1e-5 per check, so it settles to about 2e-5. The
    tolerances are about 5 times the worst achieved.
    """
    path = deck_file(key)
    deck = read_moordyn_deck(path)
    ours = solve_static(deck.model)
    fairlead, anchor = moordyn_static(path, deck)
    assert np.linalg.norm(fairlead) == pytest.approx(ours.fairlead_tension, rel=2e-4)
    assert np.linalg.norm(anchor) == pytest.approx(ours.anchor_tension, rel=1e-3)
    np.testing.assert_allclose(fairlead, ours.fairlead_force, atol=2e-4 * ours.fairlead_tension)


#: Tolerance on the last period's peak fairlead tension against MoorDyn's, per deck: about 3
#: times the achieved 0.095% (Case D) and 0.46% (the catenary, whose touchdown node lands
#: on MoorDyn's penalty seabed between the two tools' steps).
SURGE_PEAK_TOLERANCE = {"case-D": 3e-3, "catenary": 1e-2}


@pytest.mark.slow
@pytest.mark.parametrize("key", DECKS)
def test_surge_matches_moordyn(deck_file, key):
    """x = x0 + r(t) a sin(2 pi t / T) after a one-period smooth ramp, two more periods: max
    fairlead tension of the last period within :data:`SURGE_PEAK_TOLERANCE`, its mean within
    0.1% (achieved 0.026% and 0.007%) of MoorDyn's, MoorDyn at the deck's dtM (1 ms), where
    halving dtM changes its peak by < 0.2% (achieved 5e-7 and 8e-6)."""
    path = deck_file(key)
    deck = read_moordyn_deck(path)
    amplitude, period = SURGES[key]
    motion = Surge(amplitude, period)
    duration = 3 * period
    theirs = moordyn_surge(path, deck, motion, duration, COUPLING_DT)
    finer = moordyn_surge(path, deck, motion, duration, COUPLING_DT, dtm=deck.dt_max / 2)
    ours = run_case(surge_case(deck, motion, duration, COUPLING_DT, dt_max=0.05)).statistics
    peak, mean = (theirs.last_period_stats(period)["fairlead_tension"][s] for s in ("max", "mean"))
    assert finer.last_period_stats(period)["fairlead_tension"]["max"] == pytest.approx(
        peak, rel=0.002)
    our_peak, our_mean = (ours["fairlead_tension"][s] for s in ("max", "mean"))
    assert our_peak == pytest.approx(peak, rel=SURGE_PEAK_TOLERANCE[key])
    assert our_mean == pytest.approx(mean, rel=1e-3)


@pytest.mark.unit
def test_moordyn_reads_the_soil_extension(tmp_path):
    """MoorDyn warns "Unrecognized option" about the Soil* options and reads the deck."""
    path = Path(shutil.copy(str(files("moorline") / "cases" / "xiong2016-A.dat"), tmp_path))
    assert read_moordyn(path).soil is not None
    system = moordyn.Create(str(path))
    try:
        assert moordyn.GetNumberLines(system) == 4
    finally:
        moordyn.Close(system)
