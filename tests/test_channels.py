"""The channel tables' readers (moorline.fmu.channels): what an FMU serves and a time
series records, read from real results and compared with the results' attributes read by
hand (the FMU tests compare the FMU with ``output_values``, which runs the same reader, so
this is the check of the reader itself)."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from moorline.dynamics import LineSimulator
from moorline.fmu.channels import INPUT, Channel, ChannelTable
from moorline.fmu.line import LINE_CHANNELS
from moorline.fmu.system import system_channels
from moorline.system.config import load_system
from moorline.system.simulator import SystemSimulator


def _line_result(case):
    model = case("A")
    sim = LineSimulator(model)
    sim.initialise(model.fairlead)
    return sim.advance(0.2, np.asarray(model.fairlead) + [0.5, 0.1, 0.05])


def test_line_outputs_are_the_results_attributes(case):
    r = _line_result(case)
    by_hand = [*r.fairlead_force.tolist(), r.fairlead_tension, *r.anchor_force.tolist(),
               r.anchor_tension, *r.tdp_position.tolist(), r.tdp_tension]
    got = LINE_CHANNELS.output_list(r)
    assert got == by_hand and all(type(v) is float for v in got)
    eager, lazy = LINE_CHANNELS.eager_indices, LINE_CHANNELS.lazy_indices
    assert LINE_CHANNELS.reader(eager)(r) == [by_hand[k] for k in eager]
    assert LINE_CHANNELS.reader(lazy)(r) == [by_hand[k] for k in lazy]
    assert LINE_CHANNELS.output_list(r, (9, 0, 4)) == [by_hand[k] for k in (9, 0, 4)]
    assert LINE_CHANNELS.recorded_values(r) == r.positions[-1].tolist() + by_hand
    assert [c.value(r) for c in LINE_CHANNELS.outputs] == by_hand


def test_system_outputs_are_the_results_attributes():
    system = load_system("oc4-semi")
    sim = SystemSimulator(system)
    sim.initialise()
    r = sim.advance(0.2, system.neutral_pose + [1.0, 0.5, 0.1, 0.01, 0.02, 0.03])
    table = system_channels(system.n_lines)
    by_hand = [*r.force.tolist(), *r.moment.tolist()]
    for line in r.lines:
        by_hand += [*line.fairlead_force.tolist(), line.fairlead_tension, line.anchor_tension,
                    line.uplift_angle, float(line.tdp[0]), float(line.tdp[1])]
    assert table.output_list(r) == by_hand
    for indices in (table.eager_indices, table.lazy_indices):   # the lazy: 2 of 3 components
        assert table.reader(indices)(r) == [by_hand[k] for k in indices]
    assert table.recorded_values(r)[:6] == r.pose.tolist()


@pytest.mark.parametrize("vector", [np.array([1.5, -2.0, 3.25]), (1.5, -2.0, 3.25),
                                    np.array([1, -2, 3])], ids=["floats", "tuple", "ints"])
def test_reader_of_interleaved_partial_and_scalar_channels(vector):
    """Components out of order, interleaved with another vector's, a scalar between them:
    each channel's value, as :meth:`Channel.value` reads it alone, as Python floats."""
    a, b = (lambda r: r.a), (lambda r: r.b)
    table = ChannelTable([
        Channel("p", "m", "input", INPUT, a, component=0),
        Channel("a2", "N", "a z", read=a, component=2),
        Channel("a0", "N", "a x", read=a, component=0),
        Channel("b0", "N", "b x", read=b, component=0),
        Channel("a1", "N", "a y", read=a, component=1),
        Channel("s", "N", "scalar", read=lambda r: np.float64(7.0)),
        Channel("b1", "N", "b y", read=b, component=1),
        Channel("b2", "N", "b z", read=b, component=2),
    ])
    r = SimpleNamespace(a=vector, b=np.array([10.0, 20.0, 30.0]))
    expected = [float(vector[2]), float(vector[0]), 10.0, float(vector[1]), 7.0, 20.0, 30.0]
    got = table.output_list(r)
    assert got == expected and all(type(v) is float for v in got)
    assert got == [c.value(r) for c in table.outputs]
    assert table.output_list(r, (6, 3, 0)) == [expected[k] for k in (6, 3, 0)]
    assert table.recorded_values(r) == [float(vector[0])] + expected
