"""A line packed into the flat arrays the compiled kernels take."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..mesh import Mesh
from ..model import LineModel
from . import layout as K


def kernel_array(a) -> np.ndarray:
    """``a`` as the kernels take arrays: C-contiguous float64 and writeable (numba types a
    read-only array, as an immutable model's, apart, and would compile the kernels again
    for it); copied only where needed."""
    a = np.ascontiguousarray(a, dtype=float)
    return a if a.flags.writeable else a.copy()


@dataclass(frozen=True)
class KernelLine:
    """The mesh, environment, soil and seabed of one line as contiguous float arrays.

    Attributes
    ----------
    seg : (n_seg, 8)  per segment: L [m], EA [N], D [m], C_dn, C_dt, C_an, C_at, c [N s].
    node : (n_nodes, 3)  per node, lumped: wet weight [N], contact area D L [m^2], dry
        mass [kg].
    par : (16,)  scalars (water density, mudline, soil, seabed, flags; see kernels.layout).
    cz, cvel : (m,), (m, 3)  the current profile (heights [m], velocities [m/s]).
    """

    seg: np.ndarray
    node: np.ndarray
    par: np.ndarray
    cz: np.ndarray
    cvel: np.ndarray

    @classmethod
    def of(cls, model: LineModel, mesh: Mesh) -> "KernelLine":
        seg = kernel_array(np.column_stack([
            mesh.length, mesh.axial_stiffness, mesh.diameter, mesh.cdn, mesh.cdt, mesh.can,
            mesh.cat, mesh.axial_damping]))
        node = kernel_array(np.column_stack([
            mesh.lumped(mesh.weight * mesh.length), mesh.lumped(mesh.diameter * mesh.length),
            mesh.lumped(mesh.dry_mass * mesh.length)]))
        env, soil, bed = model.environment, model.soil, model.seabed
        par = np.zeros(K.N_PAR)
        par[K.RHO] = env.water_density
        par[K.MUDLINE] = env.mudline
        par[K.BED_K], par[K.BED_C] = bed.stiffness, bed.damping
        par[K.HEAVIEST] = mesh.heaviest_segment_weight
        par[K.DAMPED] = float(mesh.damped)
        par[K.HAS_CAT] = float(mesh.cat.any())
        if soil is not None:
            par[K.HAS_SOIL] = 1.0
            par[K.SU0], par[K.SU_K], par[K.NC] = soil.su0, soil.su_gradient, soil.nc
            par[K.E_T], par[K.E_N], par[K.SLIP] = soil.e_tangential, soil.e_normal, \
                soil.slip_distance
            par[K.NC_DYNAMIC] = soil.dynamic_bearing_factor
        if env.current is not None:
            par[K.HAS_CURRENT] = 1.0
            cz = kernel_array(env.current.z)
            cvel = kernel_array(env.current.velocity)
        else:
            cz, cvel = np.zeros(1), np.zeros((1, 3))
        return cls(seg, node, par, cz, cvel)
