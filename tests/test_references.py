"""Independent references for what the paper's tables do not pin down: soil friction, added
mass and inertia, the touchdown point of a line that crosses the mudline several times.

Each test compares the model with a closed form or an ODE integrated here from the stated
assumptions (not with the model's own output), with its tolerance stated beside what it
achieves.
"""
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, fsolve

from moorline import Environment, LineModel, Section, Soil, solve_static
from moorline.dynamics import LineSimulator, SimulatorState
from moorline.io.config import load_config
from moorline.io.moordyn import read_moordyn
from test_statics_validation import pulled_embedded_chain

KN = 1e3
RHO = 1025.0
G = 9.80665
DATA = Path(__file__).parent / "data"


# ----------------------------------------------------------------------------- friction
def embedded_chain_ode(t0, theta0, depth, *, friction, bearing, weight=0.0, ea=np.inf):
    """Tension and angle along an embedded chain from the mudline down to ``depth``.

    The chain's equilibrium (Neubecker & Randolph 1995; the paper's Eq. 8-12 and 18-19), in
    the unstretched arc length s from the mudline toward the padeye, theta the angle below
    the horizontal, d the depth: friction f(d) per length along the chain toward the padeye,
    bearing q(d) along its upward normal, weight w downward::

        dT/ds = -f - w sin(theta),   T dtheta/ds = q - w cos(theta),
        dd/ds = (1 + T/EA) sin(theta),   dx/ds = -(1 + T/EA) cos(theta).

    ``friction``, ``bearing``: callables of the depth [N/m]. Returns (T, theta, x) at the
    padeye depth, x the horizontal distance from the mudline point (negative: toward the
    padeye), and the embedded unstretched length.
    """
    def rhs(s, y):
        tension, theta, d, _ = y
        stretch = 1.0 + tension / ea
        return [-friction(d) - weight * np.sin(theta),
                (bearing(d) - weight * np.cos(theta)) / tension,
                stretch * np.sin(theta), -stretch * np.cos(theta)]

    at_padeye = lambda s, y: y[2] - depth  # noqa: E731
    at_padeye.terminal = True
    sol = solve_ivp(rhs, [0.0, 50 * depth], [t0, theta0, 0.0, 0.0], events=at_padeye,
                    rtol=1e-11, atol=1e-9, dense_output=True)
    tension, theta, _, x = sol.y_events[0][0]
    return tension, theta, x, sol.t_events[0][0], sol.sol


def angle(force):
    """Angle above the horizontal of a force in the x-z plane, pointing along +x [rad]."""
    return np.arctan2(force[2], force[0])


@pytest.mark.parametrize("t_star,theta_deg", [(2, 10), (2, 30), (20, 10), (20, 30)])
def test_embedded_chain_with_friction_follows_neubecker_randolph(t_star, theta_deg):
    """A weightless chain pulled through clay with friction and bearing (Table 1's set-up
    with E_tau = 8): the padeye tension and angle of Neubecker & Randolph (1995).

    With the paper's soil law, friction ``E_tau D S_u`` and bearing ``E_n N_c D S_u`` per
    length, the chain's equilibrium (see :func:`embedded_chain_ode`) gives
    ``dT/dtheta = -mu T`` with ``mu = E_tau / (E_n N_c)`` for any S_u profile, so
    ``T_a = T_0 exp(-mu (theta_a - theta_0))``; with ``S_u = k d`` and ``dd = sin(theta) ds``,
    ``T_0 exp(-mu (theta - theta_0)) sin(theta) dtheta = k' d dd`` (``k' = E_n N_c D k``)
    integrates to ``int_theta0^theta_a exp(-mu (p - theta_0)) sin p dp = k' H^2 / (2 T_0)``,
    which fixes theta_a. T_0 and theta_0 are the model's own at the mudline (the weightless
    pulling spring is straight, so the fairlead force is the line's force there).

    Tolerances: T_a within 0.1% (achieved <= 2e-4 with 20 elements; friction takes 2-23% of
    T_0 here, so friction x 0.25 misses by 1.5-17%), theta_a within 0.1 deg (achieved 0.05).
    """
    depth, d = 10.0, 0.147
    soil = Soil(su0=0.0, su_gradient=1450.0, nc=7.6, e_tangential=8.0, e_normal=2.5)
    k_line = soil.e_normal * soil.nc * d * soil.su_gradient
    mu = soil.e_tangential / (soil.e_normal * soil.nc)
    t_target, theta_target = t_star * k_line * depth**2, np.radians(theta_deg)
    # the chain's length and a starting shape from the ODE (a weightless line has no
    # catenary for Newton to start from)
    friction = lambda z: soil.e_tangential * d * soil.su_gradient * z  # noqa: E731
    bearing = lambda z: soil.e_normal * soil.nc * d * soil.su_gradient * z  # noqa: E731
    _, _, x_pad, length, path = embedded_chain_ode(t_target, theta_target, depth,
                                                   friction=friction, bearing=bearing)
    n_elements = 20
    model = pulled_embedded_chain(length, n_elements, -x_pad, theta_target, t_target, soil, d)
    fairlead = model.fairlead
    shape = path(np.linspace(length, 0.0, n_elements + 1))
    start = np.column_stack([shape[3] - x_pad, np.zeros(n_elements + 1), -300.0 - shape[2]])
    res = solve_static(model, initial=np.vstack([start, fairlead]))

    t0, theta0 = res.fairlead_tension, angle(-res.fairlead_force)
    assert t0 == pytest.approx(t_target, rel=0.01)      # the set-up did what it meant to
    primitive = lambda p: -np.exp(-mu * (p - theta0)) * (mu * np.sin(p) + np.cos(p)) / (1 + mu**2)  # noqa: E731
    theta_a = brentq(lambda p: primitive(p) - primitive(theta0)
                     - k_line * depth**2 / (2 * t0), theta0, np.pi / 2)
    t_a = t0 * np.exp(-mu * (theta_a - theta0))
    assert res.anchor_tension == pytest.approx(t_a, rel=1e-3)
    assert np.degrees(angle(res.anchor_force)) == pytest.approx(np.degrees(theta_a), abs=0.1)


def test_case_a_anchor_tension_from_the_papers_touchdown_force():
    """Case A's padeye tension and angle: the embedded chain's equilibrium integrated from
    the paper's own TDP force (Table 4: Fx 852.1 kN, Fz 1034.4 kN at the mudline) down to the
    padeye 10 m deeper, with the chain's weight (367 kg/m wet) and stretch and the paper's
    soil (S_u = 1.45 kPa/m x depth, E_tau 8, E_n 2.5, N_c 7.6).

    This ODE gives 1200.4 kN at 60.52 deg and the padeye 7.39 m from the TDP; the model
    gives 1200.1 kN, 60.52 deg, TDP at x = 7.37 m. Tolerances: 0.5% on the tension (Table 4
    itself is held to 0.5%; friction flipped gives +17%, friction x 0.25 +6.5%), 0.3 deg on
    the angle and 0.1 m on the TDP distance (achieved 0.01 deg and 0.02 m).
    """
    model = load_config("xiong2016-A")
    soil, d = model.soil, 0.147
    su = lambda z: soil.su0 + soil.su_gradient * max(z, 0.0)  # noqa: E731
    t_a, theta_a, x_pad, _, _ = embedded_chain_ode(
        np.hypot(852.1e3, 1034.4e3), np.arctan2(1034.4, 852.1), 10.0,
        friction=lambda z: soil.e_tangential * d * su(z),
        bearing=lambda z: soil.e_normal * soil.nc * d * su(z),
        weight=367.0 * G, ea=1.22e9)
    res = solve_static(model)
    assert res.anchor_tension == pytest.approx(t_a, rel=5e-3)
    assert np.degrees(angle(res.anchor_force)) == pytest.approx(np.degrees(theta_a), abs=0.3)
    assert res.tdp_position[0] == pytest.approx(-x_pad, abs=0.1)       # the padeye at x = 0


# ----------------------------------------------------------------------------- added mass
@pytest.mark.parametrize("mode,can", [(1, 1.0), (2, 2.0)])
def test_taut_string_vibrates_at_its_added_mass_frequency(mode, can):
    """A taut, neutrally buoyant string in still water (100 m, D 0.1 m, strain 1e-3 under
    EA 1e8 N, no drag), released from its mode shape: its transverse frequency is
    ``f_n = n / (2 l) sqrt(T / (m + C_An rho pi D^2/4))``, T = EA strain, m and the added
    mass per stretched length l (the dry mass rho pi D^2/4 of a line with no wet weight).
    The added mass doubles (C_An 1) or triples (C_An 2) the mass: without it f rises 41-73%.

    Newmark (the paper's scheme, no numerical damping) at dt = 0.02 s over 4 periods, 50
    segments, 1 cm amplitude (the stretch it adds raises T by (n pi a / l)^2 / (4 strain)
    <= 1e-4). The two known discretisation errors are applied to f_n in closed form: the
    lumped string's ``sin(n pi / 2N) / (n pi / 2N)`` (-1.6e-4, -6.6e-4) and Newmark's
    ``2 atan(omega dt / 2) / (omega dt)`` (-2.0e-4, -5.4e-4). Tolerance 3e-4: achieved
    4e-5 and 5e-5 (without the two corrections the model is 4.2e-4 and 1.16e-3 below f_n).
    """
    n_seg, diameter, ea, rest, strain, amplitude = 50, 0.1, 1e8, 100.0, 1e-3, 0.01
    section = Section(length=rest, diameter=diameter, axial_stiffness=ea, wet_mass=0.0,
                      cdn=0.0, cdt=0.0, can=can, segment_length=rest / n_seg * (1 + 1e-9))
    chord = rest * (1 + strain)
    model = LineModel([section], anchor=[0, 0, -50.0], fairlead=[chord, 0, -50.0],
                      environment=Environment(water_depth=100.0, water_density=RHO))
    area = np.pi * diameter**2 / 4
    mass = (1.0 + can) * RHO * area * rest / chord
    dt = 0.02
    exact = mode / (2 * chord) * np.sqrt(ea * strain / mass)
    half_wave = mode * np.pi / (2 * n_seg)
    lumped = exact * np.sin(half_wave) / half_wave
    omega_dt = 2 * np.pi * lumped * dt
    expected = lumped * 2 * np.arctan(omega_dt / 2) / omega_dt
    sim = LineSimulator(model, dt_max=dt, scheme="newmark")
    x = np.linspace(0.0, chord, n_seg + 1)
    shape = np.column_stack([x, 0 * x, -50.0 + amplitude * np.sin(mode * np.pi * x / chord)])
    still = np.zeros_like(shape)
    sim.set_state(SimulatorState(0.0, shape, still, still.copy(), np.zeros((n_seg, 3))))
    probe = n_seg // (2 * mode)                      # an antinode
    steps = int(np.ceil(4 / expected / dt))
    lift = np.empty(steps + 1)
    lift[0] = amplitude
    for k in range(1, steps + 1):
        lift[k] = sim.advance(k * dt, [chord, 0.0, -50.0]).positions[probe, 2] + 50.0
    t = dt * np.arange(steps + 1)
    k = np.flatnonzero(np.sign(lift[:-1]) * np.sign(lift[1:]) < 0)
    crossings = t[k] - lift[k] * dt / (lift[k + 1] - lift[k])
    measured = (len(crossings) - 1) / (2 * (crossings[-1] - crossings[0]))
    assert len(crossings) >= 7
    assert measured == pytest.approx(expected, rel=3e-4)


def test_added_mass_matrix_of_a_node():
    """Eq. 7 by hand on two segments of different orientation, diameter and coefficients:
    each carries ``rho pi D^2/4 L [C_An (I - tau tau^T) + C_At tau tau^T]``, half on each
    end node; the middle node sums its two halves; a half-embedded segment carries half."""
    from moorline.forces import SegmentGeometry
    from moorline.forces.morison import added_mass
    from moorline.mesh import discretise

    sections = [Section(length=4.0, diameter=0.2, axial_stiffness=1e9, wet_mass=10.0,
                        can=1.0, cat=0.0, segment_length=4.0),
                Section(length=3.0, diameter=0.1, axial_stiffness=1e9, wet_mass=10.0,
                        can=2.0, cat=0.5, segment_length=3.0)]
    y = np.array([[0.0, 0.0, -50.0], [4.0, 0.0, -50.0], [4.0, 0.0, -47.0]])
    model = LineModel(sections, anchor=y[0], fairlead=y[-1],
                      environment=Environment(water_depth=100.0, water_density=RHO))
    mesh = discretise(model)
    wet = np.array([1.0, 0.5])
    got = added_mass(mesh, SegmentGeometry.of(y), wet, RHO)
    v1 = RHO * np.pi * 0.2**2 / 4 * 4.0            # segment 1 along x, wholly wet
    v2 = RHO * np.pi * 0.1**2 / 4 * 3.0 * 0.5      # segment 2 along z, half wet
    m1 = v1 * np.diag([0.0, 1.0, 1.0])
    m2 = v2 * np.diag([2.0, 2.0, 0.5])
    np.testing.assert_allclose(got, [m1 / 2, (m1 + m2) / 2, m2 / 2], rtol=1e-12, atol=1e-9)


# ----------------------------------------------------------------------------- touchdown
def test_touchdown_is_the_crossing_nearest_the_fairlead():
    """A profile that leaves the mudline (z = -100 m) at the padeye, lands again, and leaves
    it a last time at x = 12 m: the TDP is the last crossing (REFERENCE.md 3: "nearest the
    fairlead"), interpolated along its segment, and so is its force."""
    from moorline.results import touchdown

    z = np.array([-100.0, -99.0, -98.0, -100.5, -100.5, -99.5, -90.0])
    x = np.array([0.0, 3.0, 6.0, 9.0, 11.0, 13.0, 20.0])
    y = np.column_stack([x, np.zeros_like(x), z])
    force = np.column_stack([np.arange(7.0), np.zeros(7), 10.0 * np.arange(7.0)])
    position, tdp_force = touchdown(y, force, -100.0)
    np.testing.assert_allclose(position, [12.0, 0.0, -100.0])      # halfway, 11 -> 13 m
    np.testing.assert_allclose(tdp_force, [4.5, 0.0, 45.0])


def test_line_result_reports_the_crossing_nearest_the_fairlead():
    """The same through :func:`moorline.results.line_result`, the constructor every solver
    uses: a line dipping into the mudline twice reports the last lift-off."""
    from moorline.results import line_result

    x = np.array([0.0, 10.0, 20.0, 30.0, 40.0, 50.0])
    z = np.array([-100.0, -99.0, -101.0, -102.0, -98.0, -60.0])
    y = np.column_stack([x, np.zeros_like(x), z])
    node_force = np.zeros_like(y)
    res = line_result(y, np.ones(5), node_force, np.zeros(5), np.full(5, 10.0), -100.0)
    assert res.tdp_position[0] == pytest.approx(35.0)      # -102 -> -98 crosses halfway


def test_catenary_deck_against_the_elastic_catenary():
    """The three-chain catenary deck of the MoorDyn cross-check (120/100/84 mm chain, 250 /
    200 / 100 m, 100 m water, fairlead 90 m above the seabed): its fairlead force and TDP
    against the elastic catenary on a frictionless seabed, solved here for the horizontal
    tension H and the suspended length of the middle chain (Irvine's closed forms per
    section, the ground chain stretched by H).

    Catenary: H 222.51 kN, tension 342.06 kN, TDP x -152.57 m; the model: 222.39 kN,
    341.94 kN (0.05%, 0.035%), TDP -149.91 m. Tolerances: H and the tension 0.2%; the TDP
    half a segment (5 m): near the TDP the lumped chain's first suspended node rises only
    w l^2 / (2 H) ~ 0.4 m over a 10 m segment, so the interpolated crossing can sit anywhere
    in that segment. The TDP nearest the fairlead is checked: the padeye is at -520 m.
    """
    model = read_moordyn(DATA / "catenary-3chain.dat")
    chains = [(0.216, 286.56, 1229760000.0, 250.0), (0.18, 199.0, 854e6, 200.0),
              (0.1512, 140.4144, 602582400.0, 100.0)]
    w = [(m - RHO * np.pi * d**2 / 4) * G for d, m, _, _ in chains]

    def suspended(h, lengths):
        v_a, dx, dz = 0.0, 0.0, 0.0
        for (_, _, ea, _), wi, length in zip(chains, w, lengths):
            v_b = v_a + wi * length
            dx += h / wi * (np.arcsinh(v_b / h) - np.arcsinh(v_a / h)) + h * length / ea
            dz += (h / wi * (np.hypot(1, v_b / h) - np.hypot(1, v_a / h))
                   + (v_b**2 - v_a**2) / (2 * ea * wi))
            v_a = v_b
        return dx, dz, v_a

    def lying(h, s2):
        return chains[0][3] * (1 + h / chains[0][2]) + (chains[1][3] - s2) * (1 + h / chains[1][2])

    def equations(p):
        h, s2 = p
        dx, dz, _ = suspended(h, [0.0, s2, chains[2][3]])
        return [-520.0 + lying(h, s2) + dx, dz - 90.0]

    h, s2 = fsolve(equations, [3e5, 80.0], xtol=1e-12)
    v = suspended(h, [0.0, s2, chains[2][3]])[2]
    res = solve_static(model)
    assert -res.fairlead_force[0] == pytest.approx(h, rel=2e-3)
    assert res.fairlead_tension == pytest.approx(np.hypot(h, v), rel=2e-3)
    assert res.tdp_position[0] == pytest.approx(-520.0 + lying(h, s2), abs=5.0)


# ----------------------------------------------------------------------------- tension
def test_tension_is_elastic_and_tension_only():
    """Eq. 2-3 with the rule that a line cannot push (REFERENCE.md 1), by hand: segments
    stretched, at their length and shortened; T = EA max(l/L - 1, 0), pulling the two end
    nodes toward each other."""
    from moorline.forces import SegmentGeometry
    from moorline.forces.tension import tension_load
    from moorline.mesh import discretise

    section = Section(length=40.0, diameter=0.1, axial_stiffness=2e8, wet_mass=10.0,
                      segment_length=10.0)
    model = LineModel([section], anchor=[0, 0, -50.0], fairlead=[40.0, 0, -50.0],
                      environment=Environment(water_depth=100.0))
    mesh = discretise(model)
    chords = np.array([10.01, 10.0, 9.9, 10.002])              # strain 1e-3, 0, -1e-2, 2e-4
    turn = np.array([[0.6, 0.0, 0.8], [0.0, 1.0, 0.0], [-0.8, 0.0, 0.6]])
    y = np.concatenate([[0.0], np.cumsum(chords)])[:, None] * turn[0]
    tension, load = tension_load(mesh, SegmentGeometry.of(y))
    expected = 2e8 * np.array([1e-3, 0.0, 0.0, 2e-4])
    np.testing.assert_allclose(tension, expected, rtol=1e-9, atol=1e-6)
    pull = expected[:, None] * turn[0]
    nodal = np.zeros_like(y)
    nodal[:-1] += pull
    nodal[1:] -= pull
    np.testing.assert_allclose(load.force, nodal, rtol=1e-9, atol=1e-6)


def test_tdp_of_a_line_touching_down_twice_static_and_moving():
    """A buoyant rope that leaves the seabed at its padeye, a 20 m clump chain resting on the
    seabed 40-60 m along the line, and buoyant rope again up to the fairlead: the line crosses
    the mudline upward twice, at the padeye and where the rope lifts the clump's end off. The
    TDP is the second (nearest the fairlead): on the clump, never at the padeye, in the static
    solution and at every step of a surge.

    The line is settled by 20 s of dynamics from a rough shape (Newton's static solve does not
    start from the catenary guess with a buoyant section), then solved statically from there.
    """
    rope = dict(diameter=0.2, axial_stiffness=2e7, wet_mass=-8.0, segment_length=5.0, cdn=2.0)
    sections = [Section(length=40.0, **rope),
                Section(length=20.0, diameter=0.2, axial_stiffness=1e9, wet_mass=400.0,
                        segment_length=2.0, cdn=2.0),
                Section(length=120.0, **rope)]
    fairlead = np.array([150.0, 0.0, -20.0])
    model = LineModel(sections, anchor=[0, 0, -100.0], fairlead=fairlead,
                      environment=Environment(water_depth=100.0))
    sim = LineSimulator(model, dt_max=0.1)
    arc = np.concatenate([[0.0], np.cumsum(sim.mesh.length)])
    clump = [int(np.flatnonzero(np.isclose(arc, a))[0]) for a in (40.0, 60.0)]
    corners = np.array([[0, -100], [20, -92], [32, -100.01], [52, -100.01], [150, -20]])
    along = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(corners, axis=0), axis=1))])
    s = arc / arc[-1] * along[-1]                     # the rough shape, 1.4% stretched
    rough = np.column_stack([np.interp(s, along, corners[:, 0]), 0 * s,
                             np.interp(s, along, corners[:, 1])])
    still = np.zeros_like(rough)
    sim.set_state(SimulatorState(0.0, rough, still, still.copy(), np.zeros((len(arc) - 1, 3))))
    for k in range(1, 201):
        res = sim.advance(0.1 * k, fairlead)

    def check(res):
        y = res.positions
        assert y[1, 2] > -100.0 and y[clump[0] + 1, 2] <= -100.0   # leaves, lands on the clump
        assert y[clump[0], 0] < res.tdp_position[0] <= y[clump[1], 0]

    static = solve_static(model, initial=res.positions)
    check(static)
    for k in range(1, 31):                              # 3 s of a 2 m / 10 s surge
        t = 20.0 + 0.1 * k
        check(sim.advance(t, fairlead + [2.0 * np.sin(2 * np.pi * (t - 20.0) / 10.0), 0, 0]))
