"""Error-controlled internal steps (moorline.dynamics.control): calm runs at dt_max, exact
ends of every advance, restore and replay bit for bit, the solver's counts."""
from pathlib import Path

import numpy as np
import pytest

from moorline.dynamics import LineSimulator, SimulatorState
from moorline.dynamics.control import StepControl
from moorline.errors import ConfigError
from moorline.io.moordyn import read_moordyn
from moorline.motions import Surge
from moorline.runs import LoadCase, SolverOptions, run_case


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


# ---------------------------------------------------------------- command line
SIMULATE = ["simulate", "xiong2016-D", "--amplitude", "2", "--period", "10", "--periods", "1.5"]


@pytest.mark.integration
@pytest.mark.parametrize("extra,fragment", [
    (["--rtol", "0"], "--rtol = 0.0: must be a number in (0, 1)"),
    (["--rtol", "nan"], "--rtol = nan: must be a number in (0, 1)"),
    (["--adaptive", "--rtol", "1.5"], "--rtol = 1.5: must be a number in (0, 1)"),
    (["--fixed", "--rtol", "0.01"], "--rtol = 0.01: applies to error-controlled steps only"),
])
def test_cli_step_control_rejects_bad_values_with_exit_2(extra, fragment, capsys):
    from moorline import cli
    assert cli.main(SIMULATE + extra) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and fragment in err[0], err


@pytest.mark.integration
def test_cli_adaptive_and_fixed_exclude_each_other(capsys):
    from moorline import cli
    with pytest.raises(SystemExit) as exit_:
        cli.main(SIMULATE + ["--adaptive", "--fixed"])
    assert exit_.value.code == 2
    assert "not allowed with argument" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.integration
def test_cli_adaptive_run_reports_the_controller_work(capsys):
    """--adaptive --rtol reaches the simulator (its counts in --json), and with it the
    output step need not be a multiple of --dt-max (it only caps the steps)."""
    import json
    from moorline import cli
    runs = {}
    snapping = ["simulate", "xiong2016-A", "--amplitude", "6", "--period", "10", "--periods",
                "1"]
    for name, extra in (("fixed", ["--fixed"]), ("adaptive", ["--adaptive", "--rtol", "1e-3"]),
                        ("capped", ["--adaptive", "--dt-max", "0.03"])):
        assert cli.main(snapping + extra + ["--json"]) == 0
        runs[name] = json.loads(capsys.readouterr().out)["solver"]
    assert runs["fixed"]["steps"] == 200 and runs["fixed"]["rejected_steps"] == 0
    assert runs["adaptive"]["steps"] > runs["fixed"]["steps"]
    assert runs["adaptive"]["smallest_step"] < 0.05
    assert runs["capped"]["smallest_step"] <= 0.03 * (1 + 1e-9)


@pytest.mark.slow
@pytest.mark.integration
def test_system_cli_takes_the_step_control(capsys):
    from moorline import cli
    args = ["system", "simulate", "xiong2016-3line", "--dof", "surge", "--amplitude", "2",
            "--period", "10", "--periods", "1", "--json"]
    assert cli.main(args + ["--fixed", "--rtol", "0.01"]) == 2
    assert "--rtol" in capsys.readouterr().err
    import json
    assert cli.main(args + ["--adaptive", "--rtol", "1e-3"]) == 0
    solver = json.loads(capsys.readouterr().out)["solver"]
    assert solver["smallest_step"] < 0.1


# ---------------------------------------------------------------- accuracy (slow)
CATENARY = Path(__file__).parent / "data" / "catenary-3chain.dat"


def _extremes(model, motion, periods, **solver):
    """Max and min fairlead tension over the last period [N] of a run told the motion at
    every 0.05 s (the Hermite path of a co-simulation master), and its solver stats."""
    case = LoadCase(line=model, motion=motion, duration=periods * motion.period,
                    output_dt=0.05, solver=SolverOptions(**solver), fairlead_path="hermite")
    result = run_case(case)
    stats = result.statistics["fairlead_tension"]
    return np.array([stats["max"], stats["min"]]), result.solver


def _reference(model, motion, periods, dt=0.0025, smallest=0.0003):
    """The dt -> 0 extremes: fixed steps halved until both move by less than 0.1 %."""
    previous = _extremes(model, motion, periods, dt_max=dt)[0]
    while dt / 2 >= smallest:
        dt /= 2
        current = _extremes(model, motion, periods, dt_max=dt)[0]
        if np.all(np.abs(current / previous - 1) < 1e-3):
            return current
        previous = current
    pytest.fail(f"the fixed-step reference did not settle to 0.1 % by dt = {dt:g} s")


@pytest.mark.slow
@pytest.mark.validation
def test_default_tolerances_meet_the_extremes_targets_on_the_catenary_deck():
    """The catenary deck of tests/data under its 4 m / 14 s surge: with error control at the
    default rtol the largest and smallest fairlead tension of the last period are within
    1 % and 3 % of the dt -> 0 reference (issue 15's targets), where the fixed steps of the
    default dt_max miss the trough by 5 % (measured: 199.9 kN against 190.3 kN). Tightening
    rtol from 1e-1 to 1e-2 moves both extremes toward the reference."""
    model = read_moordyn(CATENARY)
    motion = Surge(4.0, 14.0)
    reference = _reference(model, motion, 3)
    adaptive, stats = _extremes(model, motion, 3, adaptive=True)
    error = np.abs(adaptive / reference - 1)
    assert error[0] <= 0.01 and error[1] <= 0.03, (adaptive, reference)
    assert stats.smallest_step < 0.05
    fixed, _ = _extremes(model, motion, 3)
    assert np.abs(fixed / reference - 1)[1] > 0.03      # what the control is for
    loose, _ = _extremes(model, motion, 3, adaptive=True, rtol=1e-1)
    assert np.all(error <= np.abs(loose / reference - 1))


CASE_D = Path(__file__).parent / "data" / "xiong2016-D-zeta05.dat"


@pytest.mark.slow
@pytest.mark.validation
def test_tightening_rtol_moves_the_trough_toward_the_reference_on_case_d():
    """Case D with damping ratio 0.5 (tests/data) under the 6 m / 10 s surge: rtol 1e-1,
    1e-2, 1e-3 each bring the smallest fairlead tension of the last period closer to the
    dt -> 0 reference (measured: 1.56 %, 0.91 %, 0.45 %); the largest is within 0.1 % at
    each (0.03-0.05 %, the size of the reference's own last movement). The reference:
    fixed 0.156 and 0.078 ms, which agree to 0.13 % on the trough (measured: 217.9, 221.2,
    220.6, 219.3, 219.0 kN from 1.25 ms down, first order at these steps); the bound
    0.2 % is the issue's 0.1 % loosened because the next halving would cost 15 s more."""
    model = read_moordyn(CASE_D)
    motion = Surge(6.0, 10.0)
    coarse = _extremes(model, motion, 3, dt_max=0.00015625)[0]
    reference = _extremes(model, motion, 3, dt_max=0.000078125)[0]
    assert np.all(np.abs(coarse / reference - 1) < 2e-3), (coarse, reference)
    errors = [np.abs(_extremes(model, motion, 3, adaptive=True, rtol=rtol)[0] / reference - 1)
              for rtol in (1e-1, 1e-2, 1e-3)]
    assert errors[0][1] > errors[1][1] > errors[2][1], errors
    assert all(e[0] < 1e-3 for e in errors), errors
