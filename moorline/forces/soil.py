"""Soil resistance on the embedded chain (Eq. 8-12 and 18-25, Xiong et al. 2016).

The soil load of a segment is ``G = -E_tau D I tau + E_n D N_c I n`` (friction along the
segment toward the padeye, bearing along the upward normal), where

    I = integral of S_u over the embedded part of the segment's unstretched length,
    S_u = su0 + su_gradient * s,  s = depth below the mudline (Eq. 12).

For a segment wholly in the soil ``I = L S_u(midpoint)``, which is Eq. 22's
``A + 0.5 B (y13 + y23)``; for the segment that crosses the mudline ``I`` integrates only its
embedded part, so the soil load fades continuously to zero as a segment leaves the soil.
Half of ``G`` is lumped on each end node (Fig. 4).

Eq. 19 gives the bearing direction in the x-z plane only; its 3D form used here is the unit
vector of ``e_z - (e_z . tau) tau`` (upward, perpendicular to the segment, in the vertical
plane through it), normalised by ``sqrt(1 - tau_z**2 + VERTICAL_GUARD**2)`` so that it fades
smoothly to zero for a vertical segment, where the direction is undefined.

Dynamics (Eq. 30-31): friction and bearing oppose the segment's tangential and normal motion
with the same capacities. The sign switch at zero velocity is regularised in displacement
(an elastic-perfectly-plastic slider per segment, :func:`slider_soil_load`): the resistance
builds up elastically over ``soil.slip_distance`` and then slides at capacity. At rest it
keeps whatever load it carries, so a line started from its static equilibrium (where the
soil is fully mobilised, Eq. 18-19) stays there, as the paper's sign convention at V = 0
implies; a velocity regularisation such as tanh(v/v_ref) would let the soil force vanish at
rest and the chain creep.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..mesh import Mesh
from ..model import Soil
from . import NodalLoad, SegmentGeometry, lump_segment_force, lumped_blocks

#: Regularisation of the bearing direction near a vertical segment (see module docstring).
VERTICAL_GUARD = 0.05

E_Z = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class Embedment:
    """How deep each segment sits in the soil.

    Attributes (n_seg,)
    ----------
    fraction : embedded fraction of the segment's length (0 in water, 1 wholly in soil).
    strength : [Pa m] I, integral of S_u over the embedded unstretched length.
    dstrength_dz : (n_seg, 2) [Pa] dI/dz of the padeye-side and fairlead-side node.
    """

    fraction: np.ndarray
    strength: np.ndarray
    dstrength_dz: np.ndarray


def embedment(mesh: Mesh, soil: Soil | None, mudline: float, positions: np.ndarray) -> Embedment:
    """Embedded fraction and integrated shear strength of every segment.

    Without soil nothing is embedded: a line on a rigid seabed (:mod:`moorline.forces.seabed`)
    sinks into it only by the contact's penalty deflection and stays in the water, with its
    Morison loads.
    """
    depth = mudline - positions[:, 2]                       # s > 0 below the mudline
    if soil is None or not np.any(depth > 0.0):             # nothing in soil
        zeros = np.zeros(mesh.n_segments)
        return Embedment(zeros, zeros, np.zeros((mesh.n_segments, 2)))
    s_a, s_b = depth[:-1], depth[1:]
    hi, lo = np.maximum(s_a, s_b), np.minimum(s_a, s_b)
    crossing = (hi > 0.0) & (lo < 0.0)
    # 1/span on the crossing segments, 0 elsewhere, where the fraction is a constant 0 or 1
    inv_span = np.divide(1.0, hi - lo, out=np.zeros_like(hi), where=crossing)
    fraction = np.where(crossing, hi * inv_span, (lo >= 0.0).astype(float))
    k, L = soil.su_gradient, mesh.length
    hi_in, lo_in = np.maximum(hi, 0.0), np.maximum(lo, 0.0)
    mean_su = soil.su0 + 0.5 * k * (hi_in + lo_in)     # over the embedded part
    strength = L * fraction * mean_su
    # derivatives with respect to the depths of the deeper and shallower node
    d_hi = L * (-lo * inv_span**2 * mean_su + fraction * 0.5 * k * (hi > 0.0))
    d_lo = L * (hi * inv_span**2 * mean_su + fraction * 0.5 * k * (lo > 0.0))
    a_deeper = s_a >= s_b
    d_sa = np.where(a_deeper, d_hi, d_lo)
    d_sb = np.where(a_deeper, d_lo, d_hi)
    return Embedment(fraction, strength, -np.stack([d_sa, d_sb], axis=1))  # ds/dz = -1


def bearing_direction(tangent: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """3D form of Eq. 19 and its derivative with respect to tau.

    Returns
    -------
    n : ndarray (n_seg, 3)  ``(e_z - tau_z tau) / sqrt(1 - tau_z**2 + VERTICAL_GUARD**2)``
    dn_dtau : ndarray (n_seg, 3, 3)
    """
    tz = tangent[:, 2]
    u = E_Z - tz[:, None] * tangent
    r = np.sqrt(1.0 - tz**2 + VERTICAL_GUARD**2)
    n = u / r[:, None]
    du = -(tangent[:, :, None] * E_Z[None, None, :] + tz[:, None, None] * np.eye(3))
    dn = du / r[:, None, None] + (u * (tz / r**3)[:, None])[:, :, None] * E_Z[None, None, :]
    return n, dn


def capacities(mesh: Mesh, soil: Soil, emb: Embedment) -> tuple[np.ndarray, np.ndarray]:
    """Friction and bearing capacity of every segment in the dynamics [N] (Eq. 8-11, 30-31):
    ``E_tau D I`` and ``E_n D N_c I``, or ``E_n D I`` when ``soil.dynamic_bearing`` is
    "without-nc" (:attr:`~moorline.model.Soil.dynamic_bearing_factor`)."""
    friction = soil.e_tangential * mesh.diameter * emb.strength
    bearing = soil.e_normal * soil.dynamic_bearing_factor * mesh.diameter * emb.strength
    return friction, bearing


def _mobilised(capacity: np.ndarray, tension: np.ndarray):
    """``C tanh(T/C)`` and its derivatives with respect to C and T (0 where C = 0)."""
    has = capacity > 0
    ratio = tension / np.where(has, capacity, 1.0)
    th = np.where(has, np.tanh(ratio), 0.0)
    sech2 = np.where(has, 1.0 - th**2, 0.0)
    return capacity * th, th - ratio * sech2, sech2


def static_soil_load(mesh: Mesh, soil: Soil, emb: Embedment, geom: SegmentGeometry,
                     tension: np.ndarray, dtension: np.ndarray) -> tuple[np.ndarray, NodalLoad]:
    """Static soil resistance (Eq. 18-21) with its stiffness K_S (Eq. 23-25, in 3D).

    The bearing is the paper's fully mobilised ``E_n D N_c I`` along the upward normal. The
    friction toward the padeye is ``C tanh(T / C)``, with ``C = E_tau D I`` its capacity
    (Eq. 8) and ``T`` the segment tension: wherever the line pulls the segment through the
    soil with more than a few times the capacity this is the paper's fully mobilised friction
    (on the paper's line at x = 200 m, T/C is 40 or more: tanh = 1 to 1e-13); on slack
    embedded chain, which the line does not pull through the soil, it fades. Without the fade
    a slack embedded chain has no static equilibrium: the friction would have to compress it.

    Parameters
    ----------
    tension : ndarray (n_seg,)  [N]  segment tensions.
    dtension : ndarray (n_seg, 3)  [N/m]  dT/dy_b of every segment (= -dT/dy_a).

    Returns
    -------
    segment_force : ndarray (n_seg, 3)  [N]  G of every segment.
    load : NodalLoad
    """
    a = soil.e_tangential * mesh.diameter
    b = soil.e_normal * soil.nc * mesh.diameter
    tau = geom.tangent
    n, dn_dtau = bearing_direction(tau)
    friction, df_dcap, df_dt = _mobilised(a * emb.strength, tension)
    bearing = b * emb.strength
    segment_force = -friction[:, None] * tau + bearing[:, None] * n
    dtau_db = geom.projector / geom.length[:, None, None]
    d_dir = (-friction[:, None, None] * dtau_db
             + bearing[:, None, None] * np.einsum("nij,njk->nik", dn_dtau, dtau_db))
    d_strength = -(a * df_dcap)[:, None] * tau + b[:, None] * n
    d_tension = -df_dt[:, None] * tau
    outer = lambda u, v: u[:, :, None] * v[:, None, :]  # noqa: E731
    d_b = (outer(d_strength, emb.dstrength_dz[:, 1, None] * E_Z) + outer(d_tension, dtension)
           + d_dir)
    d_a = (outer(d_strength, emb.dstrength_dz[:, 0, None] * E_Z) - outer(d_tension, dtension)
           - d_dir)
    return segment_force, NodalLoad(lump_segment_force(segment_force),
                                    dfdy=lumped_blocks((d_a, d_b)))


def slider_soil_load(mesh: Mesh, soil: Soil, emb: Embedment, geom: SegmentGeometry,
                     committed: np.ndarray, displacement: np.ndarray
                     ) -> tuple[np.ndarray, NodalLoad]:
    """Dynamic soil resistance (Eq. 30-31) as an elastic-perfectly-plastic slider.

    Parameters
    ----------
    committed : ndarray (n_seg, 3)  [N]  segment soil force at the start of the step.
    displacement : ndarray (n_seg, 3)  [m]  midpoint displacement since the start of the step.

    Returns
    -------
    segment_force : ndarray (n_seg, 3)  [N]  return-mapped soil force (the new state).
    load : NodalLoad  with the consistent tangent of the return mapping (the dependence of
        the capacities on depth and direction is left out of the Jacobian).
    """
    cap_t, cap_n = capacities(mesh, soil, emb)
    k_t, k_n = cap_t / soil.slip_distance, cap_n / soil.slip_distance
    tau = geom.tangent
    proj = geom.projector
    trial_t = np.einsum("ij,ij->i", committed - k_t[:, None] * displacement, tau)
    trial_n = np.einsum("nij,nj->ni", proj, committed - k_n[:, None] * displacement)
    f_t = np.clip(trial_t, -cap_t, cap_t)
    norm_n = np.sqrt(np.einsum("ij,ij->i", trial_n, trial_n))
    sliding_n = norm_n > cap_n
    scale_n = np.where(sliding_n, cap_n / np.where(norm_n > 0, norm_n, 1.0), 1.0)
    segment_force = f_t[:, None] * tau + scale_n[:, None] * trial_n
    stick_t = (np.abs(trial_t) < cap_t).astype(float)
    tt = geom.tangent_outer
    unit_n = trial_n / np.where(norm_n > 0, norm_n, 1.0)[:, None]
    radial = np.where(sliding_n[:, None, None], unit_n[:, :, None] * unit_n[:, None, :], 0.0)
    d_mid = -(stick_t * k_t)[:, None, None] * tt - (scale_n * k_n)[:, None, None] * (proj - radial)
    half = 0.5 * d_mid                                         # dm/dy_a = dm/dy_b = I/2
    return segment_force, NodalLoad(lump_segment_force(segment_force),
                                    dfdy=lumped_blocks((half, half)))
