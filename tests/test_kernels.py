"""The compiled backend (moorline.kernels) against the numpy reference (moorline.forces,
moorline.banded, the numpy Newton loops): loads and Jacobians at captured states, the block
LU against LAPACK, whole runs on both backends, bit-for-bit replay (issue 10).

Tolerances: every load and Jacobian array within 1e-12 of its largest entry (the kernels
sum in numpy's order; measured: 0 on most arrays, 1e-16 on a few); the LU within 1e-11 of
the solution's size on systems conditioned as the Newton matrices (LAPACK's banded LU
pivots across blocks, the block LU within them, so they round differently); whole runs
with identical solver counts and series within 1e-9 of each quantity's scale (measured
5e-12: the rounding of the two LUs, carried through 400 steps).
"""
from __future__ import annotations

import importlib.util
import math
import signal
import subprocess
import sys
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from optional_deps import require
from test_fmu_cache import EXIT_ABORT

from moorline.banded import BlockTridiagonal, banded_solver
from moorline.dynamics import LineSimulator
from moorline.forces.assembly import LineForces
from moorline.io.moordyn import read_moordyn
from moorline.kernels import resolve_backend
from moorline.kernels.assembly import CompiledLineForces, compiled_solver, line_forces
from moorline.mesh import discretise, refined
from moorline.model import Current
from moorline.motions import Surge
from moorline.statics import solve_static, stiffness_curve

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).parent / "data"
LOADS = 1e-12
LU = 1e-11
RUNS = 1e-9


def rel(a: np.ndarray, b: np.ndarray) -> float:
    """Largest difference relative to the reference array's largest entry."""
    scale = float(np.max(np.abs(b))) if np.size(b) else 0.0
    return float(np.max(np.abs(a - b))) / scale if scale > 0 else float(np.max(np.abs(a)))


def side_current(model):
    current = Current(z=np.array([-310.0, 0.0]),
                      velocity=np.array([[0.0, 0.5, 0.0], [0.1, 0.8, 0.0]]))
    return replace(model, environment=replace(model.environment, current=current))


def without_nc(model):
    return replace(model, soil=replace(model.soil, dynamic_bearing="without-nc"))


MODELS = {
    "A": lambda case: case("A"),
    "D": lambda case: case("D"),
    "D-zeta05": lambda case: read_moordyn(DATA / "xiong2016-D-zeta05.dat"),
    "D-current": lambda case: side_current(case("D")),
    "A-current": lambda case: side_current(case("A")),
    "A-refined": lambda case: refined(case("A"), 3),
    "A-without-nc": lambda case: without_nc(case("A")),
}


def run(model, backend: str, duration: float, *, motion=Surge(6.0, 10.0), output_dt=0.1,
        start=None, **options):
    """Rows (time, fairlead force, anchor force, TDP x, fairlead tension) of a surge from
    the static equilibrium (or the state ``start``), and the simulator."""
    sim = LineSimulator(model, backend=backend, **options)
    start = sim.initialise() if start is None else sim.set_state(start)
    path = motion.path(start.positions[-1])
    rows = []
    for k in range(1, int(round(duration / output_dt)) + 1):
        res = sim.advance_path(k * output_dt, path)
        rows.append([res.time, *res.fairlead_force, *res.anchor_force, res.tdp_position[0],
                     res.fairlead_tension])
    return np.array(rows), sim


@pytest.fixture(scope="module", params=sorted(MODELS))
def captured(request, case):
    """A state of each line 3.7 s into the 6 m / 10 s surge and the state 0.1 s before it
    (the soil sliders' committed force and midpoint displacement between them)."""
    model = MODELS[request.param](case)
    _, sim = run(model, "numba", 3.6)
    before = sim.get_state()
    sim.advance_path(3.7, Surge(6.0, 10.0).path(model.fairlead))
    after = sim.get_state()
    disp = 0.5 * (after.positions[:-1] + after.positions[1:]) \
        - 0.5 * (before.positions[:-1] + before.positions[1:])
    return model, sim.mesh, before, after, disp


def test_backend_names():
    assert resolve_backend("numpy") == "numpy" and resolve_backend("auto") == "numba"
    from moorline import ConfigError
    with pytest.raises(ConfigError, match="backend"):
        resolve_backend("fortran")


def test_dynamic_loads_and_jacobians_equal_the_reference(captured):
    model, mesh, before, after, disp = captured
    ours = CompiledLineForces(model, mesh).dynamic(after.positions, after.velocities,
                                                   before.soil, disp, after.time)
    ref = LineForces(model, mesh).dynamic(after.positions, after.velocities, before.soil, disp,
                                          after.time)
    for name in ("total", "mass", "tension"):
        assert rel(getattr(ours, name), getattr(ref, name)) <= LOADS, name
    for jac in ("dfdy", "dfdv"):
        for part in ("diag", "upper", "lower"):
            a, b = getattr(getattr(ours, jac), part), getattr(getattr(ref, jac), part)
            assert rel(a, b) <= LOADS, (jac, part)
    assert (ours.soil is None) == (ref.soil is None)
    if ref.soil is not None:
        assert np.any(ref.soil) and rel(ours.soil, ref.soil) <= LOADS
    for name in ("fraction", "strength", "dstrength_dz"):
        assert rel(getattr(ours.embedment, name), getattr(ref.embedment, name)) <= LOADS
    assert set(ours.by_effect) == set(ref.by_effect)
    for name, force in ref.by_effect.items():
        assert rel(ours.by_effect[name], force) <= LOADS, name


def test_static_loads_and_jacobian_equal_the_reference(captured):
    model, mesh, _, after, _ = captured
    ours = CompiledLineForces(model, mesh).static(after.positions)
    ref = LineForces(model, mesh).static(after.positions)
    assert rel(ours.total, ref.total) <= LOADS
    assert rel(ours.tension, ref.tension) <= LOADS
    for part in ("diag", "upper", "lower"):
        assert rel(getattr(ours.jacobian, part), getattr(ref.jacobian, part)) <= LOADS, part
    assert set(ours.loads) == set(ref.loads)
    for name, load in ref.loads.items():
        assert rel(ours.loads[name].force, load.force) <= LOADS, name
    if ref.soil is not None:
        assert rel(ours.soil, ref.soil) <= LOADS


def newton_matrix(model, mesh, state, disp) -> BlockTridiagonal:
    """The Newton matrix of a step of 0.1 s at a captured state (as the simulator's)."""
    f = LineForces(model, mesh).dynamic(state.positions, state.velocities, state.soil, disp)
    jac = f.dfdy.scaled(1.0)
    jac += f.dfdv.scaled(0.5 / (0.25 * 0.1))
    jac.diag -= f.mass / (0.25 * 0.1 * 0.1)
    return jac


def test_block_lu_against_lapack_and_dense(captured):
    model, mesh, _, after, disp = captured
    jac = newton_matrix(model, mesh, after, disp)
    rhs = np.random.default_rng(3).normal(size=(mesh.n_nodes - 2, 3)) * 1e5
    ours, lapack = compiled_solver(jac)(rhs), banded_solver(jac)(rhs)
    dense = np.linalg.solve(jac.dense()[3:-3, 3:-3], rhs.ravel()).reshape(-1, 3)
    assert rel(ours, lapack) <= LU
    assert rel(ours, dense) <= LU


def test_block_lu_of_a_static_stiffness(case):
    model = case("A")
    mesh = discretise(model)
    jac = LineForces(model, mesh).static(solve_static(model).positions).jacobian
    rhs = np.random.default_rng(4).normal(size=(mesh.n_nodes - 2, 3)) * 1e4
    assert rel(compiled_solver(jac)(rhs), banded_solver(jac)(rhs)) <= LU


def test_a_singular_system_fails_the_same_way_in_both(case):
    model = case("D")
    mesh = discretise(model)
    jac = LineForces(model, mesh).static(solve_static(model).positions).jacobian
    jac.diag[5] = 0.0
    jac.upper[5] = 0.0
    jac.lower[4] = 0.0             # node 5 is coupled to nothing: a zero row and column
    for solver in (banded_solver, compiled_solver):
        with pytest.raises(np.linalg.LinAlgError, match="singular"):
            solver(jac)


@pytest.mark.parametrize("letter", "AD")
def test_static_solutions_agree(case, letter):
    model = case(letter)
    ours, ref = solve_static(model, backend="numba"), solve_static(model, backend="numpy")
    assert ours.iterations == ref.iterations
    assert rel(ours.positions, ref.positions) <= 1e-12
    assert ours.fairlead_tension == pytest.approx(ref.fairlead_tension, rel=1e-9)
    assert ours.anchor_tension == pytest.approx(ref.anchor_tension, rel=1e-9)


@pytest.mark.slow
def test_stiffness_curves_agree(case):
    model = case("A")
    xs = np.linspace(185.0, 205.0, 8)
    ours = stiffness_curve(model, xs, backend="numba")
    ref = stiffness_curve(model, xs, backend="numpy")
    for a, b in zip(ours, ref):
        assert a.iterations == b.iterations
        assert a.fairlead_tension == pytest.approx(b.fairlead_tension, rel=1e-9)


RUN_DECKS = {
    "A": (lambda case: case("A"), Surge(6.0, 10.0), 40.0, {}),
    "D": (lambda case: case("D"), Surge(6.0, 10.0), 40.0, {}),
    "catenary": (lambda case: read_moordyn(DATA / "catenary-3chain.dat"), Surge(4.0, 14.0),
                 42.0, {}),
    "catenary-adaptive": (lambda case: read_moordyn(DATA / "catenary-3chain.dat"),
                          Surge(4.0, 14.0), 42.0, {"adaptive": True}),
}


@pytest.mark.slow
@pytest.mark.parametrize("key", sorted(RUN_DECKS))
def test_whole_runs_agree_on_both_backends(case, key):
    """From the same static equilibrium: identical solver work; every series within 1e-9
    of its scale (forces: the peak fairlead tension; TDP x: the line's length).

    Both start from the reference's static state: the two static solves agree to 1e-12
    (test_static_solutions_agree), but the first dynamic step from rest, whose Newton
    iteration starts far from its solution, carries that difference into the anchor
    reaction of the stiff embedded chain as 3e-8 of the peak (measured on Case A)."""
    make, motion, duration, options = RUN_DECKS[key]
    model = make(case)
    ref, sim_ref = run(model, "numpy", duration, motion=motion, **options)
    start = LineSimulator(model, backend="numpy", **options)
    start.initialise()
    ours, sim_ours = run(model, "numba", duration, motion=motion, start=start.get_state(),
                         **options)
    assert sim_ours.stats == sim_ref.stats
    force_scale = np.max(ref[:, -1])
    assert np.max(np.abs(ours[:, 1:7] - ref[:, 1:7])) <= RUNS * force_scale
    assert np.max(np.abs(ours[:, 7] - ref[:, 7])) <= RUNS * model.length
    assert np.max(ours[:, -1]) == pytest.approx(np.max(ref[:, -1]), rel=RUNS)


def test_replay_after_a_state_restore_is_bit_identical(case):
    model = case("A")
    path = Surge(6.0, 10.0).path(model.fairlead)
    sim = LineSimulator(model, backend="numba")
    sim.initialise()
    for k in range(1, 31):
        sim.advance_path(0.1 * k, path)
    saved = sim.get_state()
    first = [sim.advance_path(0.1 * k, path).positions.copy() for k in range(31, 61)]
    sim.set_state(saved)
    second = [sim.advance_path(0.1 * k, path).positions.copy() for k in range(31, 61)]
    assert all(np.array_equal(a, b) for a, b in zip(first, second))


HASH_SCRIPT = """
import hashlib, numpy as np
from moorline.io.config import load_config
from moorline.dynamics import LineSimulator
from moorline.motions import Surge
model = load_config("xiong2016-A")
sim = LineSimulator(model, backend="numba")
sim.initialise()
path = Surge(6.0, 10.0).path(model.fairlead)
h = hashlib.sha256()
for k in range(1, 41):
    h.update(sim.advance_path(0.1 * k, path).positions.tobytes())
print(h.hexdigest())
"""


@pytest.mark.slow
def test_two_processes_give_the_same_hash():
    digests = {subprocess.run([sys.executable, "-c", HASH_SCRIPT], capture_output=True,
                              text=True, check=True, timeout=300).stdout.strip()
               for _ in range(2)}
    assert len(digests) == 1 and len(digests.pop()) == 64


def test_line_forces_picks_the_backend(case):
    model = case("A")
    mesh = discretise(model)
    assert isinstance(line_forces(model, mesh, "numba"), CompiledLineForces)
    assert type(line_forces(model, mesh, "numpy")) is LineForces


FIRST_STEP_SCRIPT = """
import sys, time, shutil
from fmpy import read_model_description, extract
from fmpy.fmi2 import FMU2Slave
fmu = sys.argv[1]
md = read_model_description(fmu)
folder = extract(fmu)
slave = FMU2Slave(guid=md.guid, unzipDirectory=folder, instanceName="first",
                  modelIdentifier=md.coSimulation.modelIdentifier)
slave.instantiate()
slave.setupExperiment(startTime=0.0)
slave.enterInitializationMode()
slave.exitInitializationMode()
t0 = time.perf_counter()
slave.doStep(0.0, 0.1)
print(time.perf_counter() - t0)
slave.terminate()
slave.freeInstance()
shutil.rmtree(folder, ignore_errors=True)
"""


@pytest.mark.slow
@pytest.mark.integration
def test_a_fresh_fmu_loads_its_shipped_kernels_instead_of_compiling(tmp_path):
    """The FMU ships the warmed kernel cache: a freshly extracted copy, in a fresh process,
    makes its first doStep in well under a second (a cold compile takes 20 s and more),
    and compiles, where it must, at instantiation, not in doStep."""
    require("fmpy")
    require("pythonfmu")
    spec = importlib.util.spec_from_file_location("build_fmu", ROOT / "build_fmu.py")
    build_fmu = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(build_fmu)
    fmu = build_fmu.build("xiong2016-A", tmp_path)
    done = subprocess.run([sys.executable, "-c", FIRST_STEP_SCRIPT, str(fmu)],
                          capture_output=True, text=True, timeout=600)
    if done.returncode == -signal.SIGABRT and done.stderr.strip() == EXIT_ABORT \
            and done.stdout.strip():
        # pythonfmu 0.7.0's known abort at the child's exit, after its report (README,
        # Known issues; tolerated with a warning as in test_fmu_cache.run_child): this test
        # is about the shipped kernel cache. Any other failure still fails it.
        warnings.warn(f"the FMU child aborted at exit after its report: {EXIT_ABORT}")
    else:
        assert done.returncode == 0, done.stderr[-3000:]
    assert float(done.stdout.split()[-1]) < 1.0


class RisingCurrent:
    """A uniform current along +y growing in time, accelerating at 0.2 m/s^2 (not steady)."""

    steady = False

    def velocity(self, points, time):
        return np.tile([0.0, 0.1 + 0.2 * time, 0.0], (len(points), 1))

    def acceleration(self, points, time):
        return np.tile([0.0, 0.2, 0.0], (len(points), 1))


def test_time_and_fluid_kinematics_reach_the_loads(case):
    """The assembler's environment seam: the drag follows the kinematics' velocity at the
    time given, the Froude-Krylov load its acceleration; a simulator with such kinematics
    runs on the reference backend (the kernels take a steady current only)."""
    model = case("D")
    mesh = discretise(model)
    y = solve_static(model).positions
    v = np.zeros_like(y)
    zero = np.zeros((mesh.n_segments, 3))
    forces = LineForces(model, mesh, RisingCurrent())
    early, late = forces.dynamic(y, v, zero, zero, 0.0), forces.dynamic(y, v, zero, zero, 1.0)
    assert np.sum(late.by_effect["drag"][:, 1]) > np.sum(early.by_effect["drag"][:, 1]) > 0
    assert np.sum(early.by_effect["froude_krylov"][:, 1]) > 0
    assert LineSimulator(model, kinematics=RisingCurrent()).backend == "numpy"
    assert LineSimulator(model).backend == "numba"


def test_each_kernel_is_compiled_once(case):
    """Every kernel has one signature after the runs above (models with and without a
    current, soil, damping; states restored): an array typed differently (read-only, as an
    immutable model's, or not contiguous) would compile the kernels again, for a minute."""
    from moorline.kernels import advance, loads, statics, step
    run(side_current(case("A")), "numba", 0.3)
    sim = LineSimulator(case("D"), backend="numba")
    sim.initialise()
    sim.advance(0.35, list(case("D").fairlead), [0.1, 0.0, 0.0])
    sim.advance(0.45, case("D").fairlead + 0.1)
    for kernel in (loads.static_loads, loads.dynamic_loads, statics.solve_static,
                   step.advance_steps, advance.along_path, advance.to_point):
        assert len(kernel.signatures) == 1, kernel


@pytest.mark.parametrize("order", ["zyx", "xyz"])
def test_body_point_motion_kernel_against_the_reference(order):
    """The compiled body-point kinematics (the system simulator's fairlead paths) give the
    numpy reference's positions, velocities and accelerations to rounding (the 3x3
    products summed in another order: 1e-15 of the largest entry)."""
    from moorline.system.kinematics import body_point_motion, body_point_motion_reference
    rng = np.random.default_rng(7)
    for _ in range(20):
        pose, rate, acc = (rng.normal(size=6) for _ in range(3))
        points = 40.0 * rng.normal(size=(3, 3))
        ours = body_point_motion(pose, rate, acc, points, order)
        ref = body_point_motion_reference(pose, rate, acc, points, order)
        for a, b in zip(ours, ref):
            assert np.max(np.abs(a - b)) <= 1e-14 * max(np.max(np.abs(b)), 1.0)


class _StepByStep(LineSimulator):
    """The numba backend through the Python loop of one compiled step per internal step
    (a subclass's own ``_newton_step`` takes every step; see LineSimulator.advance_path)."""

    def _newton_step(self, state, t1, path, damped_after=None):
        return super()._newton_step(state, t1, path, damped_after)


@pytest.mark.parametrize("deck, output_dt, mode", [
    ("catenary", 0.1, "path"), ("catenary", 0.35, "path"), ("D", 0.35, "path"),
    ("catenary", 0.1, "hermite"), ("catenary", 0.35, "linear"), ("D", 0.35, "hermite")])
def test_compiled_advance_is_the_step_by_step_loop_bit_for_bit(case, deck, output_dt, mode,
                                                                monkeypatch):
    """All the internal steps of an advance in one compiled call (the fairlead's path, its
    reach check and the steps: moorline.kernels.advance) give what the loop of one compiled
    step per internal step gives, bit for bit, with the same solver work: with retried
    steps (the catenary deck has four in 20 s at 0.1 s outputs, one at 0.35 s; the
    compiled call hands the failed step to the Python retry and goes on after it) and with
    several steps per call (0.35 s outputs at dt_max 0.1 s: four steps); along a path
    (``advance_path``), and told the fairlead at each output with its velocity (the
    Hermite path of ``advance``) or without (the chord)."""
    from moorline.kernels import advance, step
    make, motion, duration, _ = RUN_DECKS[deck]
    model = make(case)
    runs, calls = [], []
    along, to_point, steps = advance.along_path, advance.to_point, step.advance_steps

    def counted(kernel, first):
        def call(*args):
            if first is None:                   # advance_steps: the steps of the call
                calls.append(len(args[1]) - 1)
            else:                               # an entry of kernels.advance: its span
                calls.append(math.ceil((args[2] - args[1]) / args[3] * (1 - 1e-12)))
            return kernel(*args)
        return call

    monkeypatch.setattr(advance, "along_path", counted(along, True))
    monkeypatch.setattr(advance, "to_point", counted(to_point, True))
    monkeypatch.setattr(step, "advance_steps", counted(steps, None))
    for cls in (LineSimulator, _StepByStep):
        sim = cls(model, backend="numba")
        path = motion.path(sim.initialise().positions[-1])
        rows = []
        for k in range(1, int(round(20.0 / output_dt)) + 1):
            t = k * output_dt
            if mode == "path":
                res = sim.advance_path(t, path)
            else:
                position, velocity, _ = path(t)
                res = sim.advance(t, position.tolist(),
                                  None if mode == "linear" else velocity.tolist())
            rows.append(np.concatenate([res.positions.ravel(), res.velocities.ravel(),
                                        res.segment_tension, res.fairlead_force,
                                        res.anchor_force, res.tdp_position,
                                        [res.embedded_length, res.iterations, res.residual,
                                         res.time, sim.state.time],
                                        sim.state.accelerations.ravel(),
                                        sim.state.soil.ravel()]))
        runs.append((np.array(rows), sim.stats))
        if cls is LineSimulator:                # the compiled advance took these
            assert max(calls) == (4 if output_dt > 0.1 else 1) and len(calls) >= len(rows)
    (ours, our_stats), (loop, loop_stats) = runs
    assert our_stats == loop_stats
    assert np.array_equal(ours, loop)
    if deck == "catenary":
        assert our_stats.retried_steps > 0


def test_compiled_advance_refuses_what_the_python_path_refuses(case):
    """A call the compiled advance cannot make (the end point out of reach, under the
    mudline or not finite, a velocity not finite, a time not after the state's) changes
    nothing and raises what the Python path raises (the numpy backend's messages), and a
    call that is fine afterwards steps as if none of them had been tried."""
    from moorline import ConfigError
    model = case("A")
    sims = {backend: LineSimulator(model, backend=backend) for backend in ("numba", "numpy")}
    far = Surge(100.0, 100.0, ramp_periods=0.0).path(model.fairlead)   # out of reach at 10.3 s
    bad = [lambda s: s.advance_path(10.4, far),
           lambda s: s.advance(0.1, [200.0, 0.0, -301.0]),
           lambda s: s.advance(0.1, [float("nan"), 0.0, 0.0], [0.0, 0.0, 0.0]),
           lambda s: s.advance(0.1, [260.8, 0.0, 0.0], [0.0, 0.0, 0.0]),
           lambda s: s.advance(0.1, list(model.fairlead), [0.0, float("inf"), 0.0]),
           lambda s: s.advance(0.0, list(model.fairlead)),
           lambda s: s.advance(float("nan"), list(model.fairlead))]
    for sim in sims.values():
        sim.initialise()
    for call in bad:
        errors = []
        for sim in sims.values():
            state, stats = sim.state, replace(sim.stats)
            with pytest.raises((ConfigError, ValueError)) as info:
                call(sim)
            errors.append((type(info.value), str(info.value)))
            assert sim.state is state and sim.stats == stats
        assert errors[0] == errors[1]
    fast, reference = sims["numba"], LineSimulator(model, backend="numba")
    reference.initialise()
    for sim in (fast, reference):
        sim.advance(0.1, list(model.fairlead), [0.1, 0.0, 0.0])
    assert fast.stats == reference.stats
    assert fast.result == reference.result
    assert fast.state.to_bytes() == reference.state.to_bytes()
