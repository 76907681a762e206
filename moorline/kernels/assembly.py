"""The force assembler on the compiled kernels: :class:`CompiledLineForces` gives the same
:class:`~moorline.forces.assembly.StaticForces` and
:class:`~moorline.forces.assembly.DynamicForces` as the numpy reference
:class:`~moorline.forces.assembly.LineForces` (a steady current only: other fluid
kinematics run on the reference)."""
from __future__ import annotations

import numpy as np

from ..banded import BlockTridiagonal
from ..forces import NodalLoad, SegmentGeometry
from ..forces.assembly import DynamicForces, LineForces, StaticForces
from ..forces.fluid import FluidKinematics, SteadyCurrent
from ..forces.soil import Embedment
from ..mesh import Mesh
from ..model import LineModel
from . import resolve_backend
from .line import KernelLine, kernel_array

#: Names of the rows of the kernels' ``effect`` array.
EFFECTS = ("tension", "weight", "drag", "soil", "seabed")


def line_forces(model: LineModel, mesh: Mesh, backend: str = "auto",
                kinematics: FluidKinematics | None = None) -> LineForces:
    """The force assembler of ``backend`` ("auto", "numba", "numpy")."""
    steady = kinematics is None or isinstance(kinematics, SteadyCurrent)
    if resolve_backend(backend) == "numba" and steady:
        return CompiledLineForces(model, mesh, kinematics)
    return LineForces(model, mesh, kinematics)


class CompiledLineForces(LineForces):
    """:class:`LineForces` evaluated by :mod:`moorline.kernels.loads`.

    Attributes
    ----------
    line : KernelLine  the packed arrays the kernels take.
    """

    def __init__(self, model: LineModel, mesh: Mesh,
                 kinematics: FluidKinematics | None = None):
        super().__init__(model, mesh, kinematics)
        self.line = KernelLine.of(model, mesh)

    def _buffers(self):
        n_seg = self.mesh.n_segments
        n = n_seg + 1
        return dict(delta=np.empty((n_seg, 3)), length=np.empty(n_seg),
                    tau=np.empty((n_seg, 3)), fraction=np.empty(n_seg),
                    strength=np.empty(n_seg), dstrength=np.empty((n_seg, 2)),
                    tension=np.empty(n_seg), effect=np.empty((5, n, 3)),
                    force=np.empty((n, 3)))

    def static(self, positions: np.ndarray, time: float = 0.0) -> StaticForces:
        from .loads import static_loads
        ln, b = self.line, self._buffers()
        n = self.mesh.n_nodes
        jac = BlockTridiagonal.zeros(n)
        soil = np.empty((n - 1, 3))
        y = kernel_array(positions)
        static_loads(y, ln.seg, ln.node, ln.par, ln.cz, ln.cvel, b["delta"], b["length"],
                     b["tau"], b["fraction"], b["strength"], b["dstrength"], b["tension"],
                     b["effect"], b["force"], jac.diag, jac.upper, jac.lower, soil)
        present = ["tension", "weight",
                   "soil" if self.model.soil is not None else "seabed"]
        names = dict(zip(EFFECTS, b["effect"]))
        names["current"] = names.pop("drag")
        if self.model.environment.current is not None:
            present.append("current")
        loads = {name: NodalLoad(names[name]) for name in present}
        return StaticForces(b["tension"], _embedment(b), soil if self.model.soil else None,
                            loads, b["force"], jac)

    def dynamic(self, positions: np.ndarray, velocities: np.ndarray,
                soil_committed: np.ndarray | None, soil_displacement: np.ndarray | None,
                time: float = 0.0) -> DynamicForces:
        from .loads import dynamic_loads
        ln, b = self.line, self._buffers()
        n = self.mesh.n_nodes
        dfdy, dfdv = BlockTridiagonal.zeros(n), BlockTridiagonal.zeros(n)
        mass = np.empty((n, 3, 3))
        soil = np.empty((n - 1, 3))
        zero = np.zeros((n - 1, 3))
        committed = zero if soil_committed is None else kernel_array(soil_committed)
        moved = zero if soil_displacement is None else kernel_array(soil_displacement)
        dynamic_loads(kernel_array(positions), kernel_array(velocities), committed, moved,
                      ln.seg, ln.node, ln.par, ln.cz, ln.cvel, b["delta"], b["length"],
                      b["tau"], b["fraction"], b["strength"], b["dstrength"], b["tension"],
                      b["effect"], b["force"], dfdy.diag, dfdy.upper, dfdy.lower, dfdv.diag,
                      dfdv.upper, dfdv.lower, mass, soil)
        by_effect = dict(zip(EFFECTS, b["effect"]))
        by_effect["froude_krylov"] = np.zeros((n, 3))
        del by_effect["seabed" if self.model.soil is not None else "soil"]
        geom = SegmentGeometry(b["delta"], b["length"], b["tau"])
        return DynamicForces(b["force"], dfdy, dfdv, mass, b["tension"],
                             soil if self.model.soil is not None else None, _embedment(b),
                             geom, by_effect)


def _embedment(b: dict) -> Embedment:
    return Embedment(b["fraction"], b["strength"], b["dstrength"])


def compiled_solver(jacobian: BlockTridiagonal):
    """The compiled counterpart of :func:`moorline.banded.banded_solver`: J factorised over
    the interior nodes once (block LU, :mod:`moorline.kernels.lu`); ``solve(rhs)`` for rhs
    of shape (n_nodes - 2, 3).

    Raises
    ------
    numpy.linalg.LinAlgError  if J is singular (a zero pivot).
    """
    from .lu import factor, solve
    m = len(jacobian.diag) - 2
    lu, piv, w = np.empty((m, 3, 3)), np.empty((m, 3), dtype=np.int64), np.empty((m, 3, 3))
    lower = kernel_array(jacobian.lower)
    if not factor(kernel_array(jacobian.diag), kernel_array(jacobian.upper), lower, lu, piv,
                  w):
        raise np.linalg.LinAlgError("singular Jacobian (a zero pivot in the block LU)")

    def apply(rhs: np.ndarray) -> np.ndarray:
        x = np.empty((m, 3))
        solve(lower, lu, piv, w, kernel_array(rhs).reshape(m, 3), x)
        return x

    return apply
