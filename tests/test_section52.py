"""Section 5.2 of the paper: forced surge of the fairlead, x(t) = 200 + r(t) a sin(2 pi t/T).

Parameters the paper does not give (docs/reference.md), used as in the bundled cases: dry mass
from the volume-equivalent diameter (chain 384.4 kg/m, polyester 42.63 kg/m), C_An = 1.0,
C_dt = 0.4 (chain) and 0.1 (polyester), no tangential added mass. Statistics are taken over
the last period, after a one-period smooth ramp (the paper truncates a ~12 s transient).
"""
from dataclasses import replace
from functools import lru_cache

import numpy as np
import pytest

from moorline.dynamics import LineSimulator
from moorline.dynamics.simulator import DEFAULT_DT_MAX
from moorline.io.config import load_config
from moorline.mesh import refined
from moorline.motions import Surge
from moorline.runs import LoadCase, SolverOptions, run_case

#: Every test here runs a surge of several periods (0.5-2 s each): all of them slow.
pytestmark = pytest.mark.slow

KN = 1e3
PAPER_SLOW = {"A": 10262.8, "C": 10386.7, "D": 10238.9}


@lru_cache(maxsize=None)
def surge_run(letter, amplitude, period, periods, dt, dt_max=DEFAULT_DT_MAX, slip=None,
              refine=1):
    model = load_config(f"xiong2016-{letter}")
    if slip is not None:
        model = replace(model, soil=replace(model.soil, slip_distance=slip))
    model = refined(model, refine)
    result = run_case(LoadCase(line=model, motion=Surge(amplitude, period),
                               duration=periods * period, output_dt=dt,
                               solver=SolverOptions(dt_max=dt_max)))
    assert result.ok, result.failure
    return result.series


def slow(letter):
    return surge_run(letter, 12.0, 100.0, 2, 0.25, dt_max=0.1)


def wave(letter, **kw):
    return surge_run(letter, 6.0, 10.0, 4, 0.05, **kw)


@pytest.mark.parametrize("letter", "ACD")
def test_slow_surge_peak_fairlead_tension(letter):
    """a = 12 m, T = 100 s: max fairlead tension within 2% of the paper."""
    peak = slow(letter).last_period_stats(100.0)["fairlead_tension"]["max"] / KN
    assert peak == pytest.approx(PAPER_SLOW[letter], rel=0.02)


def test_slow_surge_tdp_anti_phase():
    """TDP x of Case A moves against the fairlead (correlation < -0.8 over the last period)."""
    s = slow("A")
    last = s.column("time") >= 100.0
    corr = np.corrcoef(s.column("fairlead_x")[last], s.column("tdp_x")[last])[0, 1]
    assert corr < -0.8


@pytest.mark.xfail(reason="measured: TDP x 7.22..13.24 m, amplitude 3.0 m (paper 5.65 m +-15%); "
                          "the static TDP moves only 6.9..11.2 m over x = 188..212 m, the same "
                          "with 1 m segments, so no slow surge reaches 5.65 m; open")
def test_slow_surge_tdp_amplitude():
    stats = slow("A").last_period_stats(100.0)["tdp_x"]
    assert 0.5 * (stats["max"] - stats["min"]) == pytest.approx(5.65, rel=0.15)


def relative_to_a(stats, letter, load, stat):
    """Case ``letter``'s statistic relative to Case A's [%]."""
    return 100 * (stats[letter][load][stat] / stats["A"][load][stat] - 1)


#: The paper's C and D relative to A at 6 m / 10 s [%] (Section 5.2).
PAPER_WAVE_VS_A = {("fairlead_tension", "max"): (4.4, 2.8),
                   ("fairlead_tension", "mean"): (-4.6, -3.9),
                   ("anchor_tension", "max"): (5.4, 3.0), ("anchor_tension", "mean"): (-3.1, -3.7)}


def test_wave_surge_case_a_peak_and_ordering(capsys):
    """a = 6 m, T = 10 s: Case A's max fairlead tension within 4% of 5604.3 kN; the orderings
    of the peaks that the model reproduces: Case C's fairlead peak above A's (paper +4.4%,
    here +1.3%), and C's and D's anchor peaks above A's, each within 2 points of the
    paper's +5.4% and +3.0% (here +4.1% and +1.8%). D's fairlead peak and the means are not
    reproduced: the xfails below. The paper's differences are printed beside ours."""
    stats = {c: wave(c).last_period_stats(10.0) for c in "ACD"}
    peak_a = stats["A"]["fairlead_tension"]["max"] / KN
    assert peak_a == pytest.approx(5604.3, rel=0.04)
    assert relative_to_a(stats, "C", "fairlead_tension", "max") > 0
    for letter, paper in zip("CD", PAPER_WAVE_VS_A[("anchor_tension", "max")]):
        ours = relative_to_a(stats, letter, "anchor_tension", "max")
        assert 0 < ours and abs(ours - paper) <= 2.0, (letter, ours)
    with capsys.disabled():
        print("\nSection 5.2, 6 m / 10 s: C and D relative to A [%], paper | moorline")
        for (load, stat), (pc, pd) in PAPER_WAVE_VS_A.items():
            oc, od = (relative_to_a(stats, c, load, stat) for c in "CD")
            print(f"  {load:16s} {stat:4s}  C {pc:+5.1f} | {oc:+5.1f}   D {pd:+5.1f} | {od:+5.1f}")


@pytest.mark.xfail(reason="measured: the mean fairlead tension of C and D is 0.1% and 0.9% above "
                          "A's, the mean anchor tension 4.3% and 3.7% above (paper: 4.6%, 3.9%, "
                          "3.1% and 3.7% below); open")
def test_wave_surge_means_of_c_and_d_below_case_a():
    stats = {c: wave(c).last_period_stats(10.0) for c in "ACD"}
    for load in ("fairlead_tension", "anchor_tension"):
        for letter in "CD":
            assert relative_to_a(stats, letter, load, "mean") < 0, (load, letter)


@pytest.mark.xfail(reason="measured: Case D's peak is 0.16% below Case A's (5780 vs 5789 kN, the "
                          "default scheme, rho_inf 0, at 0.05 s steps): less than the scheme's "
                          "numerical damping moves a peak; the paper has D 2.8% above A")
def test_wave_surge_case_d_peak_above_case_a():
    assert (wave("D").last_period_stats(10.0)["fairlead_tension"]["max"]
            > wave("A").last_period_stats(10.0)["fairlead_tension"]["max"])


def test_wave_surge_tdp_range_low_end():
    """Case A TDP x: its low end within 6.7 m +- 1.5 m."""
    assert wave("A").last_period_stats(10.0)["tdp_x"]["min"] == pytest.approx(6.7, abs=1.5)


@pytest.mark.xfail(reason="measured: TDP x reaches 12.2 m (paper 15.4 m +- 1.5 m), open")
def test_wave_surge_tdp_range_high_end():
    assert wave("A").last_period_stats(10.0)["tdp_x"]["max"] == pytest.approx(15.4, abs=1.5)


@pytest.mark.unit          # convergence of the model with itself
def test_wave_surge_converged_in_dt():
    """Halving dt_max from its default (0.1 s) moves the Case A peak by < 0.5%."""
    base = wave("A").last_period_stats(10.0)["fairlead_tension"]["max"]
    half = wave("A", dt_max=DEFAULT_DT_MAX / 2).last_period_stats(10.0)["fairlead_tension"]["max"]
    assert abs(half / base - 1) < 0.005


@pytest.mark.unit
def test_wave_surge_converged_in_segments():
    """Halving every segment length moves the Case A peak by < 1%."""
    base = wave("A").last_period_stats(10.0)["fairlead_tension"]["max"]
    fine = wave("A", refine=2).last_period_stats(10.0)["fairlead_tension"]["max"]
    assert abs(fine / base - 1) < 0.01


@pytest.mark.unit
def test_soil_regularisation_insensitive():
    """Halving the soil slip distance (1 cm -> 5 mm) moves Case A's peak fairlead and anchor
    tensions by < 1%."""
    base, half = wave("A").last_period_stats(10.0), wave("A", slip=0.005).last_period_stats(10.0)
    for load in ("fairlead_tension", "anchor_tension"):
        assert abs(half[load]["max"] / base[load]["max"] - 1) < 0.01


@pytest.mark.unit          # against the model's own statics
def test_quasi_static_limit_matches_stiffness_curve():
    """A 2000 s surge of Case D follows the static stiffness curve within 0.5%.

    Case D because it has no soil: with the paper's dynamic soil law (Eq. 30-31) friction and
    bearing reverse with the motion, so Case A's quasi-static response is a hysteresis loop
    around its static curve (which assumes the statics' fixed directions, Eq. 18-19).
    """
    from moorline import stiffness_curve

    model = load_config("xiong2016-D")
    series = run_case(LoadCase(line=model, motion=Surge(12.0, 2000.0, ramp_periods=0.25),
                               duration=2000.0, output_dt=20.0,
                               solver=SolverOptions(dt_max=2.0))).series
    assert series.failure is None
    xs = series.column("fairlead_x")[::5]
    static = np.array([r.fairlead_tension for r in stiffness_curve(model, xs)])
    assert np.max(np.abs(series.column("fairlead_tension")[::5] / static - 1)) < 0.005
