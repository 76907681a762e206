"""The compiled error-controlled step loop (moorline.kernels.adaptive) against the Python
controller (moorline.dynamics.control.controlled_steps, the reference): its pieces bit for
bit against the numpy code they replace, and whole runs bit for bit, with the same
accepted, rejected and retried steps and the same solver work."""
from pathlib import Path

import numpy as np
import pytest

from moorline.dynamics import FairleadPath, LineSimulator
from moorline.dynamics.control import StepControl
from moorline.dynamics.schemes import make_scheme
from moorline.dynamics.state import SimulatorState
from moorline.io.moordyn import read_moordyn
from moorline.mesh import discretise
from moorline.motions import Harmonic, MotionTable, Surge

adaptive = pytest.importorskip("moorline.kernels.adaptive")
paths = pytest.importorskip("moorline.kernels.paths")
DATA = Path(__file__).parent / "data"


class _PythonControl(LineSimulator):
    """The numba backend with the Python controller (a subclass's own ``_newton_step``
    takes every step, see LineSimulator._follow): one compiled step per internal step."""

    def _newton_step(self, state, t1, path, damped_after=None):
        return super()._newton_step(state, t1, path, damped_after)


def test_hermite_is_the_fairlead_paths_bit_for_bit():
    """The compiled Hermite path is FairleadPath's (pow for its powers, as Python's s**3)."""
    rng = np.random.default_rng(3)
    motion = np.empty((3, 3))
    for _ in range(200):
        t0 = float(rng.uniform(0, 100))
        t1 = t0 + float(rng.uniform(1e-3, 0.2))
        path = FairleadPath(t0, t1, *(rng.normal(size=3) * 50 for _ in range(4)))
        packed = paths.pack_path(path)
        for t in (t0 + float(rng.uniform(0, t1 - t0)), t1):
            paths.hermite(packed, t, motion)
            assert np.array_equal(motion, np.array(path(t)))


@pytest.mark.parametrize("motion", [
    Surge(6.0, 10.0), Surge(3.0, 7.0, ramp_periods=0.0, direction=(1.0, -2.0, 0.5)),
    Harmonic(9.0, amplitude=(2.0, -1.0, 0.7), phase=(0.3, 0.0, -2.0), ramp_periods=1.5)])
def test_motion_paths_are_the_motions_bit_for_bit(motion):
    """The compiled Surge and Harmonic paths are theirs (ramp included), bit for bit."""
    path = motion.path((-280.0, 3.0, -10.0))
    packed = paths.pack_path(path)
    out = np.empty((3, 3))
    for t in np.concatenate([np.random.default_rng(7).uniform(-1.0, 30.0, 300), [0.0]]):
        paths.fairlead_motion(packed, float(t), out)
        assert np.array_equal(out, np.array(path(float(t))))


def test_other_paths_run_the_python_controller():
    """A path the kernel does not know (a MotionTable's, any callable) packs to None."""
    table = MotionTable(np.array([0.0, 1.0, 2.0]), np.zeros((3, 3)), relative=True)
    assert paths.pack_path(table.path((0.0, 0.0, 0.0))) is None
    assert paths.pack_path(lambda t: None) is None


@pytest.mark.parametrize("n", [1, 3, 7, 8, 9, 127, 128, 129, 300, 1000, 2280])
def test_pairwise_sum_is_numpys_mean(n):
    """np.mean of a contiguous float64 array is numpy's pairwise sum over the count."""
    rng = np.random.default_rng(n)
    a = rng.random(n) * 10.0 ** rng.integers(-5, 5, n)
    assert (0.0 + adaptive.pairwise_sum(a, 0, n)) / n == np.mean(a)


def test_step_error_and_step_choice_are_the_controls(case):
    """step_error, next_step and retry_step: StepControl's, bit for bit."""
    model = case("A")
    mesh = discretise(model)
    scheme = make_scheme("generalized-alpha", 0.0)
    control = StepControl(rtol=3e-3)
    packed = adaptive.pack_control(control, scheme, 0.1, mesh.heaviest_segment_weight)
    axial = mesh.axial_stiffness / mesh.length
    rng = np.random.default_rng(5)
    n = mesh.n_nodes
    y = np.cumsum(rng.uniform(0.1, 1.0, size=(n, 3)), axis=0)
    for _ in range(20):
        dt = float(rng.uniform(1e-4, 0.1))
        a0, a1 = rng.normal(size=(n, 3)) * 30, rng.normal(size=(n, 3)) * 30
        tension = rng.uniform(0, 5e6, size=n - 1)
        zeros = np.zeros((n, 3))
        start = SimulatorState(1.0, y, zeros, a0, np.zeros((n - 1, 3)))
        end = SimulatorState(1.0 + dt, y + 1e-3 * rng.normal(size=(n, 3)), zeros, a1,
                             np.zeros((n - 1, 3)))
        ours = adaptive.step_error(packed, axial, end.time - start.time, end.positions, a0,
                                   a1, tension, np.empty(n - 1))
        assert ours == control.error(scheme, mesh, start, end, tension)
        for error, previous in ((ours, 0.7), (1e-12, 3.0), (2.5, 1e-4)):
            assert adaptive.next_step(packed, dt, error, previous) == \
                control.next_step(dt, error, previous)
        assert adaptive.retry_step(packed, dt, 4.2) == control.retry_step(dt, 4.2)


def _row(sim, res) -> np.ndarray:
    """What a call leaves: its result and the whole state, controller fields included."""
    return np.concatenate([res.positions.ravel(), res.velocities.ravel(),
                           res.segment_tension, res.fairlead_force, res.tdp_position,
                           sim.state.accelerations.ravel(), sim.state.soil.ravel(),
                           [sim.state.time, sim.state.step, sim.state.error]])


def _hermite_run(cls, model, motion, duration, rtol, coupling=0.05, restore_at=None):
    """The fairlead told at every coupling step (advance with the velocity: the Hermite
    path, which the compiled loop follows); the fairlead tension series, the simulator,
    and the state saved at ``restore_at`` [s]."""
    sim = cls(model, adaptive=True, rtol=rtol, backend="numba")
    path = motion.path(model.fairlead)
    sim.initialise(path(0.0)[0])
    rows, saved = [], None
    for k in range(1, int(round(duration / coupling)) + 1):
        position, velocity, _ = path(k * coupling)
        res = sim.advance(k * coupling, position, velocity=velocity)
        rows.append(_row(sim, res))
        if restore_at is not None and abs(k * coupling - restore_at) < 1e-9:
            saved = sim.get_state()
    return np.array(rows), sim, saved


@pytest.mark.slow
@pytest.mark.parametrize("deck, motion, duration, rtol", [
    # the slack chain: retried Newton steps (handed to the Python retry) and rejections
    ("slack-chain-60m.dat", Surge(5.0, 10.0, direction=(0.0, 0.0, 1.0)), 12.0, 1e-2),
    # Case D: rejections and retried steps through the snaps, at the loose tolerance
    ("xiong2016-D-zeta05.dat", Surge(6.0, 10.0), 20.0, 1e-1),
])
def test_compiled_loop_is_the_python_controller_bit_for_bit(deck, motion, duration, rtol,
                                                           monkeypatch):
    """Whole runs: every state, result, the saved proposal and error, and SolverStats
    (accepted, rejected and retried steps, the smallest step, evaluations, factorisations)
    equal to the Python controller's; the compiled loop called once per advance and at most
    once more after each retried step (none when the retried step ends the advance)."""
    model = read_moordyn(DATA / deck)
    calls, kernel = [], adaptive.controlled_steps
    monkeypatch.setattr(adaptive, "controlled_steps",
                        lambda *args: calls.append(1) or kernel(*args))
    ours, sim, _ = _hermite_run(LineSimulator, model, motion, duration, rtol)
    assert len(ours) <= len(calls) <= len(ours) + sim.stats.retried_steps
    reference, ref_sim, _ = _hermite_run(_PythonControl, model, motion, duration, rtol)
    assert sim.stats == ref_sim.stats
    assert sim.stats.rejected_steps > 0
    assert sim.stats.retried_steps > 0
    assert np.array_equal(ours, reference)


@pytest.mark.slow
def test_compiled_loop_restores_and_replays_bit_for_bit():
    """A state saved mid-run (its proposal and error included) replays the rest of the run
    bit for bit in a fresh simulator."""
    model = read_moordyn(DATA / "xiong2016-D-zeta05.dat")
    motion = Surge(6.0, 10.0)
    full, _, saved = _hermite_run(LineSimulator, model, motion, 8.0, 1e-2, restore_at=5.0)
    assert saved.step > 0.0
    sim = LineSimulator(model, adaptive=True, rtol=1e-2, backend="numba")
    sim.initialise(motion.path(model.fairlead)(0.0)[0])
    sim.set_state(SimulatorState.from_bytes(saved.to_bytes()))
    path = motion.path(model.fairlead)
    replay = []
    for k in range(101, 161):
        position, velocity, _ = path(k * 0.05)
        replay.append(_row(sim, sim.advance(k * 0.05, position, velocity=velocity)))
    assert np.array_equal(np.array(replay), full[100:])


@pytest.mark.slow
def test_compiled_loop_along_a_surge_is_the_python_controllers():
    """advance_path along the exact Surge (load cases' default path): bit for bit."""
    model = read_moordyn(DATA / "xiong2016-D-zeta05.dat")
    motion = Surge(6.0, 10.0)
    runs = []
    for cls in (LineSimulator, _PythonControl):
        sim = cls(model, adaptive=True, rtol=1e-1, backend="numba")
        path = motion.path(model.fairlead)
        sim.initialise(path(0.0)[0])
        runs.append((np.array([_row(sim, sim.advance_path(0.05 * k, path))
                               for k in range(1, 401)]), sim.stats))
    (ours, stats), (reference, ref_stats) = runs
    assert stats == ref_stats and stats.rejected_steps > 0
    assert np.array_equal(ours, reference)


def test_the_warm_up_compiles_the_signature_a_run_takes(case):
    """kernels.cache.warm compiles (or loads) the loop for the argument types a simulator
    passes, so that a run (an FMU's first doStep) never compiles it: one signature after
    adaptive advances along a Hermite and a Surge path."""
    from moorline.kernels.cache import warm
    warm()
    model = case("A")
    sim = LineSimulator(model, adaptive=True, backend="numba")
    path = Surge(6.0, 10.0).path(model.fairlead)
    sim.initialise(path(0.0)[0])
    sim.advance_path(0.1, path)
    position, velocity, _ = path(0.2)
    sim.advance(0.2, position, velocity=velocity)
    assert len(adaptive.controlled_steps.signatures) == 1


def test_a_rebound_dt_max_is_followed_as_by_the_python_controller(case):
    """The packed control follows the simulator's dt_max when it is rebound between calls
    (as the fixed steps and the Python controller read it every call)."""
    model = case("D")
    path = Surge(12.0, 100.0).path(model.fairlead)
    rows = []
    for cls in (LineSimulator, _PythonControl):
        sim = cls(model, adaptive=True, backend="numba")
        sim.initialise(path(0.0)[0])
        sim.advance_path(0.5, path)
        sim.dt_max = 0.05
        sim.advance_path(1.0, path)
        rows.append((sim.stats, sim.state.positions.copy()))
    assert rows[0][0] == rows[1][0] and rows[0][0].steps == 5 + 10
    assert np.array_equal(rows[0][1], rows[1][1])
