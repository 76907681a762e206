"""What the compiled advance hands back without making it (the time loop's Python cost,
issue 10): a result whose arrays are made when first read and whose end tensions come from
the kernel, and a state on the rows of the kernel's packed array. They must read, compare,
pickle and replay as the eager values do."""
import math
import pickle

import numpy as np
import pytest

from moorline import results
from moorline.dynamics import LineSimulator
from moorline.dynamics.state import SimulatorState
from moorline.io.moordyn import read_moordyn
from moorline.motions import Surge
from pathlib import Path

DATA = Path(__file__).parent / "data"


def runs(case):
    """(simulator, result) after every call of a Case A surge (a Hermite ``advance`` every
    0.1 s) and of the catenary deck (``advance_path``, substeps and retries)."""
    sim = LineSimulator(case("A"), backend="numba")
    path = Surge(6.0, 10.0).path(sim.initialise().positions[-1])
    for k in range(1, 81):
        position, velocity, _ = path(0.1 * k)
        yield sim, sim.advance(0.1 * k, position, velocity)
    sim = LineSimulator(read_moordyn(DATA / "catenary-3chain.dat"), backend="numba")
    path = Surge(4.0, 14.0).path(sim.initialise().positions[-1])
    for k in range(1, 61):
        yield sim, sim.advance_path(0.25 * k, path)


def test_kernel_tensions_are_the_magnitude_of_the_end_forces_bit_for_bit(case):
    """The end and touchdown tensions of the compiled advance are
    :func:`results._magnitude` of its forces, the same operations: equal bits, on every step it made of two runs (the
    catenary's retried steps end in Python, which computes them when read); and within two
    ulps of numpy's norm (whose BLAS sum may fuse multiply-adds)."""
    made = 0
    for _, res in runs(case):
        made += "fairlead_tension" in res.__dict__ and "tdp_tension" in res.__dict__
        forces = res.fairlead_force, res.anchor_force, res.tdp_force
        tensions = res.fairlead_tension, res.anchor_tension, res.tdp_tension
        assert all(type(tension) is float for tension in tensions)
        assert tensions == tuple(results._magnitude(force) for force in forces)
        for tension, force in zip(tensions, forces):
            assert tension == pytest.approx(np.linalg.norm(force), rel=4.5e-16, abs=0.0)
    assert made >= 130                   # of 140 calls, all but the few retried


def test_a_lazy_result_equals_its_eager_copy_and_pickles(case):
    """Every field read from a compiled result that made nothing yet equals the result
    built eagerly from the same arrays (line_result), its tensions included."""
    sim = LineSimulator(case("D"), backend="numba")
    x0 = sim.initialise().positions[-1].copy()
    res = sim.advance(0.1, x0 + [0.5, 0.0, 0.0])
    assert "positions" not in res.__dict__ and "_views" in res.__dict__
    res.positions                                     # makes the views
    _, _, node_force, fraction, _, _ = res.__dict__["_pending"]
    eager = results.line_result(res.positions, res.segment_tension, node_force, fraction,
                                sim._unstretched, sim._mudline, iterations=res.iterations,
                                residual=res.residual, time=res.time,
                                velocities=res.velocities)
    back = pickle.loads(pickle.dumps(res))            # reads (makes) every field
    assert "_views" not in res.__dict__ and "_views" not in back.__dict__
    assert back == res and eager == res
    for name in ("fairlead_tension", "anchor_tension", "tdp_tension"):
        assert getattr(back, name) == getattr(eager, name) == getattr(res, name)
    assert not np.shares_memory(res.positions, sim.state.positions)


def test_a_state_on_rows_reads_pickles_and_is_packed_only_while_its_own(case):
    """A state of the compiled advance is its packed array's rows: read, written into and
    pickled as an eager state; handed back to the kernel as that array only while none
    of its arrays has been rebound."""
    sim = LineSimulator(case("A"), backend="numba")
    sim.initialise()
    sim.advance(0.1, case("A").fairlead)
    state = sim.state
    packed = state.packed()
    assert packed is not None and packed.shape == (4 * sim.mesh.n_nodes - 1, 3)
    eager = state.copy()
    assert type(eager.positions) is np.ndarray and eager.packed() is None
    n = sim.mesh.n_nodes
    for name, rows in (("positions", packed[:n]), ("velocities", packed[n:2 * n]),
                       ("accelerations", packed[2 * n:3 * n]), ("soil", packed[3 * n:])):
        assert np.shares_memory(getattr(state, name), packed)
        assert np.array_equal(getattr(state, name), rows)
    assert state.packed() is packed                   # read, not rebound
    back = pickle.loads(pickle.dumps(state))
    assert back.packed() is None and "_packed" not in back.__dict__
    assert all(np.array_equal(getattr(back, k), getattr(eager, k))
               for k in ("positions", "velocities", "accelerations", "soil"))
    assert (back.time, back.step, back.error) == (state.time, state.step, state.error)
    fresh = SimulatorState.on_rows(0.2, packed.copy())
    fresh.soil = np.zeros((n - 1, 3))                 # rebound before any read
    assert fresh.packed() is None and not np.any(fresh.soil)
    state.velocities = state.velocities.copy()        # rebound after a read
    assert state.packed() is None


def test_a_run_reading_its_states_replays_as_one_reading_none(case):
    """Reading the states' arrays after every step (making their views) changes nothing
    in the next steps: the same bits as a run that reads none."""
    def run(read):
        sim = LineSimulator(case("A"), backend="numba")
        path = Surge(6.0, 10.0).path(sim.initialise().positions[-1])
        forces = []
        for k in range(1, 61):
            res = sim.advance_path(0.1 * k, path)
            if read:
                _ = sim.state.positions, res.tdp_position
            forces.append(res.fairlead_force.copy())
        return np.array(forces).tobytes(), sim.state.positions.tobytes(), sim.stats
    assert run(True) == run(False)
    assert math.isfinite(np.frombuffer(run(False)[0]).sum())


def test_a_systems_line_results_are_lazy_with_the_kernels_tensions():
    """A mooring system's compiled call gives each line such a result too: its tensions
    the kernel's, :func:`results._magnitude` of its end forces bit for bit; its arrays
    copies (a line's result shares no memory with the line's state)."""
    from moorline.system import load_system
    from moorline.system.simulator import SystemSimulator
    amplitude, omega = np.array([4.0, 2.0, 1.0, 0.02, 0.03, 0.05]), 2 * np.pi / 12

    def pose_path(t):
        return (amplitude * np.sin(omega * t), amplitude * omega * np.cos(omega * t),
                -amplitude * omega ** 2 * np.sin(omega * t))
    system = SystemSimulator(load_system("oc4-semi"))
    system.initialise()
    given = compiled = 0
    for k in range(1, 21):
        retried = sum(line.stats.retried_steps for line in system.lines)
        system.advance_path(0.15 * k, pose_path)
        # a call with a step retried is made line by line in Python (eager results)
        compiled += sum(line.stats.retried_steps for line in system.lines) == retried
        for line in system.lines:
            res = line.result
            given += ("tdp_tension" in res.__dict__ and "positions" not in res.__dict__)
            assert res.fairlead_tension == results._magnitude(res.fairlead_force)
            assert res.anchor_tension == results._magnitude(res.anchor_force)
            assert res.tdp_tension == results._magnitude(res.tdp_force)
            assert not np.shares_memory(res.positions, line.state.positions)
            assert not np.shares_memory(res.velocities, line.state.velocities)
    assert compiled >= 15 and given == compiled * len(system.lines)
