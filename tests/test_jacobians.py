"""Every analytic Jacobian against central finite differences (rel. err <= 1e-6)."""
from dataclasses import replace

import numpy as np
import pytest

from moorline.dynamics.loads import dynamic_forces, node_mass
from moorline.forces import SegmentGeometry
from moorline.forces.morison import drag_load
from moorline.forces.seabed import seabed_load
from moorline.forces.soil import embedment, slider_soil_load, static_soil_load
from moorline.forces.tension import tension_gradient, tension_load
from moorline.mesh import discretise
from moorline.statics import solve_static, static_forces

H = 1e-6


def fd_jacobian(fun, x):
    """Central differences of fun: (n_nodes, 3) -> (n_nodes, 3), as a dense matrix."""
    flat = x.ravel()
    cols = []
    for k in range(flat.size):
        up, down = flat.copy(), flat.copy()
        up[k] += H
        down[k] -= H
        cols.append((fun(up.reshape(x.shape)) - fun(down.reshape(x.shape))).ravel() / (2 * H))
    return np.array(cols).T


def rel_err(analytic, numeric):
    return np.max(np.abs(analytic - numeric)) / np.max(np.abs(numeric))


@pytest.fixture(scope="module")
def state_a(case):
    """Case A's static solution, perturbed off equilibrium (taut everywhere, crossing the
    mudline with partly embedded segments) and random node velocities."""
    model = case("A")
    mesh = discretise(model)
    y = solve_static(model).positions
    rng = np.random.default_rng(7)
    y = y + np.vstack([np.zeros(3), rng.normal(scale=0.02, size=(mesh.n_nodes - 2, 3)),
                       np.zeros(3)])
    return model, mesh, y, rng.normal(scale=0.5, size=y.shape)


def test_tension_stiffness(state_a):
    """Eq. 15-17, exact tangent (slack_tangent=False) on a taut state."""
    model, mesh, y, _ = state_a
    fun = lambda p: tension_load(mesh, SegmentGeometry.of(p), slack_tangent=False)[1].force
    analytic = tension_load(mesh, SegmentGeometry.of(y), slack_tangent=False)[1].dfdy.dense()
    assert rel_err(analytic, fd_jacobian(fun, y)) <= 1e-6


def test_static_soil_stiffness(state_a):
    """Eq. 23-25 in 3D, including the partly embedded segment at the mudline."""
    model, mesh, y, _ = state_a

    def load(p):
        geom = SegmentGeometry.of(p)
        tension, _ = tension_load(mesh, geom)
        emb = embedment(mesh, model.soil, model.environment.mudline, p)
        return static_soil_load(mesh, model.soil, emb, geom, tension,
                                tension_gradient(mesh, geom))[1]

    emb = embedment(mesh, model.soil, model.environment.mudline, y)
    assert np.any((emb.fraction > 0) & (emb.fraction < 1)), "want a crossing segment"
    assert rel_err(load(y).dfdy.dense(), fd_jacobian(lambda p: load(p).force, y)) <= 1e-6


@pytest.mark.parametrize("lift", [-0.003, 0.0077])
def test_seabed_stiffness_and_damping(case, lift):
    """Chain lying on the seabed pushed 3 mm deeper, or lifted to within the damping's
    1 mm onset (the static penetration is 8 mm)."""
    from moorline.forces.seabed import DAMPING_ONSET

    model = case("D")
    mesh = discretise(model)
    y = solve_static(model, [150.0, 0.0, 0.0]).positions        # chain lying on the seabed
    y[1:-1, 2] += lift
    v = np.random.default_rng(3).normal(size=y.shape)
    mud = model.environment.mudline
    depth = mud - y[1:-1, 2]
    assert np.any((depth > 0) & (depth < DAMPING_ONSET)) == (lift > 0)
    load = seabed_load(mesh, model.seabed, mud, y, v)
    fy = fd_jacobian(lambda p: seabed_load(mesh, model.seabed, mud, p, v).force, y)
    fv = fd_jacobian(lambda q: seabed_load(mesh, model.seabed, mud, y, q).force, v)
    assert rel_err(load.dfdy.dense()[3:-3, 3:-3], fy[3:-3, 3:-3]) <= 1e-6
    assert rel_err(load.dfdv.dense(), fv) <= 1e-6


def test_drag_damping(state_a):
    """Eq. 5: the velocity Jacobian of the Morison drag."""
    model, mesh, y, v = state_a
    geom = SegmentGeometry.of(y)
    wet = 1.0 - embedment(mesh, model.soil, model.environment.mudline, y).fraction
    u = np.tile([0.3, 0.1, 0.0], (mesh.n_segments, 1))
    fun = lambda q: drag_load(mesh, geom, wet, 1025.0, u, q).force
    assert rel_err(drag_load(mesh, geom, wet, 1025.0, u, v).dfdv.dense(),
                   fd_jacobian(fun, v)) <= 1e-6


def test_soil_slider_elastic_tangent(state_a):
    """The slider's tangent while sticking (the capacities' depth dependence is left out of
    the Jacobian by design, so the check holds the embedment fixed)."""
    model, mesh, y, _ = state_a
    emb = embedment(mesh, model.soil, model.environment.mudline, y)
    geom = SegmentGeometry.of(y)
    committed = np.zeros((mesh.n_segments, 3))
    mid0 = 0.5 * (y[:-1] + y[1:])
    shift = np.random.default_rng(5).normal(scale=1e-4, size=y.shape)
    y1 = y + shift

    def fun(p):
        disp = 0.5 * (p[:-1] + p[1:]) - mid0
        return slider_soil_load(mesh, model.soil, emb, geom, committed, disp)[1].force

    disp = 0.5 * (y1[:-1] + y1[1:]) - mid0
    analytic = slider_soil_load(mesh, model.soil, emb, geom, committed, disp)[1].dfdy.dense()
    assert rel_err(analytic, fd_jacobian(fun, y1)) <= 1e-6


@pytest.mark.parametrize("axial_damping", [0.0, 2.0e7])
def test_dynamic_loads_velocity_jacobian(state_a, axial_damping):
    """All velocity-dependent loads together (drag, soil, optional axial damping [N s])."""
    model, mesh, y, v = state_a
    mesh = replace(mesh, axial_damping=np.full(mesh.n_segments, axial_damping))
    soil = static_forces(model, mesh, y).soil
    zero = np.zeros((mesh.n_segments, 3))
    mass = node_mass(mesh)
    fun = lambda q: dynamic_forces(model, mesh, mass, y, q, soil, zero).total
    analytic = dynamic_forces(model, mesh, mass, y, v, soil, zero).dfdv.dense()
    assert rel_err(analytic, fd_jacobian(fun, v)) <= 1e-6
