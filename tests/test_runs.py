"""The case runner: LoadCase -> run_case -> CaseResult, and the motions (issue 9, item 2).

Every case, motion and result pickles to an equal object (a sweep runs them on worker
processes); the case id is a hash of the parameters, the same in every process.
"""
from __future__ import annotations

import math
import pickle
import subprocess
import sys

import numpy as np
import pytest

from moorline import ConfigError, ConvergenceError
from moorline.dynamics import LineSimulator
from moorline.io.config import load_config
from moorline.motions import Harmonic, MotionTable, Surge
from moorline.runs import COLUMNS, CaseResult, LoadCase, SolverOptions, TimeSeries, run_case

X0 = np.array([200.0, 0.0, 0.0])


def table_file(tmp_path, times, positions, header=True):
    path = tmp_path / "motion.csv"
    lines = ["time,x,y,z"] if header else []
    lines += [",".join(repr(float(v)) for v in (t, *p)) for t, p in zip(times, positions)]
    path.write_text("\n".join(lines) + "\n")
    return path


def motions(tmp_path):
    times = np.linspace(0.0, 4.0, 41)
    positions = X0 + np.column_stack([0.5 * np.sin(times), 0.1 * times, 0.0 * times])
    path = table_file(tmp_path, times, positions)
    return [Surge(6.0, 10.0), Harmonic(10.0, amplitude=(2.0, 1.0, 0.5), phase=(0.0, 1.0, 2.0)),
            MotionTable.from_csv(path), MotionTable.from_csv(path, interpolation="cubic")]


def test_every_motion_pickles_to_an_equal_motion(tmp_path):
    for motion in motions(tmp_path):
        back = pickle.loads(pickle.dumps(motion))
        assert back == motion and hash(back) == hash(motion)
        path = pickle.loads(pickle.dumps(motion.path(X0)))
        for a, b in zip(path(1.25), motion.at(1.25, X0)):
            np.testing.assert_array_equal(a, b)


def test_harmonic_is_exact_and_matches_surge():
    """Velocity and acceleration are the derivatives of the position (central differences
    to 1e-6 relative), and a harmonic along x with no phase is the surge, bit for bit."""
    h = Harmonic(7.0, amplitude=(2.0, -1.0, 0.5), phase=(0.3, 1.0, -2.0), ramp_periods=1.0)
    for t in (1.3, 4.1, 9.5):
        e = 1e-4
        p0, v0, a0 = h.at(t, X0)
        (pm, vm, _), (pp, vp, _) = h.at(t - e, X0), h.at(t + e, X0)
        np.testing.assert_allclose((pp - pm) / (2 * e), v0, rtol=1e-6, atol=1e-9)
        np.testing.assert_allclose((vp - vm) / (2 * e), a0, rtol=1e-6, atol=1e-8)
    surge, same = Surge(6.0, 10.0, ramp_periods=0.5), Harmonic(10.0, (6.0, 0, 0), ramp_periods=0.5)
    for t in np.linspace(0.0, 20.0, 101):
        for a, b in zip(surge.at(t, X0), same.at(t, X0)):
            np.testing.assert_array_equal(a, b)


def test_motion_table_interpolates(tmp_path):
    """Linear: the straight line between samples, its slope as velocity. Cubic: a spline that
    reproduces a cubic polynomial exactly (not-a-knot), with its derivatives."""
    times = np.linspace(0.0, 3.0, 7)
    cubic = lambda t: np.array([t**3 - t, 2.0 * t, 0.5 * t**2])          # noqa: E731
    path = table_file(tmp_path, times, [cubic(t) for t in times], header=False)
    linear = MotionTable.from_csv(path, relative=True)
    p, v, a = linear.at(0.75, X0)
    np.testing.assert_allclose(p, X0 + 0.5 * (cubic(0.5) + cubic(1.0)), rtol=1e-14)
    np.testing.assert_allclose(v, (cubic(1.0) - cubic(0.5)) / 0.5, rtol=1e-14)
    assert not a.any()
    spline = MotionTable.from_csv(path, interpolation="cubic")
    p, v, a = spline.at(1.3, X0)
    np.testing.assert_allclose(p, cubic(1.3), rtol=1e-12)
    np.testing.assert_allclose(v, [3 * 1.3**2 - 1, 2.0, 1.3], rtol=1e-12)
    np.testing.assert_allclose(a, [6 * 1.3, 0.0, 1.0], rtol=1e-10, atol=1e-10)
    with pytest.raises(ConfigError, match="covers 0 .. 3 s"):
        spline.at(3.5, X0)


@pytest.mark.parametrize("text, field", [
    ("time,x,y,z\n0,1,2,3\n1,1,2\n", "motion.csv:3"),
    ("0,1,2,3\n0,1,2,3\n", "motion.times"),
    ("1,1,2,3\n2,1,2,3\n", "motion.times"),
    ("0,1,2,3\n1,nan,2,3\n", "motion.positions"),
])
def test_bad_motion_tables_name_the_field(tmp_path, text, field):
    path = tmp_path / "motion.csv"
    path.write_text(text)
    with pytest.raises(ConfigError) as info:
        MotionTable.from_csv(path)
    assert info.value.field == field


def test_a_case_and_its_result_pickle(tmp_path):
    case = LoadCase(line="xiong2016-D", motion=Surge(2.0, 10.0), duration=1.0, output_dt=0.1,
                    solver=SolverOptions(dt_max=0.1))
    assert pickle.loads(pickle.dumps(case)) == case
    result = run_case(case)
    back = pickle.loads(pickle.dumps(result))
    assert isinstance(back, CaseResult) and back == result
    assert back.series.columns == COLUMNS and len(back.series) == 11
    model_case = LoadCase(line=load_config("xiong2016-A"), motion=motions(tmp_path)[2],
                          duration=2.0)
    assert pickle.loads(pickle.dumps(model_case)) == model_case


def test_a_failed_result_pickles_with_its_error(monkeypatch):
    original = LineSimulator.advance_path

    def failing(self, time, path):
        if time > 0.25:
            raise ConvergenceError("forced", iterations=3, residual=1.0, time=time)
        return original(self, time, path)

    monkeypatch.setattr(LineSimulator, "advance_path", failing)
    result = run_case(LoadCase(line="xiong2016-D", motion=Surge(2.0, 10.0), duration=1.0,
                               output_dt=0.1))
    assert not result.ok and result.statistics is None
    assert result.series.failure_time == pytest.approx(0.3) and len(result.series) == 3
    back = pickle.loads(pickle.dumps(result))
    assert back == result and back.failure == result.failure


def test_run_case_is_the_simulator_driven_along_the_motion():
    """The record is what the simulator gives when advanced along the motion step by step."""
    motion = Harmonic(8.0, amplitude=(3.0, 1.0, -0.5), ramp_periods=0.5)
    case = LoadCase(line="xiong2016-D", motion=motion, duration=2.0, output_dt=0.25,
                    solver=SolverOptions(dt_max=0.125))
    result = run_case(case)
    sim = LineSimulator(load_config("xiong2016-D"), dt_max=0.125)
    sim.initialise()
    path = motion.path(sim.model.fairlead)
    for k, row in enumerate(result.series.rows[1:], start=1):
        res = sim.advance_path(0.25 * k, path)
        assert row[COLUMNS.index("fairlead_tension")] == res.fairlead_tension
        np.testing.assert_array_equal(row[1:4], res.positions[-1])
    assert result.solver == sim.stats
    assert result.statistics["fairlead_tension"]["max"] == result.series.column(
        "fairlead_tension")[result.series.column("time") >= 2.0 - 8.0].max()


def test_fairlead_paths_agree_at_fine_output_steps():
    """'hermite' and 'linear' tell the simulator the motion at the output steps only; at
    0.05 s output steps on a 10 s surge they are within 0.1% (hermite) and 0.5% (linear) of
    the exact path in peak tension: the interpolation error of each path over one step."""
    stats = {}
    for way in ("exact", "hermite", "linear"):
        case = LoadCase(line="xiong2016-D", motion=Surge(2.0, 10.0), duration=10.0,
                        output_dt=0.05, fairlead_path=way)
        stats[way] = run_case(case).statistics["fairlead_tension"]["max"]
    assert stats["hermite"] == pytest.approx(stats["exact"], rel=1e-3)
    assert stats["linear"] == pytest.approx(stats["exact"], rel=5e-3)


def test_the_backend_is_a_solver_option():
    """The compiled kernels and the numpy reference through run_case: every statistic of the
    same case within 1e-9 of the largest tension (they differ by rounding only: a step's
    Newton iterations converge to 1e-6 of the largest tension, so 1e-9 of it flags any
    difference in the physics; relative to the near-slack minimum anchor tension, 2 kN,
    the rounding shows at 3e-9)."""
    runs = {}
    for backend in ("numpy", "numba"):
        case = LoadCase(line="xiong2016-A", motion=Surge(6.0, 10.0), duration=10.0,
                        solver=SolverOptions(backend=backend))
        assert case.parameters()["solver.backend"] == backend
        runs[backend] = run_case(case)
    scale = runs["numpy"].statistics["fairlead_tension"]["max"]
    for channel, stats in runs["numpy"].statistics.items():
        if channel.endswith("tension"):
            for stat, value in stats.items():
                assert runs["numba"].statistics[channel][stat] == pytest.approx(
                    value, rel=0.0, abs=1e-9 * scale)
    tdp = runs["numpy"].statistics["tdp_x"]
    assert runs["numba"].statistics["tdp_x"] == pytest.approx(tdp, rel=1e-9)
    assert runs["numba"].solver == runs["numpy"].solver


@pytest.mark.slow      # starts a fresh Python process
def test_parameters_are_flat_and_the_id_is_stable_across_processes():
    case = LoadCase(line="xiong2016-A", motion=Surge(6.0, 10.0), duration=40.0,
                    solver=SolverOptions(dt_max=0.05), name="label only")
    params = case.parameters()
    assert all(isinstance(v, (str, int, float, bool, type(None))) for v in params.values())
    assert params["motion.kind"] == "surge" and params["motion.amplitude"] == 6.0
    assert params["motion.direction_x"] == 1.0 and params["solver.dt_max"] == 0.05
    assert params["window"] == 10.0
    code = ("from moorline.runs import LoadCase, SolverOptions; from moorline.motions import "
            "Surge; print(LoadCase(line='xiong2016-A', motion=Surge(6.0, 10.0), duration=40.0,"
            " solver=SolverOptions(dt_max=0.05)).case_id)")
    other = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           check=True).stdout.strip()
    assert other == case.case_id and len(other) == 12
    changed = LoadCase(line="xiong2016-A", motion=Surge(6.0, 10.0 + 1e-12), duration=40.0,
                       solver=SolverOptions(dt_max=0.05))
    assert changed.case_id != case.case_id


@pytest.mark.parametrize("kwargs, field", [
    ({"duration": 0.0}, "duration"),
    ({"output_dt": -0.1}, "output_dt"),
    ({"output_dt": 50.0}, "output_dt"),
    ({"fairlead_path": "spline"}, "fairlead_path"),
    ({"motion": "surge"}, "motion"),
    ({"line": 3}, "line"),
    ({"solver": {"dt_max": 0.1}}, "solver"),
])
def test_invalid_cases_name_the_field(kwargs, field):
    args = {"line": "xiong2016-A", "motion": Surge(6.0, 10.0), "duration": 40.0, **kwargs}
    with pytest.raises(ConfigError) as info:
        LoadCase(**args)
    assert info.value.field == field
    with pytest.raises(ConfigError, match="solver.dt_max = nan"):
        SolverOptions(dt_max=math.nan)


def test_time_series_record():
    series = TimeSeries([[0.0, 1.0], [1.0, 3.0], [2.0, 2.0]], ("time", "fairlead_tension"),
                        wall_time=0.5)
    assert series.last_period_stats(1.0) == {"fairlead_tension": {"max": 3.0, "min": 2.0,
                                                                  "mean": 2.5}}
    assert series.real_time_factor == 4.0
    with pytest.raises(KeyError, match="no column 'tdp_x'"):
        series.column("tdp_x")
