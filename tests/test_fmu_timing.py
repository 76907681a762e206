"""Input timing of the FMU (issue 11, issue 14 item 4): the path over a communication step,
and real-master runs against the exact motion, with references that tell the timings apart.

The direct reference is :func:`moorline.runs.run_case` with ``fairlead_path="exact"``: the
solver driven along the exact surge (position, velocity and acceleration of the path at every internal step), with
the same internal step as the FMU. The FMU is run by fmpy's ``simulate_fmu`` (through
``moorline.fmu.host.simulate``), which sets the inputs at the start of each step.
"""
from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from optional_deps import require

require("pythonfmu")
require("fmpy")

from moorline.dynamics import LineSimulator  # noqa: E402
from moorline.fmu.host import FmuFile, FmuInstance, simulate  # noqa: E402
from moorline.fmu.timing import (END_OF_STEP, STANDARD, InputHistory,  # noqa: E402
                                 extrapolate, point_velocity)
from moorline.io.config import load_config  # noqa: E402
from moorline.motions import Surge  # noqa: E402
from moorline.runs import LoadCase, SolverOptions, run_case  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CASE = "xiong2016-A"
SURGE = Surge(6.0, 10.0)          # the paper's wave-frequency surge (Section 5.2)
PERIODS = 4


@pytest.fixture(scope="module")
def fmu_path(tmp_path_factory):
    spec = importlib.util.spec_from_file_location("build_fmu", ROOT / "build_fmu.py")
    build_fmu = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(build_fmu)
    return build_fmu.build(CASE, tmp_path_factory.mktemp("fmu_timing"))


# ---------------------------------------------------------------- the path (unit)
def quadratic(t):
    """A quadratic motion [m] and its velocity [m/s] in 3-D."""
    a, b, c = np.array([1.0, -2.0, 0.5]), np.array([0.3, 0.1, -0.7]), np.array([-0.2, 0.05, 1.1])
    return a + b * t + c * t * t, b + 2.0 * c * t


UNEVEN = [0.0, 0.13, 0.2, 0.47]


@pytest.mark.unit
def test_point_velocity_is_exact_for_a_quadratic_at_uneven_spacing():
    times = UNEVEN
    points = [quadratic(t)[0] for t in times]
    np.testing.assert_allclose(point_velocity(times, points), quadratic(times[-1])[1],
                               rtol=0, atol=1e-13)
    # a chord or a first-order slope would not be: the test can fail
    chord = (points[-1] - points[-2]) / (times[-1] - times[-2])
    assert np.max(np.abs(chord - quadratic(times[-1])[1])) > 1e-2


@pytest.mark.unit
@pytest.mark.parametrize("h", [0.05, 0.31])
def test_extrapolation_is_exact_for_a_quadratic_at_uneven_spacing(h):
    times = UNEVEN
    points = [quadratic(t)[0] for t in times]
    position, velocity = extrapolate(times, points, times[-1] + h)
    expected = quadratic(times[-1] + h)
    np.testing.assert_allclose(position, expected[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(velocity, expected[1], rtol=0, atol=1e-12)


@pytest.mark.unit
def test_history_end_points_for_both_timings():
    """standard: the inputs are the values at t0, the end point is the quadratic's value and
    slope at t0 + h; end_of_step: the inputs are the values at t0 + h. A retried step (same
    t0) replaces the point instead of adding one."""
    times = UNEVEN
    for timing in (STANDARD, END_OF_STEP):
        history = InputHistory(timing)
        history.start(times[0], quadratic(times[0])[0])
        for t0, t1 in zip(times[:-1], times[1:]):
            given = quadratic(t0 if timing == STANDARD else t1)[0]
            _, _, entries = history.step_end(t0, 0.9 * (t1 - t0), given + 5.0)  # discarded
            target, velocity, entries = history.step_end(t0, t1 - t0, given)
            history.commit(entries)
        assert len(history.entries) == 3
        np.testing.assert_allclose(target, quadratic(times[-1])[0], rtol=0, atol=1e-12)
        if timing == END_OF_STEP or t0 > times[1]:      # three points: exact
            np.testing.assert_allclose(velocity, quadratic(times[-1])[1], rtol=0, atol=1e-12)


@pytest.mark.unit
def test_velocity_inputs_extrapolate_with_the_given_velocity():
    """With velocities set: p + v h + a h^2 / 2 with a from the last two velocities (exact
    for a quadratic)."""
    history = InputHistory(STANDARD)
    history.start(0.0, quadratic(0.0)[0])
    for t0, t1 in zip(UNEVEN[:-1], UNEVEN[1:]):
        p, v = quadratic(t0)
        target, velocity, entries = history.step_end(t0, t1 - t0, p, v)
        history.commit(entries)
    np.testing.assert_allclose(target, quadratic(UNEVEN[-1])[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(velocity, quadratic(UNEVEN[-1])[1], rtol=0, atol=1e-12)


# ---------------------------------------------------------------- against the exact motion
def direct_run(dt_max: float, output_step: float):
    """Fairlead tension [N] at every ``output_step`` along the exact surge."""
    result = run_case(LoadCase(line=CASE, motion=SURGE, duration=PERIODS * SURGE.period,
                               output_dt=output_step, solver=SolverOptions(dt_max=dt_max),
                               fairlead_path="exact"))
    assert result.failure is None
    return result.series.column("time"), result.series.column("fairlead_tension")


def input_signal(times, velocities: bool = False):
    """fmpy's input table: the exact fairlead positions (and velocities) at ``times``."""
    path = SURGE.path(load_config(CASE).fairlead)
    names = ["fairlead_x", "fairlead_y", "fairlead_z"]
    if velocities:
        names += ["fairlead_vx", "fairlead_vy", "fairlead_vz"]
    signal = np.zeros(len(times), dtype=[("time", float)] + [(n, float) for n in names])
    signal["time"] = times
    for t_index, t in enumerate(times):
        position, velocity, _ = path(float(t))
        values = list(position) + (list(velocity) if velocities else [])
        for name, value in zip(names, values):
            signal[name][t_index] = value
    return signal


def fmu_run(fmu_path, h: float, dt_max: float, timing: str = STANDARD,
            velocities: bool = False):
    times = h * np.arange(int(round(PERIODS * SURGE.period / h)) + 1)
    result = simulate(fmu_path, stop_time=PERIODS * SURGE.period, step_size=h,
                      input=input_signal(times, velocities), output=["fairlead_tension"],
                      start_values={"config": CASE, "dt_max": dt_max, "input_timing": timing})
    return result["time"], result["fairlead_tension"]


def peak_and_phase(times, tension):
    """Max [N] and phase [deg] of the first harmonic of the tension over the last period
    (the samples of one whole period, the last one excluded)."""
    last = times >= times[-1] - SURGE.period - 1e-9
    t, y = times[last][:-1], tension[last][:-1]
    harmonic = np.sum(y * np.exp(-2j * np.pi * t / SURGE.period))
    return float(y.max()), float(np.degrees(np.angle(harmonic)))


@pytest.mark.slow
@pytest.mark.validation
def test_standard_timing_matches_the_exact_motion_at_01_s(fmu_path):
    """h = 0.1 s, the solver's default internal step for both: peak within 0.3 % and phase
    within 0.5 deg of the direct run along the exact motion (issue 11's targets; measured
    6.6e-5 and 0.05 deg). The same master feeding an end_of_step FMU, i.e. one step late,
    lags by 3.6 deg: the two references differ by more than the tolerance."""
    dt_max = 0.1
    peak, phase = peak_and_phase(*direct_run(dt_max, 0.1))
    got_peak, got_phase = peak_and_phase(*fmu_run(fmu_path, 0.1, dt_max))
    assert abs(got_peak / peak - 1.0) < 3e-3
    assert abs(got_phase - phase) < 0.5
    _, late_phase = peak_and_phase(*fmu_run(fmu_path, 0.1, dt_max, END_OF_STEP))
    assert abs(late_phase - phase) > 3 * 0.5       # 0.1 s of 10 s: 3.6 deg


@pytest.mark.slow
@pytest.mark.validation
def test_standard_timing_converges_as_the_step_shrinks(fmu_path):
    """0.05 s internal steps everywhere, communication steps 0.2, 0.1, 0.05 s: the phase
    and peak errors against the exact motion decrease (measured 0.75 / 0.053 / 0.021 deg and
    1.4e-3 / 3.3e-5 / 1.4e-5), and the finest is within 0.1 deg and 1e-4."""
    dt_max = 0.05
    peak, phase = peak_and_phase(*direct_run(dt_max, 0.05))
    errors = []
    for h in (0.2, 0.1, 0.05):
        got_peak, got_phase = peak_and_phase(*fmu_run(fmu_path, h, dt_max))
        errors.append((abs(got_phase - phase), abs(got_peak / peak - 1.0)))
    phases, peaks = zip(*errors)
    assert phases[0] > phases[1] > phases[2] and peaks[0] > peaks[1] > peaks[2], errors
    assert phases[2] < 0.1 and peaks[2] < 1e-4, errors


@pytest.mark.slow
@pytest.mark.validation
def test_velocity_inputs_are_used_when_connected(fmu_path):
    """The master passes the exact velocity too: within the same targets, and not the same
    numbers as without it (the inputs reach the path)."""
    dt_max = 0.1
    peak, phase = peak_and_phase(*direct_run(dt_max, 0.1))
    t, with_v = fmu_run(fmu_path, 0.1, dt_max, velocities=True)
    got_peak, got_phase = peak_and_phase(t, with_v)
    assert abs(got_peak / peak - 1.0) < 3e-3 and abs(got_phase - phase) < 0.5
    _, without_v = fmu_run(fmu_path, 0.1, dt_max)
    assert not np.array_equal(with_v, without_v)


# ---------------------------------------------------------------- end_of_step = before
def previous_reference(times, positions) -> np.ndarray:
    """The FMU's computation before standard timing existed (its old host harness, written
    out here independently): the inputs are the fairlead at t + h, reached along the
    Hermite path whose end velocity is the slope of the quadratic through the last three
    inputs (the chord on the first step)."""
    sim = LineSimulator(load_config(CASE))
    rows = [sim.initialise(positions[0], time=float(times[0])).fairlead_tension]
    for k in range(1, len(times)):
        t, p = times[max(0, k - 2):k + 1], positions[max(0, k - 2):k + 1]
        if len(t) == 2:
            velocity = (p[1] - p[0]) / (t[1] - t[0])
        else:
            t0, t1, t2 = t
            velocity = ((t2 - t1) / ((t0 - t1) * (t0 - t2)) * p[0]
                        + (t2 - t0) / ((t1 - t0) * (t1 - t2)) * p[1]
                        + (2 * t2 - t0 - t1) / ((t2 - t0) * (t2 - t1)) * p[2])
        rows.append(sim.advance(float(times[k]), positions[k],
                                velocity=velocity).fairlead_tension)
    return np.array(rows)


@pytest.mark.slow
def test_end_of_step_reproduces_the_previous_behaviour(fmu_path):
    times = np.concatenate([[0.0], np.cumsum(np.resize([0.1, 0.05, 0.2, 0.07], 60))])
    path = SURGE.path(load_config(CASE).fairlead)
    positions = np.array([path(float(t))[0] for t in times])
    line = FmuInstance(FmuFile.open(fmu_path), config=CASE, input_timing=END_OF_STEP)
    tension_at = list(line.channels.output_names).index("fairlead_tension")
    got = np.concatenate([[line.outputs()[tension_at]],
                          line.run(times, positions)[:, tension_at]])
    line.close()
    expected = previous_reference(times, positions)
    np.testing.assert_allclose(got, expected, rtol=1e-9)
