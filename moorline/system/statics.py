"""Statics of a mooring system: loads at a pose, the 6x6 stiffness, the mean offset.

Each line is solved by :func:`moorline.statics.solve_static` with its fairlead placed by the
pose, warm-started from that line's previous solution. The vessel load is the sum of the
fairlead forces ``f_i`` and their moments ``a_i x f_i`` about the reference point, with the
arm ``a_i = R b_i`` (:mod:`moorline.system.kinematics`).

The 6x6 stiffness ``K = -d(F, M)/d(pose)`` (MoorPy's sign: a positive diagonal restores) is
analytic. Each line's fairlead stiffness ``K_i = -df_i/dp_i`` (3x3) is its static Jacobian
(Eq. 15-25, block tridiagonal) condensed onto the fairlead: with the interior nodes ``I`` in
equilibrium, ``df/dp = J_ff - J_fI J_II^-1 J_If``, where ``J_If`` has one non-zero block (the
last interior node), so three banded solves of the interior system give it
(:func:`fairlead_stiffness`, cost linear in the segments). Through the rigid-body transform
``dp_i/dr = I`` and ``dp_i/dtheta = T_i = [dR/dtheta_k b_i]``::

    K_FF = sum K_i            K_FT = sum K_i T_i
    K_MF = sum [a_i]x K_i     K_MT = sum ([f_i]x T_i + [a_i]x K_i T_i)

the last term's first part being the change of the moment arm under a rotation. At zero
angles ``T_i = -[a_i]x`` and this is MoorPy's ``Body.getStiffnessA``.
"""
from __future__ import annotations

import numpy as np

from ..banded import BlockTridiagonal, banded_solver
from ..errors import ConfigError, ConvergenceError
from ..mesh import Mesh, discretise
from ..results import LineResult
from ..statics import TOLERANCE, solve_static, static_forces
from .kinematics import body_points, check_pose, rotation_derivatives, skew
from .model import MooringSystem
from .results import SystemResult, system_result

#: Names of the pose's degrees of freedom, in order.
DOFS = ("x", "y", "z", "roll", "pitch", "yaw")
#: Degrees of freedom an offset is solved for by default: those a floater's hydrostatics do
#: not restrain.
HORIZONTAL_DOFS = ("x", "y", "yaw")
#: Largest Newton step of the offset solve: translation [m], rotation [rad].
MAX_OFFSET_STEP = (5.0, 0.05)


def fairlead_stiffness(jacobian: BlockTridiagonal) -> np.ndarray:
    """``-df/dp`` (3, 3) [N/m] of the line's force on its fairlead with respect to the
    fairlead position, the interior nodes kept in static equilibrium (see the module)."""
    j_ff = jacobian.diag[-1]
    n_free = len(jacobian.diag) - 2
    if n_free == 0:
        return -j_ff.copy()
    solve = banded_solver(jacobian)
    columns = []
    for k in range(3):
        rhs = np.zeros((n_free, 3))
        rhs[-1] = jacobian.upper[-1][:, k]
        columns.append(solve(rhs)[-1])
    x_last = np.column_stack(columns)             # (J_II^-1 J_If) on the last interior node
    return -(j_ff - jacobian.lower[-1] @ x_last)


class SystemStatics:
    """Static solutions of a :class:`MooringSystem` at poses, each line warm-started from
    its previous solution.

    Parameters
    ----------
    system : MooringSystem
    tolerance : float  each line's static tolerance (:func:`moorline.statics.solve_static`).
    """

    def __init__(self, system: MooringSystem, *, tolerance: float = TOLERANCE):
        self.system = system
        self.tolerance = float(tolerance)
        self.meshes: tuple[Mesh, ...] = tuple(discretise(line) for line in system.lines)
        self._last: list[np.ndarray | None] = [None] * system.n_lines

    # ------------------------------------------------------------------ lines
    def line_results(self, pose=None) -> list[LineResult]:
        """Each line's static solution with its fairlead placed by ``pose``."""
        pose = self.system.neutral_pose if pose is None else check_pose(pose)
        points = body_points(pose, self.system.fairleads, self.system.euler_order)
        results = []
        for i, (line, mesh, point) in enumerate(zip(self.system.lines, self.meshes, points)):
            where = f"lines[{i}].fairlead"
            try:
                point = line.check_fairlead(point, where)
                try:
                    result = solve_static(line, point, mesh=mesh, initial=self._last[i],
                                          tolerance=self.tolerance)
                except ConvergenceError:
                    if self._last[i] is None:
                        raise
                    result = solve_static(line, point, mesh=mesh, tolerance=self.tolerance)
            except ConfigError as exc:
                raise ConfigError(f"pose {np.round(pose, 6).tolist()}: {exc.field}",
                                  exc.value, exc.allowed) from None
            self._last[i] = result.positions
            results.append(result)
        return results

    def solve(self, pose=None) -> SystemResult:
        """Loads of the mooring on the vessel at ``pose`` (default the neutral pose)."""
        pose = self.system.neutral_pose if pose is None else check_pose(pose)
        return self._assemble(pose, self.line_results(pose))

    def _assemble(self, pose: np.ndarray, results: list[LineResult]) -> SystemResult:
        return system_result(self.system, self.meshes, pose, results)

    # ------------------------------------------------------------------ stiffness
    def line_stiffnesses(self, results: list[LineResult]) -> list[np.ndarray]:
        """Each solved line's fairlead stiffness (3, 3) [N/m] (:func:`fairlead_stiffness`)."""
        return [fairlead_stiffness(static_forces(line, mesh, r.positions).jacobian)
                for line, mesh, r in zip(self.system.lines, self.meshes, results)]

    def stiffness(self, pose=None) -> np.ndarray:
        """The analytic 6x6 stiffness ``K = -d(F, M)/d(pose)`` at ``pose`` [N/m, N/rad,
        N m/m, N m/rad]; forces and moments in global axes about the reference point, the
        angles those of the system's Euler sequence (see the module)."""
        pose = self.system.neutral_pose if pose is None else check_pose(pose)
        return self._stiffness(pose, self.line_results(pose))

    def _stiffness(self, pose: np.ndarray, results: list[LineResult]) -> np.ndarray:
        _, d_rot, _ = rotation_derivatives(pose[3:], self.system.euler_order, second=False)
        arms = body_points(pose, self.system.fairleads, self.system.euler_order) - pose[:3]
        out = np.zeros((6, 6))
        for b, arm, result, k3 in zip(self.system.fairleads, arms, results,
                                      self.line_stiffnesses(results)):
            t = np.einsum("kij,j->ik", d_rot, b)          # dp/dtheta (3, 3)
            arm_x = skew(arm)
            out[:3, :3] += k3
            out[:3, 3:] += k3 @ t
            out[3:, :3] += arm_x @ k3
            out[3:, 3:] += skew(result.fairlead_force) @ t + arm_x @ k3 @ t
        return out

    # ------------------------------------------------------------------ offsets
    def offset(self, force, moment=(0.0, 0.0, 0.0), *, dofs=HORIZONTAL_DOFS,
               hydrostatic=None, start=None, tolerance: float = 1e-6,
               max_iterations: int = 100) -> SystemResult:
        """Equilibrium pose of the vessel under a steady external load.

        Solves ``F_mooring(pose) + F_ext - C (pose - start) = 0`` for the degrees of
        freedom ``dofs``, the others held at ``start``, by Newton's method on the analytic
        stiffness, each step at most :data:`MAX_OFFSET_STEP` and halved while a line cannot
        reach or does not converge.

        Parameters
        ----------
        force, moment : array_like (3,)  [N], [N m]  external load on the vessel, global
            axes, the moment about the reference point (wind and current thrust).
        dofs : sequence of str  of :data:`DOFS`; default the horizontal ones (x, y, yaw),
            which a floater's hydrostatics do not restrain.
        hydrostatic : array_like (6, 6), optional  [SI]  a linear restoring matrix C of the
            hull (hydrostatics), added to the mooring's.
        start : array_like (6,), optional  [m, rad]  the pose the load is applied from
            (default the neutral pose).
        tolerance : float  converged when every residual force is at most ``tolerance``
            times the load scale (the external load plus the sum of fairlead tensions; a
            moment counts divided by the largest fairlead arm).

        Returns
        -------
        SystemResult  at the equilibrium pose.

        Raises
        ------
        ConfigError  on an unknown DOF or a load that is not three finite numbers.
        ConvergenceError  when no equilibrium is reached in ``max_iterations``.
        """
        external = np.concatenate([_vector3("force", force), _vector3("moment", moment)])
        free = _dof_indices(dofs)
        pose0 = self.system.neutral_pose.copy() if start is None else check_pose(start, "start")
        hull = np.zeros((6, 6)) if hydrostatic is None else _matrix6(hydrostatic)
        arm = max(1.0, float(np.max(np.linalg.norm(self.system.fairleads, axis=1))))
        scale_vec = np.array([1.0, 1.0, 1.0, arm, arm, arm])
        pose = pose0.copy()
        results = self.line_results(pose)
        for iteration in range(max_iterations + 1):
            state = self._assemble(pose, results)
            residual = (state.load + external - hull @ (pose - pose0))[free]
            load_scale = (np.linalg.norm(external[:3]) + np.linalg.norm(external[3:]) / arm
                          + sum(line.fairlead_tension for line in state.lines))
            worst = float(np.max(np.abs(residual / scale_vec[free])))
            if worst <= tolerance * max(load_scale, 1.0):
                return state
            if iteration == max_iterations:
                break
            stiffness = (self._stiffness(pose, results) + hull)[np.ix_(free, free)]
            step = np.linalg.solve(stiffness, residual)
            limits = np.array([MAX_OFFSET_STEP[0]] * 3 + [MAX_OFFSET_STEP[1]] * 3)[free]
            step *= min(1.0, float(np.min(limits / np.maximum(np.abs(step), 1e-300))))
            pose, results = self._trial(pose, free, step)
        raise ConvergenceError(
            f"offset of {self.system.name or 'the system'} did not converge in "
            f"{max_iterations} iterations: largest residual {worst * load_scale:.4g} N "
            f"at pose {np.round(pose, 6).tolist()}", iterations=max_iterations,
            residual=worst * load_scale)

    def _trial(self, pose: np.ndarray, free: list[int], step: np.ndarray):
        """The pose ``pose + step`` on ``free`` and its line solutions, the step halved
        (up to 20 times) while a fairlead is out of reach or a line does not converge."""
        for _ in range(20):
            trial = pose.copy()
            trial[free] += step
            try:
                return trial, self.line_results(trial)
            except (ConfigError, ConvergenceError):
                step = 0.5 * step
        trial = pose.copy()
        trial[free] += step
        return trial, self.line_results(trial)

    def offset_curve(self, distances, heading: float = 0.0) -> list[SystemResult]:
        """Loads at the neutral pose moved by each of ``distances`` [m] horizontally along
        ``heading`` [rad] from the x axis (a restoring-force curve); each pose's lines start
        from the previous pose's solution."""
        direction = np.array([np.cos(heading), np.sin(heading), 0.0, 0.0, 0.0, 0.0])
        return [self.solve(self.system.neutral_pose + float(d) * direction)
                for d in np.asarray(distances, dtype=float)]


def _vector3(name: str, value) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        arr = np.zeros(0)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ConfigError(name, value, "must be three finite numbers (SI units)")
    return arr


def _matrix6(value) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        arr = np.zeros(0)
    if arr.shape != (6, 6) or not np.all(np.isfinite(arr)):
        raise ConfigError("hydrostatic", value, "must be a 6x6 matrix of finite numbers (SI)")
    return arr


def _dof_indices(dofs) -> list[int]:
    names = list(dofs)
    bad = [name for name in names if name not in DOFS]
    if bad or not names or len(set(names)) != len(names):
        raise ConfigError("dofs", dofs, f"must be distinct names among {', '.join(DOFS)}")
    return sorted(DOFS.index(name) for name in names)


def solve_system(system: MooringSystem, pose=None, **options) -> SystemResult:
    """Loads of the mooring on the vessel at ``pose`` (a one-off :class:`SystemStatics`)."""
    return SystemStatics(system, **options).solve(pose)


def system_stiffness(system: MooringSystem, pose=None, **options) -> np.ndarray:
    """The 6x6 stiffness at ``pose`` (a one-off :class:`SystemStatics`)."""
    return SystemStatics(system, **options).stiffness(pose)


__all__ = ["DOFS", "HORIZONTAL_DOFS", "SystemStatics", "fairlead_stiffness", "solve_system",
           "system_stiffness"]
