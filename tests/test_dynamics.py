"""The stepping API: equilibrium at rest, state save/restore, and the paper's slow surge."""
import numpy as np
import pytest

from moorline.dynamics import LineSimulator, SimulatorState


def smooth_ramp(t, period, ramp_periods=1.0):
    r = np.clip(t / (ramp_periods * period), 0.0, 1.0)
    return r * r * (3 - 2 * r)


def surge(sim, x0, amplitude, period, periods, dt):
    """Prescribed x(t) = x0 + r(t) a sin(2 pi t / T); returns times, fairlead and anchor
    tensions and TDP x."""
    out = []
    for k in range(1, int(round(periods * period / dt)) + 1):
        t = k * dt
        p = x0 + np.array([amplitude * smooth_ramp(t, period) * np.sin(2 * np.pi * t / period),
                           0.0, 0.0])
        res = sim.advance(t, p)
        out.append((t, res.fairlead_tension, res.anchor_tension, res.tdp_position[0]))
    return np.array(out)


@pytest.mark.parametrize("letter", "AD")
def test_still_fairlead_stays_put(case, letter):
    """100 s with the fairlead held: no node drifts 1 mm, tension within 0.01%."""
    sim = LineSimulator(case(letter), dt_max=0.5)
    start = sim.initialise()
    x0 = start.positions[-1]
    for k in range(1, 101):
        res = sim.advance(float(k), x0)
    assert np.max(np.abs(res.positions - start.positions)) < 1e-3
    assert res.fairlead_tension == pytest.approx(start.fairlead_tension, rel=1e-4)


@pytest.mark.parametrize("letter", "AD")
def test_restore_is_bit_identical(case, letter):
    sim = LineSimulator(case(letter), dt_max=0.05)
    x0 = sim.initialise().positions[-1]
    sim.advance(1.0, x0 + [0.2, 0, 0])
    saved = SimulatorState.from_bytes(sim.get_state().to_bytes())
    first = sim.advance(1.5, x0 + [0.4, 0.1, 0])
    sim.set_state(saved)
    again = sim.advance(1.5, x0 + [0.4, 0.1, 0])
    assert np.array_equal(first.positions, again.positions)
    assert np.array_equal(first.fairlead_force, again.fairlead_force)
    assert np.array_equal(first.anchor_force, again.anchor_force)


def test_section52_slow_surge_case_d(case):
    """a = 12 m, T = 100 s, Case D: max fairlead tension within 2% of 10 238.9 kN."""
    sim = LineSimulator(case("D"), dt_max=0.1)
    x0 = sim.initialise().positions[-1]
    run = surge(sim, x0, 12.0, 100.0, 2, 0.5)
    last = run[:, 0] > 100.0
    assert run[last, 1].max() / 1e3 == pytest.approx(10238.9, rel=0.02)
