"""MooringSystem.fmu through fmpy: the model description (structured per-line names,
units), the outputs against the same engine driven without the FMU, state save/restore,
two instances, a discarded step, and the OSP model description.

The FMU is built once per module (``build_fmu.build_system``, the bundled ``oc4-semi``);
its instances run the moorline copy bundled in the FMU. The reference is the engine of
:mod:`moorline.fmu.system` driven along the same input path
(:class:`moorline.fmu.timing.InputHistory`) in this process: equal to 1e-9 (the same
arithmetic; the bundled copy is the same code).
"""
from __future__ import annotations

import importlib.util
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from optional_deps import require  # noqa: E402

require("pythonfmu")
require("fmpy")
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

from moorline.fmu.host import FmuFile, FmuInstance, engine_reference  # noqa: E402
from moorline.fmu.system import OSP_NAMESPACE, system_channels, system_engine  # noqa: E402
from moorline.system import SystemStatics, load_system  # noqa: E402

pytestmark = [pytest.mark.integration, pytest.mark.slow]

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("build_fmu", ROOT / "build_fmu.py")
build_fmu = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(build_fmu)

CHANNELS = system_channels(3)
AMPLITUDE = np.array([3.0, 1.5, 0.8, 0.02, 0.03, 0.04])


def poses(times) -> np.ndarray:
    """A 6-DOF motion sampled at ``times``: ramped sines of 8 s period."""
    t = np.asarray(times)[:, None]
    ramp = np.clip(t / 4.0, 0.0, 1.0)
    return AMPLITUDE * ramp * np.sin(2 * np.pi * t / 8.0)


@pytest.fixture(scope="module")
def fmu(tmp_path_factory) -> FmuFile:
    out = tmp_path_factory.mktemp("system_fmu")
    build_fmu.build_system("oc4-semi", out)
    return FmuFile.open(out / "MooringSystem.fmu")


def reference(config: str, times, inputs) -> np.ndarray:
    """The FMU's computation without the FMU (standard input timing)."""
    return engine_reference(system_engine(load_system(config).n_lines), config, times, inputs)


def test_model_description(fmu):
    assert validate_fmu(str(fmu.path)) == []
    variables = {v.name: v for v in fmu.md.modelVariables}
    for name in ("x", "roll", "yaw_rate", "force_x", "moment_z", "line[1].fairlead_tension",
                 "line[3].uplift_angle", "line[2].tdp_x"):
        assert name in variables
    assert variables["force_x"].unit == "N" and variables["moment_y"].unit == "N.m"
    assert variables["roll"].unit == "rad" and variables["x"].causality == "input"
    assert variables["line[1].fairlead_tension"].causality == "output"
    assert fmu.md.coSimulation.canGetAndSetFMUstate


def test_outputs_after_initialisation_are_the_statics(fmu):
    """At the neutral pose the FMU's outputs are the static solution's (to 1e-9)."""
    instance = FmuInstance(fmu, "rest", channels=CHANNELS)
    outputs = dict(zip(CHANNELS.output_names, instance.outputs()))
    instance.close()
    statics = SystemStatics(load_system("oc4-semi")).solve()
    assert outputs["force_z"] == pytest.approx(statics.force[2], rel=1e-9)
    assert outputs["line[2].fairlead_tension"] == pytest.approx(
        statics.lines[1].fairlead_tension, rel=1e-9)


def test_fmu_equals_the_engine_and_state_restore_repeats(fmu):
    """A 6-DOF motion at 0.1 s steps equals the engine run without the FMU (1e-9), and
    getFMUstate / setFMUstate and the serialised state repeat the rest of the run bit for
    bit."""
    times = np.round(np.arange(0.0, 4.0 + 1e-9, 0.1), 10)
    inputs = poses(times)
    expected = reference("oc4-semi", times, inputs)
    instance = FmuInstance(fmu, "run", inputs=inputs[0], channels=CHANNELS)
    k1 = 20
    first = instance.run(times[:k1 + 1], inputs[:k1 + 1])
    state = instance.slave.getFMUstate()
    blob = instance.slave.serializeFMUstate(state)
    rest = instance.run(times, inputs, first=k1 + 1)
    np.testing.assert_allclose(np.vstack([first, rest]), expected[1:], rtol=1e-9,
                               atol=1e-9 * np.max(np.abs(expected)))
    instance.slave.setFMUstate(state)
    np.testing.assert_array_equal(instance.run(times, inputs, first=k1 + 1), rest)
    restored = instance.slave.deSerializeFMUstate(blob)
    instance.slave.setFMUstate(restored)
    np.testing.assert_array_equal(instance.run(times, inputs, first=k1 + 1), rest)
    instance.slave.freeFMUstate(restored)
    instance.slave.freeFMUstate(state)
    instance.close()


def test_line_outputs_are_read_only_when_asked(fmu):
    """A master reading the force and moment alone (a floater's) does not pay for the
    lines' outputs: no line result makes its arrays (the touchdown point comes with the
    compiled step); asked after a step, they are that step's (the engine's, 1e-9)."""
    times = np.round(np.arange(0.0, 2.0 + 1e-9, 0.1), 10)
    inputs = poses(times)
    expected = reference("oc4-semi", times, inputs)
    names = CHANNELS.output_names
    few = [fmu.vr[f"{q}_{a}"] for q in ("force", "moment") for a in "xyz"]
    line_names = [n for n in names if n.startswith("line[")]
    lines = [fmu.vr[n] for n in line_names]
    at = [names.index(n) for n in line_names]
    instance = FmuInstance(fmu, "few", inputs=inputs[0], channels=CHANNELS)
    import importlib
    lazy = importlib.import_module(fmu.package().__name__ + ".system.compiled")  # bundled
    views, computed = lazy._line_views, []
    lazy._line_views = lambda *a: computed.append(1) or views(*a)
    try:
        for k in range(1, len(times)):
            instance.set_inputs(inputs[k - 1])
            instance.slave.doStep(times[k - 1], times[k] - times[k - 1])
            np.testing.assert_allclose(instance.slave.getReal(few), expected[k, :6],
                                       rtol=1e-9, atol=1e-9 * np.max(np.abs(expected)))
            if k == 15:
                assert computed == []
                np.testing.assert_allclose(instance.slave.getReal(lines), expected[k, at],
                                           rtol=1e-9, atol=1e-9 * np.max(np.abs(expected)))
                assert len(computed) == 3                 # one result's arrays per line
    finally:
        lazy._line_views = views
    assert len(computed) == 3
    instance.close()


def test_two_instances_with_different_configs(fmu):
    """oc4-semi and xiong2016-3line (both three lines) in one process, stepped in turns,
    each equal to its own reference."""
    times = np.round(np.arange(0.0, 1.0 + 1e-9, 0.1), 10)
    inputs = poses(times) * 0.5
    a = FmuInstance(fmu, "a", inputs=inputs[0], channels=CHANNELS)
    b = FmuInstance(fmu, "b", inputs=inputs[0], channels=CHANNELS, config="xiong2016-3line")
    rows_a, rows_b = [], []
    for k in range(1, len(times)):
        h = times[k] - times[k - 1]
        rows_a.append(a.step(times[k - 1], h, inputs[k - 1]))
        rows_b.append(b.step(times[k - 1], h, inputs[k - 1]))
    a.close()
    b.close()
    for rows, config in ((rows_a, "oc4-semi"), (rows_b, "xiong2016-3line")):
        expected = reference(config, times, inputs)[1:]
        np.testing.assert_allclose(rows, expected, rtol=1e-9,
                                   atol=1e-9 * np.max(np.abs(expected)))


def test_out_of_reach_pose_is_discarded_and_the_instance_goes_on(fmu):
    instance = FmuInstance(fmu, "far", channels=CHANNELS)
    before = instance.outputs()
    with pytest.raises(FMICallException):
        instance.step(0.0, 0.1, [400.0, 0, 0, 0, 0, 0])
    assert "lines[1]" in instance.text()
    np.testing.assert_array_equal(instance.outputs(), before)
    instance.close()


def test_other_line_count_fails_initialisation(fmu, tmp_path):
    """A config with 1 line in a 3-line FMU: the initialisation fails with the reason."""
    one = tmp_path / "one.toml"
    one.write_text("\n".join([
        "[[lines]]", "fairlead = [-40.868, 0.0, -14.0]", "anchor = [-837.6, 0.0, -200.0]",
        "[lines.environment]", "water_depth = 200.0", "[[lines.sections]]",
        "length = 835.35", "diameter = 0.0766", "axial_stiffness = 7.536e8",
        "dry_mass = 113.35", ""]))
    instance = FmuInstance(fmu, "one", channels=CHANNELS, config=str(one))
    assert "built for 3" in instance.text()
    assert np.all(np.isnan(instance.outputs()))
    instance.close()


def test_osp_model_description(fmu):
    """The OSP-IS quasi-ports reference existing variables with their units."""
    path = fmu.path.parent / "MooringSystem_OspModelDescription.xml"
    root = ET.parse(path).getroot()
    assert root.tag == f"{{{OSP_NAMESPACE}}}OspModelDescription"
    variables = {v.name: v for v in fmu.md.modelVariables}
    refs = root.iter(f"{{{OSP_NAMESPACE}}}Variable")
    names = []
    for ref in refs:
        names.append(ref.get("ref"))
        assert variables[ref.get("ref")].unit == ref.get("unit")
    assert {"force_x", "moment_z", "x", "yaw"} <= set(names)
    ports = [child.tag.split("}")[1] for child in root.find(f"{{{OSP_NAMESPACE}}}VariableGroups")]
    assert {"LinearMechanicalQuasiPort", "AngularMechanicalQuasiPort"} <= set(ports)


def _surge_inputs(times) -> np.ndarray:
    """The paper's 6 m / 10 s surge (one-period ramp) as pose inputs at ``times``."""
    from moorline.system.motions import harmonic

    path = harmonic("x", 6.0, 10.0)
    return np.array([path(float(t))[0] for t in times])


def test_xiong_3line_surge_through_fmpy_and_libcosim(fmu):
    """xiong2016-3line (embedded anchor chains) under 6 m / 10 s surge for 12 s through the
    FMU, by fmpy and by libcosim (an override manipulator sets the pose before each step):
    both equal the engine without the FMU (1e-9), past the first snap loads."""
    times = np.round(np.arange(0.0, 12.0 + 1e-9, 0.1), 10)
    inputs = _surge_inputs(times)
    expected = reference("xiong2016-3line", times, inputs)[1:]
    scale = np.max(np.abs(expected))
    instance = FmuInstance(fmu, "xiong", inputs=inputs[0], channels=CHANNELS,
                           config="xiong2016-3line")
    np.testing.assert_allclose(instance.run(times, inputs), expected, rtol=1e-9,
                               atol=1e-9 * scale)
    instance.close()

    require("libcosimpy")
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_step_size(int(round(0.1 * 1e9)))
    slave = execution.add_local_slave(CosimLocalSlave(fmu_path=str(fmu.path),
                                                      instance_name="mooring"))
    vr = {v.name.decode(): v.reference for v in execution.slave_variables(slave)}
    assert execution.string_initial_value(slave, vr["config"], "xiong2016-3line")
    manipulator = CosimManipulator.create_override()
    execution.add_manipulator(manipulator)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    outputs = [vr[name] for name in CHANNELS.output_names]
    rows = []
    for pose in inputs[:-1]:
        manipulator.slave_real_values(slave, [vr[n] for n in CHANNELS.position_names],
                                      [float(v) for v in pose])
        assert execution.step(), execution.status()
        rows.append(observer.last_real_values(slave, outputs))
    np.testing.assert_allclose(rows, expected, rtol=1e-9, atol=1e-9 * scale)
    peak = max(row[CHANNELS.output_names.index("line[1].fairlead_tension")] for row in rows)
    assert peak > 3.0e6                                    # the inward strokes snap
