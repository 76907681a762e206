"""The derived fields of a line result (TDP position and force, embedded lengths,
:func:`moorline.results._derived`) are what the straightforward numpy expressions give (the
embedded lengths: the products summed in order), bit for bit: on the results of a Case A and a Case D run and on perturbed states that put the
mudline crossing everywhere (none, at either end node, inside). Both ways of computing them:
the compiled kernel (:mod:`moorline.kernels.derived`, used once the kernels are warmed) and
the numpy/Python-float reference :func:`moorline.results._derived_numpy`."""
import math

import numpy as np
import pytest

from moorline import results
from moorline.dynamics import LineSimulator
from moorline.kernels import derived
from moorline.kernels.cache import warm


def derived_by_numpy(positions, tension, node_force, fraction, unstretched, mudline):
    """The reference: node tensions of the crossing segment's two nodes and the
    interpolation to the mudline as whole-array numpy expressions."""
    delta = positions[1:] - positions[:-1]
    length = np.sqrt(np.einsum("ij,ij->i", delta, delta))
    last = len(positions) - 1

    def node_tension(k):
        if k == 0:
            return node_force[0]
        if k == last:
            return -node_force[-1]
        return 0.5 * (tension[k - 1] * (delta[k - 1] / length[k - 1])
                      + tension[k] * (delta[k] / length[k]))

    z = positions[:, 2]
    crossing = np.flatnonzero((z[:-1] <= mudline) & (mudline < z[1:]))
    if len(crossing) == 0:
        tdp, force = positions[0].copy(), node_force[0].copy()
    else:
        j = crossing[-1]
        t = (mudline - z[j]) / (z[j + 1] - z[j])
        tdp = (1 - t) * positions[j] + t * positions[j + 1]
        force = (1 - t) * node_tension(j) + t * node_tension(j + 1)
    # the embedded lengths: the products summed in order, each rounded (the definition,
    # the same bits on every machine; numpy's BLAS dot may fuse multiply-adds)
    stretched = unstretched_sum = 0.0
    for j in range(len(fraction)):
        stretched += float(length[j]) * float(fraction[j])
        unstretched_sum += float(unstretched[j]) * float(fraction[j])
    assert stretched == pytest.approx(np.dot(length, fraction), rel=1e-14, abs=1e-12)
    return tdp, force, stretched, unstretched_sum


def assert_bitwise(args):
    warm()
    ref = derived_by_numpy(*args)
    for ours in (results._derived(*args), results._derived_numpy(*args)):
        for a, b in zip(ours, ref):
            assert type(a) is type(b)
            assert np.asarray(a).tobytes() == np.asarray(b).tobytes(), (a, b)


def test_warmed_kernels_compute_the_derived_fields(monkeypatch):
    """After warm(), a result's derived fields come from the compiled kernel."""
    warm()
    calls, kernel = [], derived.line_tdp
    monkeypatch.setattr(derived, "line_tdp", lambda *a: calls.append(1) or kernel(*a))
    y = np.column_stack([np.arange(4.0), np.zeros(4), [-101.0, -100.5, -99.0, -90.0]])
    res = results.line_result(y, np.ones(3), np.zeros((4, 3)), np.zeros(3), np.ones(3), -100.0)
    assert res.tdp_position[0] == pytest.approx(4 / 3) and calls == [1]


def captured_states(model, steps, monkeypatch):
    """The arguments of ``_derived`` (a result's pending solution) of every result of a
    6 m / 10 s surge: the static equilibrium's and each step's (the compiled advance's
    results, read whole: their touchdown point and embedded lengths as given)."""
    seen = []
    real = results._touchdown               # the statics' result derives its fields there
    monkeypatch.setattr(results, "_touchdown", lambda *a: seen.append(a) or real(*a))
    sim = LineSimulator(model, backend="numba")
    x0 = sim.initialise().positions[-1].copy()
    monkeypatch.undo()
    assert len(seen) == 1
    for k in range(1, steps + 1):
        t = 0.1 * k
        res = sim.advance(t, x0 + [6.0 * math.sin(2 * math.pi * t / 10.0), 0.0, 0.0])
        assert "_views" in res.__dict__
        res.positions                             # makes its arrays
        seen.append(res.__dict__["_pending"])
        given = [res.tdp_position, res.tdp_force, res.embedded_length,
                 res.embedded_unstretched_length]
        for a, b in zip(given, derived_by_numpy(*seen[-1])):
            assert type(a) is type(b) and np.asarray(a).tobytes() == np.asarray(b).tobytes()
    return seen


def test_the_touchdown_point_read_first_is_computed_without_the_embedded_lengths(case):
    """A result of :func:`results.line_result` whose TDP is read first computes it alone
    (the embedded lengths later from the segment lengths kept); read in either order, or
    given by the compiled advance, the fields are the same bits."""
    warm()
    sim = LineSimulator(case("A"), backend="numba")
    x0 = sim.initialise().positions[-1].copy()
    res = sim.advance(0.1, x0 + [0.5, 0.0, 0.0])
    res.positions               # a compiled advance's result makes its views when first read
    pending = res.__dict__["_pending"]
    tdp_first, twin = results.line_result(*pending), results.line_result(*pending)
    first = [tdp_first.tdp_position, tdp_first.tdp_force, tdp_first.tdp_tension]
    assert "embedded_length" not in tdp_first.__dict__ and "_pending" in tdp_first.__dict__
    lengths = [tdp_first.embedded_length, tdp_first.embedded_unstretched_length]
    assert "_pending" not in tdp_first.__dict__ and "_length" not in tdp_first.__dict__
    embedded_first = [twin.embedded_length, twin.embedded_unstretched_length]
    given = [res.embedded_length, res.embedded_unstretched_length]
    assert np.array(lengths).tobytes() == np.array(embedded_first).tobytes() == \
        np.array(given).tobytes()
    for a, b, c in zip(first, [twin.tdp_position, twin.tdp_force, twin.tdp_tension],
                       [res.tdp_position, res.tdp_force, res.tdp_tension]):
        assert np.asarray(a).tobytes() == np.asarray(b).tobytes() == np.asarray(c).tobytes()
    assert lengths[0] > 0.0


@pytest.mark.parametrize("name", ["A", "D"])
def test_run_results_equal_the_numpy_expressions_bit_for_bit(case, name, monkeypatch):
    """The derived fields of a run's results, as the compiled advance gives them (its
    touchdown point, and the embedded lengths from its segment lengths: the loads' at the
    end positions) and as both ways of computing them from the solution give them."""
    states = captured_states(case(name), 30, monkeypatch)
    assert len(states) == 31          # the static equilibrium and 30 steps
    for args in states:
        assert_bitwise(args)


def test_every_crossing_place_equals_the_numpy_expressions_bit_for_bit(case, monkeypatch):
    """Perturbed copies of a Case A state, the mudline moved so that the last crossing falls
    on every segment (the end segments included) or on none."""
    rng = np.random.default_rng(7)
    base = captured_states(case("A"), 1, monkeypatch)[0]
    positions, tension, node_force, fraction, unstretched, _ = base
    n = len(positions)
    places = set()
    for _ in range(300):
        y = positions + rng.normal(scale=0.5, size=positions.shape)
        y[:, 2] = np.sort(rng.uniform(-120.0, -40.0, n)) if rng.random() < 0.7 else y[:, 2]
        mudline = float(rng.choice(y[:, 2]) if rng.random() < 0.3 else rng.uniform(-125, -35))
        args = (y, tension * rng.uniform(0.5, 2.0, n - 1), node_force + rng.normal(size=(n, 3)),
                rng.uniform(0.0, 1.0, n - 1), unstretched, mudline)
        z = y[:, 2]
        hits = np.flatnonzero((z[:-1] <= mudline) & (mudline < z[1:]))
        places.add(-1 if len(hits) == 0 else int(hits[-1]))
        assert_bitwise(args)
    assert {-1, 0, n - 2} <= places and len(places) > 20


def test_a_result_is_a_frozen_value_that_pickles_with_its_pending_fields():
    """A result's fields cannot be rebound; a pickled result whose derived fields were never
    read unpickles with them computed, equal to the original's."""
    import dataclasses
    import pickle

    y = np.column_stack([np.arange(4.0), np.zeros(4), [-101.0, -100.5, -99.0, -90.0]])
    res = results.line_result(y, np.ones(3), np.zeros((4, 3)), np.zeros(3), np.ones(3), -100.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.time = 1.0
    back = pickle.loads(pickle.dumps(res))
    assert back == res and back.tdp_position[0] == pytest.approx(4 / 3)
    assert dataclasses.replace(res, time=2.0).time == 2.0 and res.time == 0.0
