"""SystemSimulator: every line driven along its body point's path, state save/restore."""
from __future__ import annotations

import numpy as np
import pytest

from moorline import ConfigError
from moorline.dynamics import LineSimulator
from moorline.motions import Surge
from moorline.system import load_system
from moorline.system.motions import harmonic
from moorline.system.simulator import SystemSimulator, SystemState

pytestmark = pytest.mark.unit


def _run(sim, path, t_end, dt):
    out = []
    for k in range(1, int(round(t_end / dt)) + 1):
        out.append(sim.advance_path(k * dt, path))
    return out


@pytest.mark.slow
def test_xiong_3line_surge_is_its_lines_driven_alone():
    """The paper's 6 m / 10 s surge on xiong2016-3line (two periods): each line's fairlead
    tension equals that of a LineSimulator of the same line driven alone along the same
    fairlead path (the pose path's x moved onto each fairlead), to 1e-9: the system adds
    the kinematics and the sums, no physics. The run passes the slack-taut snaps of the
    inward strokes (peak fairlead tension > 3 x the static one)."""
    system = load_system("xiong2016-3line")
    sim = SystemSimulator(system)
    rest = sim.initialise()
    path = harmonic("x", 6.0, 10.0)
    results = _run(sim, path, 20.0, 0.1)
    alone = []
    for line in system.lines:
        single = LineSimulator(line)
        single.initialise()
        alone.append(_run(single, Surge(6.0, 10.0).path(line.fairlead.copy()), 20.0, 0.1))
    for k, result in enumerate(results):
        for i, line in enumerate(result.lines):
            assert line.fairlead_tension == pytest.approx(alone[i][k].fairlead_tension,
                                                          rel=1e-9)
        total = sum(alone[i][k].fairlead_force for i in range(3))
        np.testing.assert_allclose(result.force, total, rtol=0, atol=1e-9 * 3e7)
    peak = max(line.fairlead_tension for r in results for line in r.lines)
    assert peak > 3 * rest.lines[0].fairlead_tension


def test_state_restore_repeats_bit_for_bit():
    """get_state / set_state (and through bytes): the steps after a restore repeat bit for
    bit, under a 6-DOF motion."""
    system = load_system("oc4-semi")
    sim = SystemSimulator(system)
    sim.initialise()
    amp = np.array([4.0, 2.0, 1.0, 0.02, 0.03, 0.05])

    def path(t):
        w = 2 * np.pi / 12.0
        return amp * np.sin(w * t), amp * w * np.cos(w * t), -amp * w * w * np.sin(w * t)
    _run(sim, path, 1.0, 0.2)
    saved = sim.get_state()
    first = [sim.advance_path(1.0 + 0.2 * k, path) for k in range(1, 6)]
    sim.set_state(SystemState.from_bytes(saved.to_bytes()))
    again = [sim.advance_path(1.0 + 0.2 * k, path) for k in range(1, 6)]
    for a, b in zip(first, again):
        np.testing.assert_array_equal(a.force, b.force)
        np.testing.assert_array_equal(a.moment, b.moment)
        np.testing.assert_array_equal(a.lines[1].result.positions, b.lines[1].result.positions)
    assert first[-1].time == pytest.approx(2.0)


def test_a_checkpoint_restored_repeats_the_steps_after_it_bit_for_bit():
    """checkpoint() (the FMU's before each step, no copies) stays the state it was taken
    at while the simulator goes on; set_state of it repeats the steps bit for bit."""
    sim = SystemSimulator(load_system("oc4-semi"))
    sim.initialise()
    path = harmonic("x", 4.0, 12.0)
    _run(sim, path, 0.4, 0.2)
    mark = sim.checkpoint()
    assert mark.time == pytest.approx(0.4)
    first = [sim.advance_path(0.4 + 0.2 * k, path) for k in range(1, 4)]
    assert mark.time == pytest.approx(0.4) and sim.time == pytest.approx(1.0)
    sim.set_state(mark)
    again = [sim.advance_path(0.4 + 0.2 * k, path) for k in range(1, 4)]
    for a, b in zip(first, again):
        np.testing.assert_array_equal(a.force, b.force)
        np.testing.assert_array_equal(a.lines[2].result.positions, b.lines[2].result.positions)


def test_advance_with_pose_rates_and_failed_call_leaves_state():
    """advance(time, pose, rate) moves every fairlead; a pose out of reach raises a
    ConfigError naming the line and leaves every line where it was."""
    system = load_system("oc4-semi")
    sim = SystemSimulator(system)
    sim.initialise()
    result = sim.advance(0.5, [0.5, 0, 0, 0, 0, 0.001], [1.0, 0, 0, 0, 0, 0.002])
    assert result.force[0] < 0                     # pulled back toward the neutral pose
    before = sim.get_state()
    with pytest.raises(ConfigError, match=r"lines\[1\]"):
        sim.advance(1.0, [300.0, 0, 0, 0, 0, 0])
    after = sim.get_state()
    for a, b in zip(before.lines, after.lines):
        np.testing.assert_array_equal(a.positions, b.positions)
    assert after.time == before.time


def test_failed_advance_path_leaves_every_line_and_the_next_call_repeats():
    """advance_path along a path whose end takes the second line out of reach raises a
    ConfigError naming it, after the first line has stepped: every line goes back, and the
    next call gives bit for bit what a simulator that never failed gives."""
    system = load_system("oc4-semi")
    zero = np.zeros(6)

    def good(t):
        return np.array([0.2 * t, 0, 0, 0, 0, 0.001 * t]), zero, zero

    def bad(t):
        return (np.array([300.0, 0, 0, 0, 0, 0]) if t > 0.55 else good(t)[0]), zero, zero

    sim, twin = SystemSimulator(system), SystemSimulator(system)
    for s in (sim, twin):
        s.initialise()
        s.advance_path(0.5, good)
    before = sim.get_state()
    with pytest.raises(ConfigError, match=r"lines\[1\]"):
        sim.advance_path(0.6, bad)
    after = sim.get_state()
    assert after.time == before.time and np.array_equal(after.pose, before.pose)
    for a, b in zip(before.lines, after.lines):
        np.testing.assert_array_equal(a.positions, b.positions)
        np.testing.assert_array_equal(a.velocities, b.velocities)
    ours, theirs = sim.advance_path(0.6, good), twin.advance_path(0.6, good)
    assert np.array_equal(ours.force, theirs.force) and \
        np.array_equal(ours.moment, theirs.moment)
    # the work of the failed call stays counted: the first line's one step
    assert sim.stats.steps == twin.stats.steps + 1
