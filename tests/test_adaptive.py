"""Error-controlled internal steps (moorline.dynamics.control): calm runs at dt_max, exact
ends of every advance, restore and replay bit for bit, the solver's counts."""
import numpy as np
import pytest

from moorline.dynamics import LineSimulator, SimulatorState
from moorline.dynamics.control import StepControl
from moorline.errors import ConfigError
from moorline.motions import Surge
from moorline.runs import SolverOptions


def test_still_fairlead_steps_at_dt_max(case):
    """Held fairlead, 10 s in calls of 0.5 s: five steps of dt_max per call, none rejected."""
    sim = LineSimulator(case("A"), adaptive=True, backend="numba")
    x0 = sim.initialise().positions[-1].copy()
    for k in range(1, 21):
        sim.advance(0.5 * k, x0)
    assert sim.stats.steps == 100
    assert sim.stats.rejected_steps == 0
    assert sim.stats.smallest_step == pytest.approx(sim.dt_max, rel=1e-9)


def test_slow_surge_steps_at_dt_max(case):
    """The paper's slow surge (12 m / 100 s, Section 5.2) on Case D: every step dt_max."""
    sim = LineSimulator(case("D"), adaptive=True, backend="numba")
    path = Surge(12.0, 100.0).path(case("D").fairlead)
    sim.initialise(path(0.0)[0])
    for k in range(1, 41):
        sim.advance_path(0.5 * k, path)
    assert sim.stats.steps == 200
    assert sim.stats.rejected_steps == 0
    assert sim.stats.smallest_step == pytest.approx(sim.dt_max, rel=1e-9)


def _snap_run(model, until, start=None, sim=None):
    """Case A's 6 m / 10 s surge (the chain goes slack and snaps) in calls of 0.05 s."""
    path = Surge(6.0, 10.0).path(model.fairlead)
    if sim is None:
        sim = LineSimulator(model, adaptive=True, backend="numba")
        sim.initialise(path(0.0)[0])
    if start is not None:
        sim.set_state(start)
    results = []
    k = int(round(sim.state.time / 0.05))
    while k * 0.05 < until - 1e-9:
        k += 1
        results.append(sim.advance_path(k * 0.05, path))
    return sim, results


def test_snaps_take_short_steps_and_every_advance_ends_on_time(case):
    """Through the slack and snap of the inward stroke the controller rejects and shortens
    steps; each advance still ends exactly at the time asked for."""
    sim, results = _snap_run(case("A"), 8.0)
    assert [r.time for r in results] == [k * 0.05 for k in range(1, len(results) + 1)]
    assert sim.stats.rejected_steps > 0
    assert sim.stats.smallest_step < 0.01
    assert sim.stats.steps > len(results)
    assert 0.0 < sim.state.step <= sim.dt_max


def test_restored_run_replays_bit_for_bit(case):
    """The controller's proposal and error history travel in the saved state: a fresh
    simulator restored from the bytes repeats the run exactly (numba backend)."""
    model = case("A")
    sim, _ = _snap_run(model, 6.0)
    data = sim.get_state().to_bytes()
    before = (sim.stats.steps, sim.stats.rejected_steps)
    _, first = _snap_run(model, 8.0, sim=sim)
    work = (sim.stats.steps - before[0], sim.stats.rejected_steps - before[1])
    saved = SimulatorState.from_bytes(data)
    assert saved.step > 0.0 and saved.error != 1.0        # the controller's state is in it
    other = LineSimulator(model, adaptive=True, backend="numba")
    other.initialise(model.fairlead)
    _, again = _snap_run(model, 8.0, start=saved, sim=other)
    assert (other.stats.steps, other.stats.rejected_steps) == work
    assert len(first) == len(again)
    for a, b in zip(first, again):
        assert np.array_equal(a.positions, b.positions)
        assert np.array_equal(a.fairlead_force, b.fairlead_force)
    assert other.get_state().step == sim.get_state().step
    assert other.get_state().error == sim.get_state().error


def test_state_saved_before_error_control_still_loads(case):
    """A state written without the controller's fields loads with the defaults."""
    import io
    sim = LineSimulator(case("A"), backend="numba")
    sim.initialise()
    state = sim.get_state()
    buf = io.BytesIO()
    np.savez(buf, time=state.time, positions=state.positions, velocities=state.velocities,
             accelerations=state.accelerations, soil=state.soil)
    old = SimulatorState.from_bytes(buf.getvalue())
    assert (old.step, old.error) == (0.0, 1.0)
    assert np.array_equal(old.positions, state.positions)


def test_fixed_steps_stay_available(case):
    """adaptive=False (the default): equal steps no longer than dt_max, none rejected."""
    sim = LineSimulator(case("A"), backend="numba")
    assert not sim.adaptive
    path = Surge(6.0, 10.0).path(case("A").fairlead)
    sim.initialise(path(0.0)[0])
    sim.advance_path(8.0, path)
    assert sim.stats.steps == 80 and sim.stats.rejected_steps == 0


@pytest.mark.parametrize("field,value", [("rtol", 0.0), ("atol", -1.0), ("dt_min", float("nan"))])
def test_invalid_tolerances_name_the_field(field, value):
    with pytest.raises(ConfigError, match=field):
        StepControl(**{field: value})


def test_adaptive_option_must_be_a_bool():
    with pytest.raises(ConfigError, match="solver.adaptive"):
        SolverOptions(adaptive=1)
    assert SolverOptions(adaptive=True, rtol=1e-3).keywords() == {"adaptive": True,
                                                                   "rtol": 1e-3}
