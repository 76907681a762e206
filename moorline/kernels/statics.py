"""The compiled static Newton solve (Eq. 13-14), the counterpart of the loop of
:func:`moorline.statics.solve_static`: every step damped by Deuflhard's natural monotonicity
test (:func:`moorline.newton.damped_step`), its length capped, the damping carried over
(grown fourfold) from the last step."""
from __future__ import annotations

import numpy as np

from ..newton import MIN_DAMPING
from .jit import kernel
from .layout import HEAVIEST
from .loads import static_loads
from .lu import factor, solve
from .step import _capped, _floor, _force_scale, _largest, _norm

CONVERGED, NOT_CONVERGED, SINGULAR = 0, 1, 2


@kernel
def solve_static(y, tolerance, max_iterations, max_step, seg, node, par, cz, cvel,
                 tension, force, fraction, soil):
    """Newton from positions ``y`` (n_nodes, 3), which it overwrites with the solution.

    Outputs the loads at the last iterate: ``tension``, ``force`` (the nodal total),
    ``fraction`` (embedded) and ``soil`` (segment soil forces).

    Returns (status, iterations, largest residual).
    """
    n = y.shape[0]
    n_seg = n - 1
    m = n - 2
    delta = np.empty((n_seg, 3))
    length = np.empty(n_seg)
    tau = np.empty((n_seg, 3))
    strength = np.empty(n_seg)
    dstrength = np.empty((n_seg, 2))
    effect = np.empty((5, n, 3))
    j_d = np.empty((n, 3, 3))
    j_u = np.empty((n_seg, 3, 3))
    j_l = np.empty((n_seg, 3, 3))
    f_d = np.empty((n, 3, 3))
    lu = np.empty((max(m, 1), 3, 3))
    piv = np.empty((max(m, 1), 3), dtype=np.int64)
    w = np.empty((max(m, 1), 3, 3))
    rhs = np.empty((m, 3))
    step = np.empty((m, 3))
    trial = np.empty((m, 3))
    base = np.empty((n, 3))
    heaviest = par[HEAVIEST]

    static_loads(y, seg, node, par, cz, cvel, delta, length, tau, fraction, strength,
                 dstrength, tension, effect, force, j_d, j_u, j_l, soil)
    damping = 1.0
    res_max = 0.0
    for iteration in range(max_iterations + 1):
        res_max = _largest(force[1:n - 1]) if m > 0 else 0.0
        if res_max <= tolerance * _force_scale(tension, heaviest):
            return CONVERGED, iteration, res_max
        if iteration == max_iterations:
            break
        _floor(j_d, f_d)
        if not factor(f_d, j_u, j_l, lu, piv, w):
            return SINGULAR, iteration, res_max
        lower = j_l.copy()
        for i in range(m):
            for p in range(3):
                rhs[i, p] = -force[i + 1, p]
        solve(lower, lu, piv, w, rhs, step)
        size = _capped(step, max_step)
        base[:, :] = y
        lam = min(1.0, 4.0 * damping)
        while True:
            for i in range(m):
                for p in range(3):
                    y[i + 1, p] = base[i + 1, p] + lam * step[i, p]
            static_loads(y, seg, node, par, cz, cvel, delta, length, tau, fraction, strength,
                         dstrength, tension, effect, force, j_d, j_u, j_l, soil)
            for i in range(m):
                for p in range(3):
                    rhs[i, p] = -force[i + 1, p]
            solve(lower, lu, piv, w, rhs, trial)
            if _norm(trial) <= (1.0 - 0.25 * lam) * size or lam <= MIN_DAMPING:
                break
            lam = max(0.5 * lam, MIN_DAMPING)
        damping = lam
    return NOT_CONVERGED, max_iterations, res_max


def newton(forces, y: np.ndarray, tolerance: float, max_iterations: int,
           max_step: float) -> tuple[bool, int, float, np.ndarray]:
    """:func:`solve_static` on a :class:`~moorline.kernels.assembly.CompiledLineForces`:
    (converged, iterations, largest residual [N], positions [m]), as the reference loop of
    :func:`moorline.statics.solve_static`.

    Raises
    ------
    numpy.linalg.LinAlgError  if a Jacobian is singular.
    """
    line = forces.line
    y = np.array(y, dtype=float, order="C")
    n_seg = len(y) - 1
    status, iterations, residual = solve_static(
        y, float(tolerance), int(max_iterations), float(max_step), line.seg, line.node,
        line.par, line.cz, line.cvel, np.empty(n_seg), np.empty((n_seg + 1, 3)),
        np.empty(n_seg), np.empty((n_seg, 3)))
    if status == SINGULAR:
        raise np.linalg.LinAlgError("singular Jacobian (a zero pivot in the block LU)")
    return status == CONVERGED, int(iterations), float(residual), y
