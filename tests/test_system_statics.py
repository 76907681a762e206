"""Statics of the mooring system: the 6x6 stiffness against finite differences, its
symmetry, the loads against independently solved single lines, invariance under a rotation
of the whole system, and the configuration readers."""
from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from moorline import ConfigError, solve_static
from moorline.io.config import load_config
from moorline.system import (MooringSystem, SystemStatics, load_system, rotation,
                             system_from_dict)
from moorline.system.kinematics import body_point_motion, rotation_derivatives

pytestmark = pytest.mark.unit

#: Static tolerance of the tests that difference or sum solutions: residuals below 1e-11 of
#: the tension (1e-10 with soil, whose chain is stiffer: 1e-11 is below its rounding floor),
#: so that the solver's own tolerance does not enter the comparisons below.
TIGHT = {"oc4-semi": 1e-11, "xiong2016-3line": 1e-10}
#: Poses [m, rad] off every symmetry: a mean offset with all three rotations.
TILTED = np.array([6.0, -3.0, 0.8, 0.03, -0.05, 0.2])


def _scaled(system: MooringSystem, k: np.ndarray) -> np.ndarray:
    """K with rotations measured as arc length at the largest fairlead arm, so that the
    translational and rotational entries compare on one scale."""
    arm = float(np.max(np.linalg.norm(system.fairleads, axis=1)))
    s = np.diag([1.0, 1.0, 1.0, 1 / arm, 1 / arm, 1 / arm])
    return s @ k @ s


def _finite_difference(statics: SystemStatics, pose: np.ndarray, step: float) -> np.ndarray:
    arm = float(np.max(np.linalg.norm(statics.system.fairleads, axis=1)))
    h = np.array([step] * 3 + [step / arm] * 3)
    out = np.zeros((6, 6))
    for k in range(6):
        e = np.zeros(6)
        e[k] = h[k]
        out[:, k] = -(statics.solve(pose + e).load - statics.solve(pose - e).load) / (2 * h[k])
    return out


@pytest.mark.parametrize("name, pose, order", [
    ("oc4-semi", np.zeros(6), "zyx"), ("oc4-semi", TILTED, "zyx"),
    ("oc4-semi", TILTED, "xyz"), ("xiong2016-3line", TILTED, "zyx")])
def test_stiffness_matches_finite_differences(name, pose, order):
    """Analytic 6x6 vs central differences of the solved loads, <= 1e-5 of the largest
    (scaled) entry. Steps of 1 mm (and 1 mm of arc in rotation): the truncation error is
    (h / 10 m)^2 ~ 1e-8, the solution noise 1e-11 T / h ~ 1e-8 of K; measured 2e-6 (OC4,
    the penalty seabed's kinks near the touchdown) and 6e-8 (soil)."""
    system = load_system(name)
    if order != system.euler_order:
        system = MooringSystem(lines=system.lines, fairleads=system.fairleads,
                               euler_order=order, name=system.name)
    statics = SystemStatics(system, tolerance=TIGHT[name])
    analytic = _scaled(system, statics.stiffness(pose))
    numeric = _scaled(system, _finite_difference(statics, pose, 1e-3))
    assert np.max(np.abs(numeric - analytic)) <= 1e-5 * np.max(np.abs(analytic))


def test_stiffness_is_symmetric_where_it_must_be():
    """A catenary on a frictionless seabed is conservative: each line's fairlead stiffness
    is symmetric, and so is the translational block at any pose and the whole 6x6 at the
    rest pose of the symmetric spread (the moment-arm term sum [f]x[a]x is symmetric there).
    Off rest, the moment-arm term of the rotational block is not (a tilted mooring's load
    turns with the vessel): asserted too, so the symmetry is not an accident of the test.
    Tolerance 1e-12 of the largest entry: rounding of the banded solves."""
    system = load_system("oc4-semi")
    statics = SystemStatics(system, tolerance=1e-11)
    results = statics.line_results()
    for k3 in statics.line_stiffnesses(results):
        assert np.max(np.abs(k3 - k3.T)) <= 1e-12 * np.max(np.abs(k3))
    rest = _scaled(system, statics.stiffness())
    assert np.max(np.abs(rest - rest.T)) <= 1e-12 * np.max(np.abs(rest))
    assert np.all(np.diag(rest) > 0)
    tilted = _scaled(system, statics.stiffness(TILTED))
    assert np.max(np.abs(tilted[:3, :3] - tilted[:3, :3].T)) <= 1e-12 * np.max(np.abs(tilted))
    assert np.max(np.abs(tilted[3:, 3:] - tilted[3:, 3:].T)) > 1e-6 * np.max(np.abs(tilted))


def _single_line_sum(system: MooringSystem, pose: np.ndarray, tolerance: float):
    """Force and moment from each line solved alone (cold start) with its fairlead placed
    by scipy's rotation (intrinsic Z-Y-X = Rz Ry Rx), not by moorline's kinematics."""
    angles = pose[5:2:-1]
    rot = Rotation.from_euler("ZYX" if system.euler_order == "zyx" else "XYZ",
                              angles if system.euler_order == "zyx" else pose[3:]).as_matrix()
    force, moment = np.zeros(3), np.zeros(3)
    for line, body in zip(system.lines, system.fairleads):
        arm = rot @ body
        f = solve_static(line, pose[:3] + arm, tolerance=tolerance).fairlead_force
        force += f
        moment += np.cross(arm, f)
    return force, moment


@pytest.mark.parametrize("name", ["oc4-semi", "xiong2016-3line"])
def test_tilted_pose_equals_sum_of_single_lines(name):
    """At a tilted pose the system's force and moment equal those of the lines solved one
    by one, <= 1e-9 of the summed tensions: both solves are converged far below that
    (TIGHT), the system's lines warm-started along a path of poses, the single ones cold."""
    system = load_system(name)
    statics = SystemStatics(system, tolerance=TIGHT[name])
    statics.solve(0.5 * TILTED)                       # the warm start comes from elsewhere
    result = statics.solve(TILTED)
    force, moment = _single_line_sum(system, TILTED, TIGHT[name])
    scale = sum(line.fairlead_tension for line in result.lines)
    arm = float(np.max(np.linalg.norm(system.fairleads, axis=1)))
    assert np.max(np.abs(result.force - force)) <= 1e-9 * scale
    assert np.max(np.abs(result.moment - moment)) <= 1e-9 * scale * arm


@pytest.mark.parametrize("angle", [0.7, -2.1])
def test_invariant_under_rotation_about_z(angle):
    """Turning the whole system (padeyes, fairleads, pose) about z turns its force and
    moment by the same rotation, <= 1e-9 of the summed tensions (solves to TIGHT)."""
    system = load_system("oc4-semi")
    turned = system.rotated(angle)
    turn = rotation([0.0, 0.0, angle])
    pose = TILTED.copy()
    moved = pose.copy()
    moved[:3] = turn @ pose[:3]
    moved[5] += angle
    base = SystemStatics(system, tolerance=1e-11).solve(pose)
    other = SystemStatics(turned, tolerance=1e-11).solve(moved)
    scale = sum(line.fairlead_tension for line in base.lines)
    assert np.max(np.abs(other.force - turn @ base.force)) <= 1e-9 * scale
    assert np.max(np.abs(other.moment - turn @ base.moment)) <= 1e-9 * scale * 40.868
    for a, b in zip(base.lines, other.lines):
        assert b.fairlead_tension == pytest.approx(a.fairlead_tension, rel=1e-9)


def test_xiong_3line_is_the_sum_of_case_a_solutions():
    """Each line of xiong2016-3line is the paper's Case A line (padeye 10 m in clay) turned
    to its heading and mirrored (its fairlead is inboard of its padeye): the system's force
    equals the sum of the bundled Case A solution turned to each heading, <= 1e-8 of the
    summed tensions (both converged to 1e-10 of the tension; rotated coordinates change
    the rounding only). Its per-line outputs are Case A's."""
    system = load_system("xiong2016-3line")
    result = SystemStatics(system, tolerance=1e-10).solve()
    case_a = solve_static(load_config("xiong2016-A"), tolerance=1e-10)
    total = np.zeros(3)
    for k, line in enumerate(result.lines):
        heading = 2 * math.pi * k / 3
        turn = rotation([0.0, 0.0, heading + math.pi])     # Case A's +x is toward the vessel
        expected = turn @ case_a.fairlead_force
        total += expected
        assert np.max(np.abs(line.fairlead_force - expected)) <= 1e-8 * case_a.fairlead_tension
        assert line.anchor_tension == pytest.approx(case_a.anchor_tension, rel=1e-8)
        assert line.embedded_length == pytest.approx(case_a.embedded_length, rel=1e-8)
        assert line.embedded_length > 5.0                  # the anchor chain is embedded
        assert line.uplift_angle > 0.5                     # and pulls the padeye up steeply
    assert np.max(np.abs(result.force - total)) <= 1e-8 * 3 * case_a.fairlead_tension
    assert np.linalg.norm(result.force[:2]) <= 1e-8 * case_a.fairlead_tension


def test_line_outputs_of_oc4():
    """Per-line outputs at rest: the three lines equal; the chain lies on the seabed from
    its padeye to the touchdown point (length on the seabed = padeye-to-TDP arc), nothing
    embedded without soil, the anchor pulled along the seabed: its reaction is the
    horizontal tension plus the half segment's weight lumped on the padeye node (the angle
    is -atan(w L / 2 / H), about -1.4 deg, to 2e-4 rad: the next node sinks w / (kBot D) =
    4.6 mm into the penalty seabed, tilting the first 41.8 m segment by 1.1e-4 rad)."""
    result = SystemStatics(load_system("oc4-semi")).solve()
    for line in result.lines:
        assert line.fairlead_tension == pytest.approx(result.lines[0].fairlead_tension, 1e-9)
        assert line.embedded_length == 0.0
        anchor = line.result.positions[0]
        horizontal = np.linalg.norm(line.tdp[:2] - anchor[:2])
        assert line.length_on_seabed == pytest.approx(horizontal, rel=1e-3)
        weight = (113.35 - 1025.0 * math.pi * 0.0766**2 / 4) * 9.80665 * 41.7675 / 2
        horizontal_force = float(np.linalg.norm(line.anchor_force[:2]))
        assert line.uplift_angle == pytest.approx(-math.atan(weight / horizontal_force),
                                                  abs=2e-4)
        assert line.tdp[2] == pytest.approx(-200.0)


def test_utilisation_warns_over_breaking_load(tmp_path):
    """utilisation = largest section tension / breaking_load, a warning above 1."""
    text = (_OC4_LISTED + "breaking_load = 5.0e5\n")
    path = tmp_path / "weak.toml"
    path.write_text(text)
    with pytest.warns(UserWarning, match="above its breaking load"):
        result = SystemStatics(load_system(path)).solve()
    line = result.lines[0]
    assert line.utilisation[0] == pytest.approx(line.section_tension[0] / 5.0e5)
    assert line.utilisation[0] > 1.0


_OC4_LISTED = """
name = "one"
[[lines]]
fairlead = [-40.868, 0.0, -14.0]
anchor = [-837.6, 0.0, -200.0]
[lines.environment]
water_depth = 200.0
[[lines.sections]]
length = 835.35
diameter = 0.0766
axial_stiffness = 7.536e8
dry_mass = 113.35
segment_length = 41.7675
"""


def test_listed_pattern_and_moordyn_deck_give_the_same_system():
    """The bundled OC4 as a pattern (TOML) and as a MoorDyn deck (coupled body, Body1
    points): same loads at a tilted pose, to the deck's rounding of the anchor coordinates
    (4 decimals: 1e-6 of the tension) and its Euler order (xyz, turned into zyx here)."""
    pattern = load_system("oc4-semi")
    deck = load_system("oc4-semi-moordyn")
    assert deck.euler_order == "xyz" and pattern.euler_order == "zyx"
    deck_zyx = MooringSystem(lines=deck.lines, fairleads=deck.fairleads, euler_order="zyx")
    a = SystemStatics(pattern).solve(TILTED)
    b = SystemStatics(deck_zyx).solve(TILTED)
    scale = sum(line.fairlead_tension for line in a.lines)
    assert np.max(np.abs(a.force - b.force)) <= 1e-5 * scale
    assert np.max(np.abs(a.moment - b.moment)) <= 1e-5 * scale * 40.868


def test_body_axes_and_pickling():
    result = SystemStatics(load_system("oc4-semi")).solve(TILTED)
    force, moment = result.body_axes()
    rot = rotation(TILTED[3:])
    np.testing.assert_allclose(rot @ force, result.force, atol=1e-6)
    np.testing.assert_allclose(rot @ moment, result.moment, atol=1e-4)
    again = pickle.loads(pickle.dumps(result))
    np.testing.assert_array_equal(again.force, result.force)
    system = pickle.loads(pickle.dumps(load_system("xiong2016-3line")))
    assert system.n_lines == 3
    data = result.to_dict(body_axes=True)
    assert set(data) >= {"force", "moment", "lines", "body_force", "body_moment"}
    assert set(data["lines"][0]) >= {"fairlead_tension", "anchor_tension", "uplift_angle", "tdp"}


@pytest.mark.parametrize("order", ["zyx", "xyz"])
def test_rotation_derivatives_and_point_motion(order):
    """dR/dtheta and d2R/dtheta2 against central differences of R (1e-7: h = 1e-4 rad,
    error h^2 ~ 1e-8); the body-point velocity and acceleration against differences of
    the positions along a smooth pose path."""
    angles = np.array([0.3, -0.2, 1.1])
    rot, d1, d2 = rotation_derivatives(angles, order)
    h = 1e-4
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        r_p, d1_p, _ = rotation_derivatives(angles + e, order)
        r_m, d1_m, _ = rotation_derivatives(angles - e, order)
        np.testing.assert_allclose((r_p - r_m) / (2 * h), d1[k], atol=1e-7)
        np.testing.assert_allclose((d1_p - d1_m) / (2 * h), d2[k], atol=1e-7)
    np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-14)
    points = np.array([[20.0, 35.0, -14.0], [-40.0, 0.0, 5.0]])
    amp = np.array([3.0, -2.0, 1.0, 0.05, 0.08, -0.3])

    def motion(t):
        return amp * np.sin(t), amp * np.cos(t), -amp * np.sin(t)
    t, dt = 0.7, 1e-4
    pos, vel, acc = body_point_motion(*motion(t), points, order)
    p_plus = body_point_motion(*motion(t + dt), points, order)[0]
    p_minus = body_point_motion(*motion(t - dt), points, order)[0]
    np.testing.assert_allclose((p_plus - p_minus) / (2 * dt), vel, atol=1e-6)
    np.testing.assert_allclose((p_plus - 2 * pos + p_minus) / dt**2, acc, atol=1e-4)


def test_offset_balances_the_external_load():
    """The offset under a steady surge thrust: the mooring's restoring force balances it
    on the free DOFs (x, y, yaw) to the solver tolerance, and the offset grows with it."""
    statics = SystemStatics(load_system("oc4-semi"))
    small = statics.offset([4.0e5, 0.0, 0.0])
    large = statics.offset([1.5e6, 0.0, 0.0])
    for state, thrust in ((small, 4.0e5), (large, 1.5e6)):
        assert state.force[0] == pytest.approx(-thrust, rel=1e-5)
        assert abs(state.force[1]) < 1e-5 * thrust
        assert abs(state.pose[1]) < 1e-6 and abs(state.pose[5]) < 1e-8
    assert 0.0 < small.pose[0] < large.pose[0]
    curve = statics.offset_curve([small.pose[0]])
    assert curve[0].force[0] == pytest.approx(small.force[0], rel=1e-5)


def test_offset_with_hydrostatics_solves_all_six():
    """With a hull restoring matrix the six DOFs are solved: heave balances the mooring's
    vertical pull against C33 (the OC4 waterplane, 3.836e6 N/m)."""
    hull = np.diag([0.0, 0.0, 3.836e6, 1.0e9, 1.0e9, 0.0])
    statics = SystemStatics(load_system("oc4-semi"))
    rest = statics.solve()
    state = statics.offset(-rest.force, -rest.moment, dofs=("x", "y", "z", "roll", "pitch",
                                                            "yaw"), hydrostatic=hull)
    np.testing.assert_allclose(state.pose, 0.0, atol=1e-6)
    pushed = statics.offset([3.0e5, 0.0, 0.0], dofs=("x", "y", "z", "roll", "pitch", "yaw"),
                            hydrostatic=hull)
    residual = pushed.load + np.array([3.0e5, 0, 0, 0, 0, 0]) - hull @ pushed.pose
    assert np.max(np.abs(residual[:3])) < 1e-5 * 4e6


@pytest.mark.parametrize("data, field", [
    ({"pattern": {"n": 0, "fairlead_radius": 1.0, "fairlead_z": 0.0, "anchor_radius": 9.0},
      "line": {"case": "xiong2016-A"}}, "pattern.n"),
    ({"lines": []}, "lines"),
    ({"euler_order": "zxz", "lines": []}, "euler_order"),
    ({"pattern": {"n": 3, "fairlead_radius": 40.0, "fairlead_z": 0.0,
                  "anchor_radius": 900.0, "anchor_z": -310.0},
      "line": {"case": "xiong2016-A"}}, "line: lines[0].fairlead"),
])
def test_bad_configuration_names_the_field(data, field):
    with pytest.raises(ConfigError) as info:
        system_from_dict(data)
    assert info.value.field.startswith(field.split(":")[0])


def test_out_of_reach_pose_is_a_config_error():
    statics = SystemStatics(load_system("oc4-semi"))
    with pytest.raises(ConfigError, match="pose"):
        statics.solve([200.0, 0, 0, 0, 0, 0])
