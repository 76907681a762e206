"""The OC4 mooring against MoorPy's System and MoorDyn's coupled body, both run here on the
bundled MoorDyn deck ``oc4-semi-moordyn`` (the same lines, points and body).

MoorPy solves each line as the continuous elastic catenary on a rigid seabed; moorline and
MoorDyn lump it into 20 segments of 41.8 m. The lumped chain's stiffness converges to the
catenary's as the segments shrink, but slowly near the touchdown point, which falls between
nodes: at 20 segments moorline's surge stiffness is 3.7% above MoorPy's and the surge-pitch
coupling 11% below (the pretension agrees to 0.15%). Against MoorPy the lines are therefore
cut 32 times finer (1.3 m segments; measured: Kxx within 0.12%, Kx-pitch within 0.34%),
against MoorDyn they keep the deck's 20 segments: the same discretisation.
"""
from __future__ import annotations

import shutil
from importlib.resources import as_file, files
from pathlib import Path

import numpy as np
import pytest

from moorline.mesh import refined
from moorline.system import MooringSystem, SystemStatics, load_system
from optional_deps import require

pytestmark = [pytest.mark.validation, pytest.mark.slow]

DECK = "oc4-semi-moordyn.dat"
#: Surge offsets of the restoring-force comparison [m].
SURGES = (5.0, 10.0, 20.0)


@pytest.fixture
def deck(tmp_path) -> Path:
    """The bundled deck copied to tmp_path (MoorDyn and MoorPy write beside it)."""
    with as_file(files("moorline") / "cases" / "systems" / DECK) as path:
        return Path(shutil.copy(path, tmp_path))


def _fine_system() -> MooringSystem:
    system = load_system("oc4-semi-moordyn")
    return MooringSystem(lines=tuple(refined(line, 32) for line in system.lines),
                         fairleads=system.fairleads, euler_order=system.euler_order)


def _moorpy(deck: Path):
    moorpy = require("moorpy")
    system = moorpy.System(file=str(deck))
    system.initialize()
    system.solveEquilibrium()
    return system


def test_pretension_stiffness_and_restoring_force_match_moorpy(deck):
    """Fairlead tensions, the 6x6 stiffness at rest and the restoring force and pitch
    moment at 5, 10 and 20 m surge within 1% of MoorPy's (the issue's tolerance). Entries
    of the 6x6 that vanish by symmetry (MoorPy's are below 1e-5 of the largest scaled
    entry) must vanish in moorline too, to 1e-5: the deck's anchor coordinates, rounded to
    0.1 mm, break the three-fold symmetry at 1e-6."""
    mp_system = _moorpy(deck)
    body = mp_system.bodyList[0]
    statics = SystemStatics(_fine_system())
    rest = statics.solve()
    for ours, theirs in zip(rest.lines, mp_system.lineList):
        assert ours.fairlead_tension == pytest.approx(theirs.TB, rel=0.01)
        assert ours.anchor_tension == pytest.approx(theirs.TA, rel=0.01)
    arm = 40.868
    scale = np.diag([1, 1, 1, 1 / arm, 1 / arm, 1 / arm])
    ours_k = scale @ statics.stiffness() @ scale
    theirs_k = scale @ np.asarray(body.getStiffnessA(lines_only=True)) @ scale
    zero = np.abs(theirs_k) < 1e-5 * np.max(np.abs(theirs_k))
    assert np.all(np.abs(ours_k[zero]) < 1e-5 * np.max(np.abs(theirs_k)))
    np.testing.assert_allclose(ours_k[~zero], theirs_k[~zero], rtol=0.01)
    for surge in SURGES:
        pose = np.array([surge, 0, 0, 0, 0, 0])
        body.setPosition(pose)
        mp_system.solveEquilibrium()
        theirs = np.asarray(body.getForces(lines_only=True))
        ours = statics.solve(pose).load
        for k in (0, 2, 4):                      # surge force, heave force, pitch moment
            assert ours[k] == pytest.approx(theirs[k], rel=0.01)


def _moordyn_load(deck: Path, pose: np.ndarray) -> np.ndarray:
    """MoorDyn's force and moment on its coupled body at ``pose``, from its initial-
    condition solve with the body held there (the deck's dynamic relaxation to 1e-5)."""
    moordyn = require("moordyn")
    from validation.crosscheck import quiet_stdout

    with quiet_stdout():
        system = moordyn.Create(str(deck))
        try:
            moordyn.SetVerbosity(system, moordyn.LEVEL_ERR)
            moordyn.Init(system, pose.tolist(), [0.0] * 6)
            load = np.array(moordyn.GetBodyForce(moordyn.GetBody(system, 1)))
        finally:
            moordyn.Close(system)
    return load


@pytest.mark.parametrize("pose", [np.zeros(6), np.array([10.0, 0, 0, 0, 0, 0]),
                                  np.array([10.0, -4.0, 1.0, 0.03, -0.05, 0.1])],
                         ids=["rest", "surge-10m", "tilted"])
def test_force_and_moment_match_moordyn(deck, pose):
    """Force and moment about the reference point within 1% of MoorDyn's (the issue's
    tolerance), the same 20-segment lines and MoorDyn's Euler order (xyz, the deck's):
    the force and moment vectors within 1% in norm (the moment where it is not a
    cancellation, i.e. not at rest), and every component within 1% of the sum of the
    lines' absolute contributions to it, which is the component's own size where the
    lines add up and the size of what cancels where they do not (the moment at rest,
    Mx at the tilted pose: 2.4% of its small net value, 2e-4 of the lines' moments).
    Measured: Fz 0.22% at rest, Fx, Fz 0.07%, My 0.26% at 10 m surge."""
    theirs = _moordyn_load(deck, pose)
    result = SystemStatics(load_system("oc4-semi-moordyn")).solve(pose)
    ours = result.load
    contributions = []
    for line in result.lines:
        arm = line.result.positions[-1] - pose[:3]
        contributions.append(np.concatenate([line.fairlead_force,
                                             np.cross(arm, line.fairlead_force)]))
    scale = np.sum(np.abs(contributions), axis=0)
    assert np.all(np.abs(ours - theirs) <= 0.01 * scale)
    assert np.linalg.norm(ours[:3] - theirs[:3]) <= 0.01 * np.linalg.norm(theirs[:3])
    if np.linalg.norm(theirs[3:]) > 0.01 * np.linalg.norm(scale[3:]):
        assert np.linalg.norm(ours[3:] - theirs[3:]) <= 0.01 * np.linalg.norm(theirs[3:])
