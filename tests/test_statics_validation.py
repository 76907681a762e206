"""Static validation against the paper's Tables 1, 3 and 4 and analytic catenaries."""
import numpy as np
import pytest
from scipy.optimize import fsolve

from moorline import (ConvergenceError, Environment, LineModel, Section, solve_static,
                      stiffness_curve)

from validation.inverse_catenary import embedded_profile, pulled_embedded_chain  # noqa: F401
from validation.xiong2016 import TABLE4  # fairlead Fx, Fz, total; TDP Fx, Fz, total [kN]

KN = 1e3


# ----------------------------------------------------------------------------- Table 1
@pytest.mark.parametrize("t_star,theta_deg", [(2, 1), (2, 10), (2, 30), (20, 1), (20, 10),
                                               (20, 30)])
def test_table1_embedded_profile(t_star, theta_deg):
    """x* within 0.01 of the inverse catenary over the embedded depth.

    The model (the embedded chain pulled through the mudline by a soft spring,
    :func:`pulled_embedded_chain`) and the analytic profile (re-derived from Neubecker &
    Randolph's assumptions) are in validation/inverse_catenary.py, shared with the report
    (validation/paper.py). The model's own T* and theta0 are checked (1%, 0.1 deg), then its
    profile, x* measured from its own mudline crossing (the TDP), against the analytic
    x*(z*).

    Elements: 20, as the paper, for theta0 = 10 and 30 deg (deviation <= 0.002). At
    theta0 = 1 deg the profile runs about 6 H nearly flat under the mudline and a small
    horizontal error per element accumulates: 20 elements give 0.020-0.023, converging with
    the mesh (40: 0.003-0.006, 80: 0.002-0.005); those two cases use 40 elements.
    """
    profile = embedded_profile(t_star, theta_deg, 40 if theta_deg == 1 else 20)
    assert profile.t_star == pytest.approx(t_star, rel=0.01)
    assert profile.theta_deg == pytest.approx(theta_deg, abs=0.1)
    assert profile.deviation <= 0.01


# ----------------------------------------------------------------------------- Table 3
@pytest.mark.parametrize("x,fx,fz,total", [(190, 252.1, 661.8, 708.2),
                                           (200, 885.2, 1602.3, 1830.6),
                                           (210, 4831.5, 7354.7, 8799.7)])
def test_table3_fairlead_tension(case, x, fx, fz, total):
    """Fairlead Fx, Fz and tension within 1.5% of the paper's "present" column.

    Case D geometry (anchor on the seabed, fairlead 310 m above). The x = 200 m row is ~1%
    above what Case D of Table 4 and MoorPy give for the same geometry (docs/reference.md,
    "Validation targets"); we land near those, so that row uses the full 1.5%.
    """
    res = solve_static(case("D"), [x, 0.0, 0.0])
    f = res.fairlead_force / KN
    assert abs(f[0]) == pytest.approx(fx, rel=0.015)
    assert abs(f[2]) == pytest.approx(fz, rel=0.015)
    assert res.fairlead_tension / KN == pytest.approx(total, rel=0.015)


# ----------------------------------------------------------------------------- Table 4


@pytest.mark.parametrize("letter", "ABCD")
def test_table4_fairlead_and_tdp(case, letter):
    """Fairlead and TDP Fx, Fz, totals within 0.5%.

    One exception, stated: Case B's TDP Fz (41.4 kN) is the fairlead Fz less the line's
    whole wet weight (556.5 kN), a difference of two numbers 14 times larger; 0.5% of it
    (0.2 kN) is 0.04% of the weight, below what the paper's rounding and g carry (with
    g = 9.81 instead of 9.80665 the weight alone moves by 0.2 kN). It is held to 0.5% of
    the TDP tension instead (1.2 kN).
    """
    res = solve_static(case(letter))
    want = TABLE4[letter]
    got = (abs(res.fairlead_force[0]), abs(res.fairlead_force[2]), res.fairlead_tension,
           abs(res.tdp_force[0]), abs(res.tdp_force[2]), res.tdp_tension)
    for k, (g, w) in enumerate(zip(got, want)):
        if letter == "B" and k == 4:
            assert abs(g / KN - w) <= 0.005 * want[5]
        else:
            assert g / KN == pytest.approx(w, rel=0.005), f"column {k}"


@pytest.mark.unit          # self-consistency, no outside reference
def test_stiffness_curve_monotonic_and_consistent(case):
    model = case("A")
    xs = np.linspace(180.0, 212.0, 17)
    curve = stiffness_curve(model, xs)
    tension = np.array([r.fairlead_tension for r in curve])
    anchor = np.array([r.anchor_tension for r in curve])
    assert np.all(np.diff(tension) > 0) and np.all(np.diff(anchor) > 0)
    plain = solve_static(model)
    at_200 = curve[int(np.argmin(np.abs(xs - 200.0)))]
    assert at_200.fairlead_tension == pytest.approx(plain.fairlead_tension, rel=1e-9)


def external_loads(model, mesh, positions):
    """The loads on the line's nodes other than its tensions, from the paper's laws written
    out here (not the force modules): wet weight (Eq. 4), soil friction and bearing (Eq. 8-12,
    18-19) and the seabed contact, each lumped half on the end nodes of its segment (Fig. 4).

    The soil's shear strength is integrated over each segment's embedded part by a
    400-point midpoint rule along its chord (the model uses the closed form); friction is
    mobilised as ``C tanh(T / C)`` and the bearing direction regularised near the vertical
    by ``VERTICAL_GUARD``, the two documented departures of moorline.forces.soil from the
    paper's fully mobilised, unit-normal law (both below 1e-12 and 0.5% here).
    """
    from moorline.forces.soil import VERTICAL_GUARD

    env = model.environment
    weights = np.concatenate([[sec.wet_mass * env.gravity] * n for sec, n in
                              zip(model.sections, np.bincount(mesh.section))])
    seg = np.zeros((mesh.n_segments, 3))
    seg[:, 2] = -weights * mesh.length
    delta = np.diff(positions, axis=0)
    chord = np.linalg.norm(delta, axis=1)
    tau = delta / chord[:, None]
    node = np.zeros_like(positions)
    if model.soil is not None:
        soil = model.soil
        xi = (np.arange(400) + 0.5) / 400
        depth = env.mudline - (positions[:-1, None, 2] + xi * delta[:, None, 2])
        strength = mesh.length * np.mean(np.where(depth > 0, soil.su0 + soil.su_gradient
                                                  * depth, 0.0), axis=1)
        capacity = soil.e_tangential * mesh.diameter * strength
        tension = mesh.axial_stiffness * np.maximum(chord / mesh.length - 1.0, 0.0)
        friction = np.where(capacity > 0, capacity * np.tanh(tension / np.where(
            capacity > 0, capacity, 1.0)), 0.0)
        up = np.array([0.0, 0.0, 1.0]) - tau[:, 2:3] * tau
        normal = up / np.sqrt(1.0 - tau[:, 2:3] ** 2 + VERTICAL_GUARD**2)
        bearing = soil.e_normal * soil.nc * mesh.diameter * strength
        seg += -friction[:, None] * tau + bearing[:, None] * normal
    else:
        area = np.zeros(mesh.n_nodes)
        area[:-1] += 0.5 * mesh.diameter * mesh.length
        area[1:] += 0.5 * mesh.diameter * mesh.length
        node[:, 2] = model.seabed.stiffness * area * np.maximum(env.mudline - positions[:, 2], 0)
    node[:-1] += 0.5 * seg
    node[1:] += 0.5 * seg
    return node


@pytest.mark.parametrize("letter", "ABCD")
@pytest.mark.parametrize("fairlead", [(165, 0, 0), (180, 0, 0), (215, 0, 0), (200, 20, 0),
                                      (200, -20, 0), (150, 0, 0)])
def test_static_solution_is_in_global_equilibrium(case, letter, fairlead):
    """Slack to taut and out of plane: the line's forces on the padeye and the fairlead
    balance the weight, soil and seabed loads of :func:`external_loads`, in force and in
    moment about the origin (tensions are internal and central: they cancel in both).

    Tolerance 5e-5 of the largest tension (moments: times the line's length): the solver
    leaves up to 1e-6 of it at each of the 35 interior nodes, which add up to 3.5e-5 at most
    (achieved <= 1e-7). A wrong sign or factor in a load the solver applies moves the
    balance by that load's share, percents for Case A's friction and bearing.

    Case A with the fairlead at x = 150 m must fail clearly instead: the line is slack at
    its embedded padeye (the solutions exist down to x = 164.5 m, where the first segment's
    tension has fallen to 0.1 kN), and the paper's static bearing, always at its capacity
    (about 40 kN/m at 10 m depth, eleven times the chain's weight), has nothing to balance
    it on slack chain.
    """
    from moorline.mesh import discretise

    model = case(letter)
    if letter == "A" and fairlead[0] == 150:
        with pytest.raises(ConvergenceError, match="embedded segments are slack"):
            solve_static(model, list(fairlead))
        return
    res = solve_static(model, list(fairlead))
    y = res.positions
    loads = external_loads(model, discretise(model), y)
    scale = res.segment_tension.max()
    ends = res.anchor_force + res.fairlead_force
    assert np.max(np.abs(ends - loads.sum(axis=0))) <= 5e-5 * scale
    moment_ends = np.cross(y[0], res.anchor_force) + np.cross(y[-1], res.fairlead_force)
    moment_loads = np.cross(y, loads).sum(axis=0)
    assert np.max(np.abs(moment_ends - moment_loads)) <= 5e-5 * scale * model.length


# ----------------------------------------------------------------------------- seabed
def elastic_catenary_on_seabed(span, height, length, w, ea):
    """Fairlead tension and lying length of an elastic catenary on a frictionless seabed."""

    def eqs(p):
        h, v = p
        lb = length - v / w
        x = lb * (1 + h / ea) + h / w * np.arcsinh(v / h) + h * (v / w) / ea
        z = h / w * (np.sqrt(1 + (v / h) ** 2) - 1) + v**2 / (2 * ea * w)
        return [x - span, z - height]

    h, v = fsolve(eqs, [w * 50, w * height * 1.5], xtol=1e-13)
    return np.hypot(h, v), (length - v / w) * (1 + h / ea)


@pytest.mark.parametrize("ea", [1e12, 5.0e8])
def test_catenary_on_seabed(ea):
    """A uniform chain partly lying on a rigid seabed (no soil): fairlead tension and lying
    length within 0.5% of the analytic catenary (inextensible limit and elastic)."""
    depth, length, span = 100.0, 300.0, 250.0
    chain = Section(length=length, diameter=0.1, axial_stiffness=ea, wet_mass=200.0,
                    segment_length=1.0)
    model = LineModel([chain], anchor=[0, 0, -depth], fairlead=[span, 0, 0],
                      environment=Environment(water_depth=depth))
    res = solve_static(model)
    w = 200.0 * model.environment.gravity
    tension, lying = elastic_catenary_on_seabed(span, depth, length, w, ea)
    assert res.fairlead_tension == pytest.approx(tension, rel=0.005)
    assert res.tdp_position[0] == pytest.approx(lying, rel=0.005)
