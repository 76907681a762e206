"""The compiled advance of a whole system (moorline.kernels.system, through
moorline.system.compiled) against the line simulators' own path, which a SystemSimulator
takes without it: the same states, results, work counts and errors, bit for bit."""
from __future__ import annotations

import numpy as np
import pytest

from moorline import ConfigError
from moorline.system import load_system
from moorline.system.simulator import SystemSimulator

pytestmark = pytest.mark.unit

AMP = np.array([4.0, 2.0, 1.0, 0.02, 0.03, 0.05])
W = 2 * np.pi / 12.0


def path(t):
    return AMP * np.sin(W * t), AMP * W * np.cos(W * t), -AMP * W * W * np.sin(W * t)


def pair(**options):
    """A simulator on the compiled path and one on the lines' own path (``_compiled``
    removed: what a system without the kernels runs), both started at rest."""
    system = load_system("oc4-semi")
    fast, plain = SystemSimulator(system, **options), SystemSimulator(system, **options)
    assert fast._compiled is not None
    plain._compiled = None
    for sim in (fast, plain):
        sim.initialise()
    return fast, plain


def assert_same(a, b):
    """Two system results and everything their lines carry, bit for bit."""
    for x, y in ((a.pose, b.pose), (a.force, b.force), (a.moment, b.moment)):
        np.testing.assert_array_equal(x, y)
    assert a.time == b.time
    for la, lb in zip(a.lines, b.lines):
        ra, rb = la.result, lb.result
        for name in ("positions", "segment_tension", "fairlead_force", "anchor_force",
                     "velocities", "tdp_position", "tdp_force"):
            np.testing.assert_array_equal(getattr(ra, name), getattr(rb, name), err_msg=name)
        assert (ra.embedded_length, ra.iterations, ra.residual, ra.time) == \
            (rb.embedded_length, rb.iterations, rb.residual, rb.time)


def assert_same_state(fast, plain):
    a, b = fast.get_state(), plain.get_state()
    assert a.to_bytes() == b.to_bytes()
    for x, y in zip(fast.lines, plain.lines):
        assert x.stats == y.stats
        # where the next call's Hermite path starts: the fairlead's velocity
        np.testing.assert_array_equal(x.state.velocities[-1], y.state.velocities[-1])
        assert x.state.time == y.state.time


@pytest.mark.parametrize("dt", [0.1, 0.25])          # one step a call, and three
def test_pose_path_is_the_lines_path_bit_for_bit(dt):
    fast, plain = pair()
    for k in range(1, 9):
        assert_same(fast.advance_path(k * dt, path), plain.advance_path(k * dt, path))
    assert_same_state(fast, plain)


@pytest.mark.parametrize("rates", [True, False])
def test_advance_to_a_pose_is_the_lines_advance_bit_for_bit(rates):
    fast, plain = pair()
    for k in range(1, 7):
        t = 0.15 * k                                   # two steps a call
        pose, rate, _ = path(t)
        rate = rate if rates else None
        assert_same(fast.advance(t, pose, rate), plain.advance(t, pose, rate))
    assert_same_state(fast, plain)


def test_a_step_that_fails_in_the_compiled_call_is_retried_as_the_lines_do():
    """With two Newton iterations allowed most first tries fail: the call goes the lines'
    way (retries with substeps) from the same start, and the work of the compiled try is
    not counted twice."""
    fast, plain = pair(max_iterations=2)
    for k in range(1, 5):
        assert_same(fast.advance_path(0.2 * k, path), plain.advance_path(0.2 * k, path))
    assert_same_state(fast, plain)
    assert fast.stats.retried_steps > 0


def test_a_restored_state_and_a_failed_call_go_on_bit_for_bit():
    """After set_state (states the compiled call did not make) and after a call out of
    reach (the lines' path raises, every line back), both simulators go on alike."""
    fast, plain = pair()
    for k in range(1, 4):
        fast.advance_path(0.1 * k, path)
        plain.advance_path(0.1 * k, path)
    saved = fast.get_state()
    for sim in (fast, plain):
        with pytest.raises(ConfigError, match=r"lines\[\d\]"):
            sim.advance(0.4, [300.0, 0, 0, 0, 0, 0])
    assert fast.get_state().to_bytes() == saved.to_bytes()
    fast.set_state(saved)
    assert_same(fast.advance_path(0.4, path), plain.advance_path(0.4, path))
    assert_same_state(fast, plain)


def test_lines_changed_after_take_their_own_path():
    """A line made adaptive, or given its own longest step, after the simulator was made:
    the call goes the lines' way (which steps each line as it is set)."""
    fast, plain = pair()
    for sims in (fast.lines, plain.lines):
        sims[1].dt_max = 0.05
    assert not fast._compiled.applies()
    for k in range(1, 3):
        assert_same(fast.advance_path(0.1 * k, path), plain.advance_path(0.1 * k, path))
    assert fast.lines[1].stats.steps == 2 * fast.lines[0].stats.steps
    fast.lines[1].dt_max = fast.lines[0].dt_max
    fast.lines[2].adaptive = True
    assert not fast._compiled.applies()


def test_usable_unless_a_shipped_cache_lacks_the_system_kernels(tmp_path):
    """Outside an FMU the kernels load or compile when a simulator is made; a copy of the
    package whose shipped cache (an FMU's) lacks them steps line by line instead of
    compiling them at every instantiation."""
    from moorline.kernels.cache import SHIPPED
    from moorline.kernels.system import usable
    assert usable(tmp_path)
    (tmp_path / SHIPPED).mkdir()
    (tmp_path / SHIPPED / "step.advance_steps-150.py311.nbi").write_bytes(b"")
    assert not usable(tmp_path)
    (tmp_path / SHIPPED / "system.advance_along_poses-47.py311.nbi").write_bytes(b"")
    assert usable(tmp_path)
