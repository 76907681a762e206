"""The vessel load of solved lines (moorline.system.results.system_result): built without
the dataclasses' field-by-field init and with its sums gathered in one array, it is the
same value as the plain construction (every field, bit for bit), immutable and picklable."""
from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest

from moorline.system import load_system
from moorline.system.kinematics import body_point_motion, body_point_motion_of
from moorline.system.motions import harmonic
from moorline.system.results import LineReport, SystemResult, system_result
from moorline.system.simulator import SystemSimulator

pytestmark = pytest.mark.unit


def _plain(system, meshes, pose, results, time):
    """The SystemResult of the formulas F = sum f_i, M = sum a_i x f_i built the plain way
    (dataclass constructors, np.cross, one line at a time)."""
    pose = np.array(pose, dtype=float)
    force, moment = np.zeros(3), np.zeros(3)
    for r in results:
        force = force + r.fairlead_force
        moment = moment + np.cross(r.positions[-1] - pose[:3], r.fairlead_force)
    lines = tuple(LineReport(name, r, line, mesh) for name, line, mesh, r
                  in zip(system.line_names, system.lines, meshes, results))
    return SystemResult(pose, force, moment, lines, system.euler_order, float(time))


@pytest.mark.parametrize("case", ["oc4-semi", "xiong2016-3line"])
def test_system_result_is_the_plain_construction(case):
    sim = SystemSimulator(load_system(case))
    sim.initialise()
    path = harmonic("x", 3.0, 10.0)
    for k in range(1, 4):
        ours = sim.advance_path(0.1 * k, path)
    results = [line.result for line in ours.lines]
    plain = _plain(sim.system, sim.meshes, ours.pose, results, ours.time)
    # the sums in another order: equal to rounding (the force sum is the same additions)
    assert np.array_equal(ours.force, plain.force)
    np.testing.assert_allclose(ours.moment, plain.moment, rtol=1e-12,
                               atol=1e-12 * np.abs(plain.moment).max())
    assert ours.pose is not sim._pose and np.array_equal(ours.pose, sim._pose)
    for a, b in zip(ours.lines, plain.lines):
        assert type(a) is LineReport and vars(a).keys() == vars(b).keys()
        assert a.name == b.name and a.result is b.result
        assert (a.fairlead_tension, a.uplift_angle, a.length_on_seabed, a.section_tension,
                a.utilisation) == (b.fairlead_tension, b.uplift_angle, b.length_on_seabed,
                                   b.section_tension, b.utilisation)
    again = system_result(sim.system, sim.meshes, ours.pose, results, time=ours.time)
    for f in dataclasses.fields(SystemResult):
        x, y = getattr(ours, f.name), getattr(again, f.name)
        assert np.array_equal(x, y) if isinstance(x, np.ndarray) else x == y or f.name == "lines"
    with pytest.raises(dataclasses.FrozenInstanceError):
        ours.time = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        ours.lines[0].name = "x"
    back = pickle.loads(pickle.dumps(ours))
    assert np.array_equal(back.moment, ours.moment) and back.lines[1].tdp.tolist() == \
        ours.lines[1].tdp.tolist()
    # the line table cached on the system pickles with it and gives the same result
    system = pickle.loads(pickle.dumps(sim.system))
    other = system_result(system, sim.meshes, ours.pose, results, time=ours.time)
    assert np.array_equal(other.moment, ours.moment) and \
        [line.name for line in other.lines] == list(system.line_names)


def test_body_point_motion_of_fixed_points_is_body_point_motion():
    system = load_system("oc4-semi")
    rng = np.random.default_rng(3)
    for order in ("zyx", "xyz"):
        motion = body_point_motion_of(system.fairleads, order)
        for _ in range(5):
            pose, rate, acc = rng.normal(size=(3, 6))
            for a, b in zip(motion(pose, rate, acc.tolist()),
                            body_point_motion(pose, rate, acc, system.fairleads, order)):
                assert np.array_equal(a, b)
