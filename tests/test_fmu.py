"""The FMI 2.0 co-simulation FMU (issue 4): model description, fmpy and libcosim runs.

The FMU is built once per session (``build_fmu.build``) and driven through fmpy's
``FMU2Slave`` in this process; the instances run the moorline copy bundled in the FMU
(``moorline.fmu.bundle``). Its outputs are checked against the same computation made
without the FMU (``moorline.fmu.host.path_reference``: the same engine, steps and input
path), with the solver's defaults (the FMU's parameters start at them) unless a test says
otherwise; the timing against the exact motion is in ``test_fmu_timing.py``.

The lines and motions (moorline's ``Surge``, one-period ramp) are parametrisable:
``MOORLINE_FMU_CASE`` (default xiong2016-D), ``MOORLINE_FMU_OTHER_CASE`` (xiong2016-A, the
second instance), ``MOORLINE_FMU_SLOW`` ("12,100,20": amplitude m, period s, duration s),
``MOORLINE_FMU_FAST`` ("6,10,12", the communication-step test).
"""
from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import textwrap
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from optional_deps import require  # noqa: E402

require("pythonfmu")
require("fmpy")
from fmpy import read_model_description  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

from moorline import solve_static  # noqa: E402
from moorline.dynamics.simulator import (DEFAULT_DT_MAX, DEFAULT_RHO_INF,  # noqa: E402
                                         DEFAULT_SCHEME)
from moorline.fmu.host import (FmuFile, FmuInstance, FmuRunError,  # noqa: E402
                               path_reference, run_fmu, run_series)
from moorline.fmu.line import LINE_CHANNELS  # noqa: E402
from moorline.io.config import load_config  # noqa: E402
from moorline.motions import Surge  # noqa: E402
from moorline.statics import TOLERANCE  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("build_fmu", ROOT / "build_fmu.py")
build_fmu = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(build_fmu)

INPUTS = LINE_CHANNELS.position_names
OUTPUTS = LINE_CHANNELS.output_names
outputs_of = LINE_CHANNELS.output_values


def fairlead_positions(surge: Surge, x0, times) -> np.ndarray:
    """The exact positions (n, 3) [m] of ``surge.path(x0)`` at ``times`` [s]."""
    path = surge.path(np.asarray(x0, dtype=float))
    return np.array([path(float(t))[0] for t in times])


DISCARD = 2
KN = 1e3


@dataclass(frozen=True)
class Motion:
    """A surge and how long it runs."""

    surge: Surge
    duration: float   # [s]

    @classmethod
    def from_env(cls, name: str, default: str) -> "Motion":
        """From ``"amplitude,period,duration"`` [m, s, s] in env var ``name`` or ``default``."""
        amplitude, period, duration = (float(v) for v in
                                       os.environ.get(name, default).split(","))
        return cls(Surge(amplitude, period), duration)

    def positions(self, x0, times) -> np.ndarray:
        """Fairlead positions (n, 3) [m] at ``times`` [s] from ``x0`` [m]."""
        return fairlead_positions(self.surge, x0, times)


CASE = os.environ.get("MOORLINE_FMU_CASE", "xiong2016-D")
OTHER_CASE = os.environ.get("MOORLINE_FMU_OTHER_CASE", "xiong2016-A")
SLOW = Motion.from_env("MOORLINE_FMU_SLOW", "12,100,20")
FAST = Motion.from_env("MOORLINE_FMU_FAST", "6,10,12")


def uniform_times(step: float, duration: float, start: float = 0.0) -> np.ndarray:
    return start + step * np.arange(int(round(duration / step)) + 1)


def variable_times(duration: float) -> np.ndarray:
    steps = np.resize([0.1, 0.05, 0.2, 0.07, 0.13, 0.01], 1000)
    times = np.concatenate([[0.0], np.cumsum(steps)])
    return times[times <= duration + 1e-12]


@pytest.fixture(scope="session")
def fmu(tmp_path_factory) -> FmuFile:
    return FmuFile.open(build_fmu.build("xiong2016-A", tmp_path_factory.mktemp("fmu")))


def assert_close(actual, expected, rel: float) -> None:
    """Per output, |actual - expected| <= rel * (largest |expected| of that output)."""
    scale = np.maximum(np.max(np.abs(expected), axis=0), 1.0)
    worst = np.max(np.abs(actual - expected) / scale)
    assert worst <= rel, f"largest difference {worst:.3g} of the output's scale"


def x0_of(config: str) -> np.ndarray:
    return load_config(config).fairlead.copy()


# ---------------------------------------------------------------- model description
def test_validate_fmu_has_no_problems(fmu):
    assert validate_fmu(str(fmu.path)) == []


def test_model_description_declares_the_interface(fmu):
    md = fmu.md
    variables = {v.name: v for v in md.modelVariables}
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    assert md.coSimulation.canHandleVariableCommunicationStepSize
    assert {u.name for u in md.unitDefinitions} == {"N", "m", "s", "m/s"}
    for name in INPUTS:
        assert (variables[name].causality, variables[name].unit) == ("input", "m")
        assert (variables[f"fairlead_v{name[-1]}"].causality,
                variables[f"fairlead_v{name[-1]}"].unit) == ("input", "m/s")
    for name in OUTPUTS:
        unit = "m" if name in ("tdp_x", "tdp_y", "tdp_z") else "N"
        assert (variables[name].causality, variables[name].unit) == ("output", unit)
    assert variables["dt_max"].unit == "s"
    solver = {"dt_max": DEFAULT_DT_MAX, "rho_inf": DEFAULT_RHO_INF, "newton_tolerance": TOLERANCE}
    for name, default in solver.items():      # the start values follow the solver's defaults
        assert float(variables[name].start) == default
    assert variables["scheme"].start == DEFAULT_SCHEME
    assert variables["input_timing"].start == "standard"
    for name in ("config", "dt_max", "scheme", "rho_inf", "newton_tolerance", "input_timing"):
        assert (variables[name].causality, variables[name].variability) == ("parameter",
                                                                              "fixed")
    assert all(v.description for v in md.modelVariables)
    assert all(u.dependencies == [] for u in md.outputs)
    assert {u.variable.name for u in md.initialUnknowns} == set(OUTPUTS)
    assert md.defaultExperiment is not None
    assert variables["config"].start == "xiong2016-A"
    assert float(variables["fairlead_x"].start) == pytest.approx(200.0)


def test_fmu_bundles_moorline_and_its_requirements(fmu):
    with zipfile.ZipFile(fmu.path) as zf:
        names = set(zf.namelist())
        requirements = zf.read("resources/requirements.txt").decode()
        module = zf.read("resources/slavemodule.txt").decode().strip()
    assert module == "moorline_fmu_slave"
    assert {"resources/moorline/__init__.py", "resources/moorline/cases/xiong2016-A.toml",
            "resources/moorline/dynamics/simulator.py",
            "resources/moorline/fmu/bundle.py"} <= names
    assert not any("__pycache__" in n for n in names)
    assert "numpy" in requirements and "scipy" in requirements


@pytest.mark.slow
def test_bundled_code_runs_a_moving_fairlead_in_a_fresh_process(fmu, tmp_path):
    """In a fresh process whose own moorline is imported and sabotaged (its solver raises),
    ``simulate_fmu`` drives the fairlead along the surge: the FMU runs its bundled copy
    (modules from its resources folder, under their own name) and matches the on-time
    computation of this checkout to 1e-9 of each output's scale."""
    times = uniform_times(0.1, 2.0)
    positions = FAST.positions(x0_of(CASE), times)
    signal = np.zeros(len(times), dtype=[("time", float)] + [(n, float) for n in INPUTS])
    signal["time"] = times
    for k, name in enumerate(INPUTS):
        signal[name] = positions[:, k]
    np.save(tmp_path / "signal.npy", signal)
    script = textwrap.dedent(f"""
        import json, sys
        import numpy as np
        import moorline.dynamics.simulator as host

        def sabotaged(*args, **kwargs):
            raise RuntimeError("the host's moorline ran")

        host.LineSimulator.advance_path = sabotaged
        from fmpy import simulate_fmu
        signal = np.load("signal.npy")
        result = simulate_fmu({str(fmu.path)!r}, start_time=0.0, stop_time=2.0,
                              step_size=0.1, output_interval=0.1, input=signal,
                              start_values={{"config": {CASE!r}}}, output={list(OUTPUTS)!r})
        bundled = [m.__file__ for k, m in sys.modules.items()
                   if k.startswith("moorline_fmu_") and k.endswith("dynamics.simulator")]
        print(json.dumps({{"files": bundled, "rows": [list(map(float, r))[1:]
                                                      for r in result]}}))
        from moorline.fmu.process_exit import exit_process
        exit_process(0)    # pythonfmu's exit-time bug: moorline.fmu.process_exit
    """)
    done = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout.strip().splitlines()[-1])
    assert report["files"] and all("resources" in f for f in report["files"])
    assert_close(np.array(report["rows"]), path_reference(CASE, times, positions), 1e-9)


@pytest.mark.slow
def test_build_cli_with_a_config_file(tmp_path):
    """``build_fmu.py --config FILE``: the file is bundled and is the default config; the
    inputs start at its fairlead."""
    text = (ROOT / "moorline" / "cases" / f"{CASE}.toml").read_text()
    line_file = tmp_path / "my_line.toml"
    line_file.write_text(text.replace("position = [200.0, 0.0, 0.0]",
                                      "position = [198.0, 0.0, 0.0]"))
    done = subprocess.run([sys.executable, str(ROOT / "build_fmu.py"), "--config",
                           str(line_file), "--out", str(tmp_path / "out")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "0 problem(s)" in done.stdout
    path = tmp_path / "out" / "MooringLine.fmu"
    md = read_model_description(str(path))
    variables = {v.name: v for v in md.modelVariables}
    assert variables["config"].start == "my_line.toml"
    assert float(variables["fairlead_x"].start) == pytest.approx(198.0)
    own = FmuFile.open(path)
    line = FmuInstance(own)
    static = solve_static(load_config(line_file))
    np.testing.assert_allclose(line.outputs(), outputs_of(static), rtol=1e-12, atol=1e-9)
    line.close()


# ---------------------------------------------------------------- initialisation
def test_outputs_valid_after_initialisation_at_the_config_fairlead(fmu):
    line = FmuInstance(fmu, config=CASE)
    static = solve_static(load_config(CASE))
    np.testing.assert_allclose(line.outputs(), outputs_of(static), rtol=1e-12, atol=1e-9)
    assert line.slave.getReal([fmu.vr[n] for n in INPUTS]) == list(x0_of(CASE))
    line.close()


def test_initial_fairlead_is_the_inputs_at_the_end_of_initialisation(fmu):
    target = x0_of(CASE) + [1.5, 0.5, -1.0]
    line = FmuInstance(fmu, config=CASE, inputs=target, initialise=False)
    during = line.outputs()               # asked for in initialisation mode
    line.slave.exitInitializationMode()
    static = solve_static(load_config(CASE), target)
    np.testing.assert_allclose(during, outputs_of(static), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(line.outputs(), outputs_of(static), rtol=1e-12, atol=1e-9)
    line.close()


def test_get_and_set_of_mixed_and_unknown_value_references(fmu):
    """Channels are served from the slave's value table; a list mixing them with a
    parameter, or holding an unknown reference, still answers: the known values, NaN for
    the unknown one with an error message, never a fatal status; a set of an unknown
    reference sets the others and reports it."""
    line = FmuInstance(fmu, config=CASE)
    vr = fmu.vr
    tension = line.outputs()[OUTPUTS.index("fairlead_tension")]
    assert line.slave.getReal([vr["fairlead_tension"], vr["dt_max"], vr["fairlead_x"]]) \
        == [tension, DEFAULT_DT_MAX, x0_of(CASE)[0]]
    unknown = max(vr.values()) + 7
    got = line.slave.getReal([vr["fairlead_x"], unknown])
    assert got[0] == x0_of(CASE)[0] and np.isnan(got[1])
    assert f"value references [{vr['fairlead_x']}, {unknown}]" in line.text()
    line.slave.setReal([vr["fairlead_x"], unknown], [x0_of(CASE)[0] + 1.0, 5.0])
    assert f"set of value reference {unknown}" in line.text()
    assert line.slave.getReal([vr["fairlead_x"]]) == [x0_of(CASE)[0] + 1.0]
    line.close()


@pytest.mark.parametrize("name, value, expected", [
    ("config", "no-such-case", "no-such-case"),
    ("scheme", "runge-kutta", "scheme"),
    ("dt_max", -1.0, "dt_max"),
])
def test_failed_initialisation_is_reported_and_steps_are_discarded(fmu, name, value, expected):
    params = {"config": CASE, name: value}
    line = FmuInstance(fmu, **params)            # exitInitializationMode itself returns OK
    assert "initialisation failed" in line.text() and expected in line.text()
    assert np.all(np.isnan(line.outputs()))
    with pytest.raises(FMICallException) as failure:
        line.step(0.0, 0.1, x0_of(CASE))
    assert failure.value.status == DISCARD
    assert "not initialised" in line.messages[-1][1]
    line.close()


# ---------------------------------------------------------------- stepping
@pytest.mark.parametrize("times", [
    pytest.param(uniform_times(0.1, SLOW.duration), id="steps-0.1s"),
    pytest.param(variable_times(SLOW.duration), id="variable-steps"),
    pytest.param(uniform_times(0.1, 3.0, start=50.0), id="start-50s"),
])
def test_fmu_equals_path_reference(fmu, times):
    positions = SLOW.positions(x0_of(CASE), times - times[0])
    expected = path_reference(CASE, times, positions)
    actual = run_fmu(fmu, times, positions, config=CASE)
    assert_close(actual, expected, rel=1e-9)


def test_outputs_through_fmpy_hash_as_the_direct_computation(fmu):
    """Every output after every doStep through fmpy (all of them read each step, the
    touchdown point included) is the direct computation's bit for bit: the SHA-256 of the
    run's outputs is the same (the slave serves what the engine's result holds, in no other
    arithmetic); a second instance in the same process repeats it."""
    import hashlib

    times = uniform_times(0.1, FAST.duration)
    positions = FAST.positions(x0_of(OTHER_CASE), times)
    expected = path_reference(OTHER_CASE, times, positions)
    digests = {hashlib.sha256(run_fmu(fmu, times, positions, config=OTHER_CASE).tobytes())
               .hexdigest() for _ in range(2)}
    assert digests == {hashlib.sha256(expected.tobytes()).hexdigest()}
    assert np.ptp(expected[:, OUTPUTS.index("tdp_x")]) > 0.0   # the touchdown point moves


@pytest.mark.parametrize("scheme", [{"scheme": "newmark"},
                                    {"scheme": "generalized-alpha", "rho_inf": 0.8,
                                     "newton_tolerance": 1e-8}], ids=["newmark", "alpha-0.8"])
def test_solver_parameters_reach_the_solver(fmu, scheme):
    times = uniform_times(0.1, 3.0)
    positions = FAST.positions(x0_of(CASE), times)
    expected = path_reference(CASE, times, positions, **scheme)
    actual = run_fmu(fmu, times, positions, config=CASE, **scheme)
    assert_close(actual, expected, rel=1e-9)
    assert not np.allclose(actual, path_reference(CASE, times, positions), rtol=1e-9)


@pytest.mark.slow
def test_communication_steps_of_01_and_001_s_give_the_same_peak(fmu):
    """The C1 path (standard timing): peak fairlead tension at 0.1 s and 0.01 s
    communication steps within 1e-3 (same 0.01 s internal steps; measured 5.8e-4, so the
    margin is 1.7x). The same path with a first-order (chord) end velocity moves it by
    1.4e-2 and a linear path by 1.1e-2: both fail here."""
    peaks = []
    for step in (0.1, 0.01):
        times = uniform_times(step, FAST.duration)
        outputs = run_fmu(fmu, times, FAST.positions(x0_of(CASE), times), config=CASE,
                          dt_max=0.01)
        peaks.append(outputs[:, OUTPUTS.index("fairlead_tension")].max())
    assert peaks[0] == pytest.approx(peaks[1], rel=1e-3)


def test_two_instances_with_different_configs_stay_independent(fmu):
    times = uniform_times(0.1, 5.0)
    cases = (CASE, OTHER_CASE)
    paths = [SLOW.positions(x0_of(case), times) for case in cases]
    alone = [run_fmu(fmu, times, path, config=case) for case, path in zip(cases, paths)]
    lines = [FmuInstance(fmu, f"line{i}", config=case) for i, case in enumerate(cases)]
    together = [[line.outputs()] for line in lines]
    for k in range(1, len(times)):
        for line, path, rows in zip(lines, paths, together):
            rows.append(line.step(times[k - 1], times[k] - times[k - 1], path[k - 1]))
    for line in lines:
        line.close()
    for rows, reference in zip(together, alone):
        np.testing.assert_array_equal(np.array(rows), reference)
    assert not np.allclose(alone[0], alone[1])


def test_touchdown_outputs_asked_or_saved_are_those_of_the_last_step(fmu):
    """The touchdown point outputs, asked after any step, or saved in an FMU state without
    having been asked, are that step's values. The compiled advance computes the
    touchdown point with the step (cheaper than deriving it from the result when asked,
    which only results made otherwise do): none is derived here."""
    times = uniform_times(0.1, 3.0)
    positions = FAST.positions(x0_of(CASE), times)
    reference = path_reference(CASE, times, positions)
    few = [fmu.vr[n] for n in ("fairlead_fx", "fairlead_fy", "fairlead_fz")]
    lazy = [fmu.vr[n] for n in ("tdp_x", "tdp_y", "tdp_z", "tdp_tension")]
    at = [OUTPUTS.index(n) for n in ("tdp_x", "tdp_y", "tdp_z", "tdp_tension")]
    line = FmuInstance(fmu, config=CASE)
    results = fmu.package().results               # the bundled copy's
    derived, computed = results._touchdown, []

    def counted(*args):
        computed.append(1)
        return derived(*args)

    results._touchdown = counted
    try:
        for k in range(1, len(times)):
            line.set_inputs(positions[k - 1])
            line.slave.doStep(times[k - 1], times[k] - times[k - 1])
            forces = line.slave.getReal(few)
            np.testing.assert_array_equal(forces, reference[k, :3])
            if k % 7 == 0:
                np.testing.assert_array_equal(line.slave.getReal(lazy), reference[k, at])
            if k == 20:
                state = line.slave.getFMUstate()      # the touchdown point never asked for
                k_state = k
    finally:
        results._touchdown = derived
    assert computed == []                 # every step the compiled advance's
    line.slave.setFMUstate(state)
    np.testing.assert_array_equal(line.outputs(), reference[k_state])
    line.slave.freeFMUstate(state)
    line.close()


# ---------------------------------------------------------------- FMU state
def test_get_set_and_serialised_state_repeat_the_run(fmu):
    times = uniform_times(0.1, 6.0)
    positions = SLOW.positions(x0_of(CASE), times)
    k1 = 30
    line = FmuInstance(fmu, config=CASE)
    line.run(times[:k1 + 1], positions[:k1 + 1])
    at_t1 = line.outputs()
    state = line.slave.getFMUstate()
    blob = line.slave.serializeFMUstate(state)
    first = line.run(times, positions, first=k1 + 1)

    line.slave.setFMUstate(state)
    np.testing.assert_array_equal(line.outputs(), at_t1)
    np.testing.assert_array_equal(line.run(times, positions, first=k1 + 1), first)

    restored = line.slave.deSerializeFMUstate(blob)
    line.slave.setFMUstate(restored)
    np.testing.assert_array_equal(line.run(times, positions, first=k1 + 1), first)
    line.slave.freeFMUstate(restored)
    line.slave.freeFMUstate(state)
    line.close()

    # into a fresh instance with other parameters: the state brings its own line
    fresh = FmuInstance(fmu, "fresh")
    state = fresh.slave.deSerializeFMUstate(blob)
    fresh.slave.setFMUstate(state)
    np.testing.assert_array_equal(fresh.outputs(), at_t1)
    np.testing.assert_array_equal(fresh.run(times, positions, first=k1 + 1), first)
    fresh.slave.freeFMUstate(state)
    fresh.close()


def test_garbage_state_bytes_are_refused_and_the_instance_goes_on(fmu):
    times = uniform_times(0.1, 1.0)
    positions = SLOW.positions(x0_of(CASE), times)
    line = FmuInstance(fmu, config=CASE)
    state = line.slave.deSerializeFMUstate(b"not a state at all")
    line.slave.setFMUstate(state)
    assert "setFMUstate failed" in line.text()
    assert_close(line.run(times, positions), path_reference(CASE, times, positions)[1:], 1e-9)
    line.slave.freeFMUstate(state)
    line.close()


# ---------------------------------------------------------------- errors
def far_away(config):
    return x0_of(config) + [1000.0, 0.0, 0.0]


@pytest.mark.parametrize("bad, expected", [
    pytest.param(lambda p: p + [np.nan, 0, 0], "fairlead_x = nan is not a finite number",
                 id="nan"),
    pytest.param(lambda p: p + [0, 0, np.inf], "fairlead_z = inf is not a finite number",
                 id="inf"),
    pytest.param(lambda p: far_away(CASE), "from the padeye; the line reaches", id="1km"),
])
def test_bad_input_is_discarded_and_a_restore_recovers(fmu, bad, expected):
    times = uniform_times(0.1, 2.0)
    positions = SLOW.positions(x0_of(CASE), times)
    reference = path_reference(CASE, times, positions)
    k1 = 10
    line = FmuInstance(fmu, config=CASE)
    line.run(times[:k1 + 1], positions[:k1 + 1])
    state = line.slave.getFMUstate()
    with pytest.raises(FMICallException) as failure:
        line.step(times[k1], 0.1, bad(positions[k1]))
    assert failure.value.status == DISCARD
    status, message = line.messages[-1]
    assert status == DISCARD and expected in message
    assert "%%" not in message          # escaped for printf, formatted back by the master
    assert line.slave.getString([fmu.vr["last_message"]])[0].decode() == message
    line.slave.setFMUstate(state)
    assert_close(line.run(times, positions, first=k1 + 1), reference[k1 + 1:], 1e-9)
    line.slave.freeFMUstate(state)
    line.close()


def test_out_of_reach_message_keeps_its_percent_sign(fmu):
    line = FmuInstance(fmu, config=CASE)
    with pytest.raises(FMICallException):
        line.step(0.0, 0.1, far_away(CASE))
    assert "10% strain" in line.messages[-1][1]
    line.close()


def test_solver_failure_is_discarded_and_the_line_stays_usable(fmu, monkeypatch):
    """A ConvergenceError inside doStep (injected into the bundled copy the FMU runs in this
    process)."""
    times = uniform_times(0.1, 1.0)
    positions = SLOW.positions(x0_of(CASE), times)
    line = FmuInstance(fmu, config=CASE)
    bundled = fmu.package()
    assert bundled.__name__ != "moorline"

    def no_convergence(self, state, t1, path, *damping):
        raise bundled.errors.ConvergenceError(
            f"Newton did not converge at t = {t1:.6g} s (injected)", iterations=25,
            residual=1.0, time=t1)

    monkeypatch.setattr(bundled.dynamics.simulator.LineSimulator, "_newton_step",
                        no_convergence)
    with pytest.raises(FMICallException) as failure:
        line.step(0.0, 0.1, positions[1])
    assert failure.value.status == DISCARD
    assert "did not converge" in line.messages[-1][1]
    monkeypatch.undo()
    # the step is retried from the same communication point, as after fmi2Discard
    assert_close(line.run(times, positions), path_reference(CASE, times, positions)[1:], 1e-9)
    line.close()


def test_step_from_another_time_is_discarded(fmu):
    line = FmuInstance(fmu, config=CASE)
    line.step(0.0, 0.1, x0_of(CASE))
    with pytest.raises(FMICallException):
        line.step(5.0, 0.1, x0_of(CASE))
    assert "set an FMU state" in line.messages[-1][1]
    line.close()


# ---------------------------------------------------------------- paper, through the FMU
def fmu_peak(fmu: FmuFile, config: str, surge: Surge, periods: int, step: float) -> float:
    """Max fairlead tension [kN] over the last of ``periods`` periods of ``surge`` through the
    FMU at ``step`` [s] communication steps, with the FMU's default solver parameters."""
    times = uniform_times(step, periods * surge.period)
    series, error = run_series(fmu, times, fairlead_positions(surge, x0_of(config), times),
                               config=config)
    assert error is None, error
    return series.last_period_stats(surge.period)["fairlead_tension"]["max"] / KN


@pytest.mark.parametrize("config, paper", [("xiong2016-D", 10238.9), ("xiong2016-A", 10262.8)],
                         ids=["case-D", "case-A"])
@pytest.mark.slow
def test_section52_slow_surge_through_the_fmu(fmu, config, paper):
    """a = 12 m, T = 100 s, 0.5 s communication steps: max fairlead tension of the second
    period within 2% of the paper's (Case D 10 238.9 kN, Case A 10 262.8 kN)."""
    assert fmu_peak(fmu, config, Surge(12.0, 100.0), 2, 0.5) == pytest.approx(paper, rel=0.02)


def test_section52_wave_frequency_case_a_through_the_fmu(fmu):
    """a = 6 m, T = 10 s, Case A, 0.1 s communication steps: max fairlead tension of the third
    period within 4% of the paper's 5604.3 kN (measured 5789 kN, +3.3%)."""
    # 4%: the dynamics issue's tolerance for this number (tests/test_section52.py,
    # test_wave_surge_case_a_peak_and_ordering); the FMU issue asks for the same tolerances.
    assert fmu_peak(fmu, "xiong2016-A", Surge(6.0, 10.0), 3, 0.1) == pytest.approx(
        5604.3, rel=0.04)


# ---------------------------------------------------------------- libcosim
SINE_SOURCE = '''
"""Test helper FMU: the fairlead surge of moorline.motions.Surge (the host's moorline)."""
import numpy as np
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

from moorline.motions import Surge


class MoorlineTestSineSource(Fmi2Slave):
    description = "fairlead surge x0 + r(t) a sin(2 pi t / T), one-period ramp r(t)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.x0, self.y0, self.z0 = 200.0, 0.0, 0.0
        self.amplitude, self.period, self.time = 12.0, 100.0, 0.0
        for name in ("x0", "y0", "z0", "amplitude", "period"):
            self.register_variable(Real(name, causality=Fmi2Causality.parameter,
                                        variability=Fmi2Variability.fixed))
        for k, name in enumerate(("x", "y", "z")):
            self.register_variable(Real(name, causality=Fmi2Causality.output,
                                        variability=Fmi2Variability.continuous,
                                        getter=lambda k=k: self.position()[k]))

    def position(self):
        x0 = np.array([self.x0, self.y0, self.z0])
        return Surge(self.amplitude, self.period).path(x0)(self.time)[0].tolist()

    def do_step(self, current_time, step_size):
        self.time = current_time + step_size
        return True
'''


@pytest.mark.slow
def test_libcosim_runs_the_fmu_driven_by_a_sine_source(fmu, tmp_path):
    """libcosim (fixed step 0.1 s) with a pythonfmu sine source connected to the fairlead.
    libcosim sets each step's inputs to the source's values at the step's start, the FMI
    standard timing: the line must match the on-time computation (the exact positions at
    the communication points through the same input path) to 1e-6 of the peak; the same
    computation fed one step late differs from it by more than 100 times that (asserted),
    so this test tells an on-time FMU from one that lags a step."""
    cosim = require("libcosimpy.CosimExecution")   # loads its native libcosimc on import
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    from pythonfmu import FmuBuilder

    source_file = tmp_path / "moorline_test_sine_source.py"
    source_file.write_text(SINE_SOURCE)
    source_fmu = FmuBuilder.build_FMU(source_file, dest=tmp_path / "out")
    x0 = x0_of(CASE)
    step, n = 0.1, int(round(SLOW.duration / 0.1))

    log_output_level(CosimLogLevel.ERROR)
    execution = cosim.CosimExecution.from_step_size(int(round(step * 1e9)))
    src = execution.add_local_slave(CosimLocalSlave(fmu_path=str(source_fmu),
                                                    instance_name="source"))
    line = execution.add_local_slave(CosimLocalSlave(fmu_path=str(fmu.path),
                                                     instance_name="line"))
    src_vr = {v.name.decode(): v.reference for v in execution.slave_variables(src)}
    line_vr = {v.name.decode(): v.reference for v in execution.slave_variables(line)}
    for name, value in zip(("x0", "y0", "z0"), x0):
        assert execution.real_initial_value(src, src_vr[name], float(value))
    assert execution.real_initial_value(src, src_vr["amplitude"], SLOW.surge.amplitude)
    assert execution.real_initial_value(src, src_vr["period"], SLOW.surge.period)
    assert execution.string_initial_value(line, line_vr["config"], CASE)
    # a Real parameter through libcosim; the default, so that the reference run needs none
    assert execution.real_initial_value(line, line_vr["dt_max"], DEFAULT_DT_MAX)
    for axis in "xyz":
        execution.connect_real_variables(src, src_vr[axis], line, line_vr[f"fairlead_{axis}"])
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    tension = []
    for _ in range(n):
        assert execution.step(), execution.status()
        tension.append(observer.last_real_values(line, [line_vr["fairlead_tension"]])[0])

    times = uniform_times(step, SLOW.duration)
    positions = SLOW.positions(x0, times)
    tension_at = OUTPUTS.index("fairlead_tension")
    on_time = path_reference(CASE, times, positions)[1:, tension_at]
    late = path_reference(CASE, times, np.vstack([positions[:1], positions[:-1]]))[
        1:, tension_at]
    scale = np.max(np.abs(on_time))
    tolerance = 1e-6
    assert np.max(np.abs(late - on_time)) / scale > 100 * tolerance
    assert np.max(np.abs(np.array(tension) - on_time)) / scale < tolerance
