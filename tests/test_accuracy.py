"""What a dt -> 0 reference can be (issue 15): on the paper's Case A under the 6 m / 10 s
surge the fairlead trough has none for a single run. Its line has no structural damping (the
paper gives none), so once the steps resolve the axial modes of the embedded chain
(omega ~ 900 rad/s on its 2 m segments) nothing removes the ringing a snap leaves, and the
next slack-snap cycle amplifies any difference between two runs: a change of the surge
amplitude by 1e-12 of itself, far below any step or Newton error, moves the fairlead tension
by tens of kilonewtons one cycle later. At the default steps the scheme's numerical damping
(generalised-alpha, rho_inf = 0) annihilates those modes and the run is deterministic.
The README ("Modelling choices", "Performance") has the ensemble figures."""
import numpy as np
import pytest

from moorline.motions import Surge
from moorline.runs import LoadCase, SolverOptions, run_case
from validation.damped_case import damped_case_a


def _fairlead_tension(amplitude: float, dt: float, line="xiong2016-A"
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Case A, surge of ``amplitude`` [m] / 10 s for two periods, fixed steps ``dt`` [s]."""
    case = LoadCase(line=line, motion=Surge(amplitude, 10.0), duration=20.0,
                    output_dt=0.05, solver=SolverOptions(dt_max=dt, adaptive=False))
    series = run_case(case).series
    return np.asarray(series.column("time")), np.asarray(series.column("fairlead_tension"))


@pytest.mark.slow
@pytest.mark.validation
def test_case_a_snaps_amplify_a_tiny_perturbation_once_the_axial_modes_are_resolved():
    """Two runs whose surge amplitudes differ by 1e-12 of it (6e-12 m). Measured: at the
    default step (0.05 s here) they differ by at most 6e-6 N over 20 s; at 0.5 ms by 0.03 N
    up to 10 s and by 51 kN after the second slack-snap cycle (15-17 s)."""
    for dt, bound in ((0.05, 1e-3), (0.0005, None)):
        t, a = _fairlead_tension(6.0, dt)
        _, b = _fairlead_tension(6.0 * (1 + 1e-12), dt)
        difference = np.abs(a - b)
        if bound is not None:
            assert difference.max() < bound, (dt, difference.max())
        else:
            assert difference[t < 10.0].max() < 1.0, difference[t < 10.0].max()
            assert difference[t >= 10.0].max() > 1e3, difference[t >= 10.0].max()


@pytest.mark.slow
@pytest.mark.validation
def test_structural_damping_removes_the_amplification():
    """The same two runs at 0.5 ms on Case A's line with the D deck's structural damping
    (validation/damped_case.py): measured 0.022 N apart after 10 s, against 51 kN without
    damping; so a damped line has a dt -> 0 reference for its trough."""
    line = damped_case_a()
    _, a = _fairlead_tension(6.0, 0.0005, line)
    _, b = _fairlead_tension(6.0 * (1 + 1e-12), 0.0005, line)
    assert np.abs(a - b).max() < 1.0, np.abs(a - b).max()
