"""The stepping API: equilibrium at rest, state save/restore, and the paper's slow surge."""
from dataclasses import replace

import numpy as np
import pytest

from moorline.dynamics import LineSimulator, SimulatorState
from moorline.io.config import load_config
from moorline.motions import Surge
from moorline.runs import LoadCase, SolverOptions, run_case


@pytest.mark.parametrize("letter", "AD")
def test_still_fairlead_stays_put(case, letter):
    """100 s with the fairlead held: no node drifts 1 mm, tension within 0.01%."""
    sim = LineSimulator(case(letter), dt_max=0.5)
    start = sim.initialise()
    x0 = start.positions[-1]
    for k in range(1, 101):
        res = sim.advance(float(k), x0)
    assert np.max(np.abs(res.positions - start.positions)) < 1e-3
    assert res.fairlead_tension == pytest.approx(start.fairlead_tension, rel=1e-4)


@pytest.mark.parametrize("letter", "AD")
def test_restore_is_bit_identical(case, letter):
    sim = LineSimulator(case(letter), dt_max=0.05)
    x0 = sim.initialise().positions[-1]
    sim.advance(1.0, x0 + [0.2, 0, 0])
    saved = SimulatorState.from_bytes(sim.get_state().to_bytes())
    first = sim.advance(1.5, x0 + [0.4, 0.1, 0])
    sim.set_state(saved)
    again = sim.advance(1.5, x0 + [0.4, 0.1, 0])
    assert np.array_equal(first.positions, again.positions)
    assert np.array_equal(first.fairlead_force, again.fairlead_force)
    assert np.array_equal(first.anchor_force, again.anchor_force)


@pytest.mark.slow
@pytest.mark.validation
def test_section52_slow_surge_case_d(case):
    """a = 12 m, T = 100 s, Case D: max fairlead tension within 2% of 10 238.9 kN."""
    run = run_case(LoadCase(line=case("D"), motion=Surge(12.0, 100.0), duration=200.0,
                            output_dt=0.5, solver=SolverOptions(dt_max=0.1),
                            fairlead_path="linear")).series
    last = run.column("time") > 100.0
    assert run.column("fairlead_tension")[last].max() / 1e3 == pytest.approx(10238.9, rel=0.02)


def _positions_after(scheme, rho_inf, dt_max):
    sim = LineSimulator(load_config("xiong2016-D"), dt_max=dt_max, scheme=scheme,
                        rho_inf=rho_inf)
    x0 = sim.initialise().positions[-1].copy()
    return sim.advance_path(10.0, Surge(3.0, 20.0).path(x0)).positions


@pytest.mark.slow
@pytest.mark.validation
@pytest.mark.parametrize("scheme,rho_inf", [("newmark", 1.0), ("generalized-alpha", 0.0)])
def test_schemes_are_second_order(scheme, rho_inf):
    """Node positions after 10 s of a smooth surge (Case D, 3 m / 20 s): the error against a
    dt = 1/160 s reference falls as dt^p with a fitted p >= 1.6 over dt = 0.2, 0.1, 0.05 s
    (measured 1.7-2.1; Newmark average acceleration and generalised-alpha are second order)."""
    ref = _positions_after(scheme, rho_inf, 1 / 160)
    dts = np.array([0.2, 0.1, 0.05])
    errors = [np.max(np.abs(_positions_after(scheme, rho_inf, dt) - ref)) for dt in dts]
    order = np.polyfit(np.log(dts), np.log(errors), 1)[0]
    assert order >= 1.6


def test_any_communication_step_works(case):
    """Steps from 1e-4 s to 10 s, fixed or variable, reach the same state as uniform steps
    of dt_max (the fairlead moving linearly within each call; the slow motion keeps the
    difference of the two paths small)."""
    model = case("D")
    ends = np.array([1e-4, 2e-4, 0.05, 0.3, 10.3, 20.3, 20.31, 25.0])
    target = lambda t: np.array([200.0 + 2.0 * np.sin(2 * np.pi * t / 100.0), 0.0, 0.0])  # noqa: E731
    varied = LineSimulator(model, dt_max=0.1)
    varied.initialise()
    for t in ends:
        res_varied = varied.advance(float(t), target(t))
    uniform = LineSimulator(model, dt_max=0.1)
    uniform.initialise()
    for k in range(1, 251):
        res_uniform = uniform.advance(k / 10.0, target(k / 10.0))
    assert res_varied.time == res_uniform.time == 25.0
    assert res_varied.fairlead_tension == pytest.approx(res_uniform.fairlead_tension, rel=2e-3)



def test_tension_model_of_a_segment_changing_state(case):
    """The linear tension model with one segment switched: a slack segment modelled taut
    predicts the exact force once a move along it has made it taut (the law is linear in
    its length), and a taut segment modelled slack exerts nothing."""
    from moorline.forces import SegmentGeometry
    from moorline.forces.tension import tension_load, tension_model_change
    from moorline.mesh import discretise

    mesh = discretise(case("A"))
    arc = mesh.arc_length
    j = 12
    stretch = np.where(np.arange(mesh.n_segments) == j, 1.0 - 1e-4, 1.0 + 1e-3)
    x = np.concatenate([[0.0], np.cumsum(mesh.length * stretch)])
    y = np.stack([x, np.zeros_like(arc), np.zeros_like(arc)], axis=1)   # segment j slack
    geom = SegmentGeometry.of(y)
    tension, load = tension_load(mesh, geom, slack_tangent=False)
    modelled = np.ones(mesh.n_segments, bool)
    force, dfdy = tension_model_change(mesh, geom, tension, modelled)
    move = np.zeros_like(y)
    move[j + 1:, 0] = 3e-4 * mesh.length[j]                  # segment j to strain 2e-4
    jac = load.dfdy.dense() + dfdy.dense()
    predicted = load.force + force + (jac @ move.ravel()).reshape(y.shape)
    exact = tension_load(mesh, SegmentGeometry.of(y + move))[1].force
    assert np.max(np.abs(predicted - exact)) <= 1e-9 * np.max(np.abs(exact))
    modelled = geom.length > mesh.length                      # each in its own state ...
    modelled[j + 1] = False                                   # ... but a taut one slack
    force, _ = tension_model_change(mesh, geom, tension, modelled)
    alone = np.zeros_like(y)
    alone[j + 1] = tension[j + 1] * geom.tangent[j + 1]
    alone[j + 2] = -alone[j + 1]
    assert np.allclose(force, -alone)


def test_solver_stats_count_the_work(case):
    """``stats`` counts internal steps, force evaluations and LU factorisations since
    initialise(): 2 s in calls of 0.25 s with dt_max 0.1 s are 3 internal steps a call."""
    sim = LineSimulator(case("D"), dt_max=0.1)
    sim.initialise()
    for k in range(1, 9):
        sim.advance(0.25 * k, [200.0 + 0.5 * np.sin(0.5 * k), 0.0, 0.0])
    stats = sim.stats
    assert stats.steps == 24 and stats.retried_steps == 0
    # every step: one evaluation per iteration plus the converged one, one LU per iteration
    assert stats.evaluations >= stats.steps + 1
    assert stats.evaluations - stats.steps <= stats.factorisations
    sim.initialise()
    assert sim.stats.steps == sim.stats.evaluations == 0


def rotated_about_z(model, angle):
    """The same line turned by ``angle`` [rad] about the vertical through the origin."""
    from dataclasses import replace

    c, s = np.cos(angle), np.sin(angle)
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return replace(model, anchor=turn @ model.anchor,
                   fairlead=turn @ model.fairlead), turn


@pytest.mark.parametrize("letter", "AD")
def test_dynamics_do_not_depend_on_the_heading(case, letter):
    """A line turned 35 degrees about the vertical and surged along its own heading gives the
    same tensions and TDP distance as the paper's x-z plane line: soil (friction, 3D bearing
    direction, sliders), drag, added mass and seabed are written in 3D. Tolerance 1e-5: each
    run converges its residual to 1e-6 of the largest tension (the solver's tolerance), so
    the two agree to about that, and 40 steps may add up; an x-z plane assumption anywhere
    would be off by percents (cos 35 deg = 0.82)."""
    model = case(letter)
    turned, turn = rotated_about_z(model, np.radians(35.0))
    runs = []
    for line, heading in ((model, np.eye(3)), (turned, turn)):
        # 4 s of the 6 m / 10 s surge, ramped, along the line's heading
        s = run_case(LoadCase(line=line, motion=Surge(6.0, 10.0, direction=heading[:, 0]),
                              duration=4.0, output_dt=0.1, solver=SolverOptions(dt_max=0.1),
                              fairlead_path="linear")).series
        runs.append(np.column_stack([s.column("fairlead_tension"), s.column("anchor_tension"),
                                     np.hypot(s.column("tdp_x"), s.column("tdp_y")),
                                     s.column("tdp_z")])[1:])
    np.testing.assert_allclose(runs[1], runs[0], rtol=1e-5, atol=1e-6)


@pytest.mark.validation
def test_line_in_a_side_current_settles_where_reactions_balance_drag(case):
    """Case D, still fairlead, a uniform 0.5 m/s current along +y: the line settles (nodes
    slower than 1 mm/s) pushed toward +y, and the y reactions of fairlead and anchor
    balance the drag of Eq. 5 on the resting line, computed here from its final shape, to
    0.5% (what is left of the transients)."""
    from moorline.model import Current

    model = case("D")
    current = Current(z=np.array([-310.0, 0.0]),
                      velocity=np.array([[0.0, 0.5, 0.0], [0.0, 0.5, 0.0]]))
    model = replace(model, environment=replace(model.environment, current=current))
    sim = LineSimulator(model, dt_max=0.5)
    sim.initialise()
    for k in range(1, 1201):
        res = sim.advance(0.5 * k, model.fairlead)
    assert np.max(np.abs(res.velocities)) < 1e-3
    y = res.positions
    assert np.all(y[1:-1, 1] > 0.0)
    mesh = sim.mesh
    delta = np.diff(y, axis=0)
    tau = delta / np.linalg.norm(delta, axis=1)[:, None]
    u = np.array([0.0, 0.5, 0.0])
    ut = (tau @ u)[:, None] * tau
    un = u - ut
    q = 0.5 * model.environment.water_density * mesh.diameter * mesh.length
    drag = (q * mesh.cdn)[:, None] * np.linalg.norm(un, axis=1)[:, None] * un \
        + (q * mesh.cdt)[:, None] * np.abs(tau @ u)[:, None] * ut
    total_drag_y = np.sum(drag[:, 1])
    reactions_y = res.fairlead_force[1] + res.anchor_force[1]
    assert reactions_y == pytest.approx(total_drag_y, rel=5e-3)    # the line's pull on them


def test_axial_damping_fades_in_so_tension_is_continuous(case):
    """T = EA e + c de/dt min(1, e / DAMPING_ONSET) while taut: no jump when a segment snaps
    taut, and a segment unloading faster than its damping allows goes slack, not push."""
    from dataclasses import replace

    from moorline.forces import SegmentGeometry
    from moorline.forces.tension import DAMPING_ONSET, segment_tension
    from moorline.mesh import discretise

    mesh = discretise(case("D"))
    mesh = replace(mesh, axial_damping=np.full(mesh.n_segments, 1e6))
    x = np.concatenate([[0.0], np.cumsum(mesh.length)])
    velocities = np.zeros((mesh.n_nodes, 3))
    velocities[1::2, 0] = 0.1                             # every other segment stretching
    for strain, share in ((-1e-9, 0.0), (1e-9, 1e-4), (0.5 * DAMPING_ONSET, 0.5),
                          (2 * DAMPING_ONSET, 1.0)):
        y = np.stack([x * (1 + strain), 0 * x, 0 * x], axis=1)
        tension = segment_tension(mesh, SegmentGeometry.of(y), velocities)
        rate = np.diff(velocities[:, 0]) / mesh.length
        expected = mesh.axial_stiffness * max(strain, 0.0) + 1e6 * rate * share
        # atol: the strain of nodes up to 370 m from the origin rounds to ~1e-14: EA x 1e-14
        np.testing.assert_allclose(tension, np.maximum(expected, 0.0), rtol=1e-6, atol=1e-4)
    assert np.min(tension) == 0.0                         # the shortening ones: slack


@pytest.mark.slow
def test_refined_damped_line_runs_the_wave_surge(case):
    """The paper's Case D cut into 144 and 288 segments (0.5 and 0.25 m chain at the
    padeye), with the axial damping ratio 0.5 of the MoorDyn cross-check deck, runs the
    6 m / 10 s surge: slack chain snapping taut on short segments is where Newton used to
    cycle (the damping's onset, the halved reversals and the damped retries). The peaks are
    within 0.1% of the 36-segment deck's (the mesh convergence of the damped line)."""
    from pathlib import Path

    from moorline.io.moordyn import read_moordyn
    from moorline.mesh import discretise, refined

    deck = read_moordyn(Path(__file__).parent / "data" / "xiong2016-D-zeta05.dat")
    peaks = []
    for factor in (1, 4, 8):
        model = refined(deck, factor, keep_damping_ratio=True)
        result = run_case(LoadCase(line=model, motion=Surge(6.0, 10.0), duration=30.0,
                                   output_dt=0.1))
        assert result.ok, result.failure
        peaks.append(result.statistics["fairlead_tension"]["max"])
    assert discretise(model).n_segments == 288
    assert peaks[1:] == pytest.approx([peaks[0]] * 2, rel=1e-3)


@pytest.mark.slow
def test_catenary_on_the_seabed_runs_at_coarse_steps():
    """The three-chain catenary deck (370 m of chain on the seabed, axial damping ratio 0.5)
    runs its 4 m / 14 s surge at 0.1 s steps: its touchdown node, where a node lands on the
    seabed at speed, is where a damping switched on at full strength made Newton cycle
    (failed at 33.4 s). The peak is that of the 0.01 s steps within 0.5% (the MoorDyn
    cross-check's coupling step, tests/test_moordyn.py)."""
    from pathlib import Path

    from validation.crosscheck import surge_case
    from moorline.io.moordyn import read_moordyn_deck

    deck = read_moordyn_deck(Path(__file__).parent / "data" / "catenary-3chain.dat")
    coarse = run_case(surge_case(deck, Surge(4.0, 14.0), 42.0, 0.1, dt_max=0.1))
    fine = run_case(surge_case(deck, Surge(4.0, 14.0), 42.0, 0.01, dt_max=0.05))
    assert coarse.ok and fine.ok
    assert coarse.statistics["fairlead_tension"]["max"] == pytest.approx(
        fine.statistics["fairlead_tension"]["max"], rel=5e-3)
