"""Initial node positions for the static solver: an inextensible catenary.

A uniform inextensible catenary in the vertical plane through the padeye and the fairlead,
with a frictionless seabed at the padeye level, estimates the fairlead tension; the discrete
elastic line with the sections' own weights is then shot from the padeye onto the fairlead.
Newton-Raphson corrects for the soil, the seabed contact and the current.
"""
from __future__ import annotations

from dataclasses import fields

import numpy as np
from scipy.optimize import brentq, root

from .mesh import Mesh
from .model import LineModel

#: Strain of the straight embedded riser of a slack guess (taut, so that it has stiffness).
RISER_STRAIN = 1e-4


def _suspended_parameter(span: float, rise: float, length: float) -> float:
    """Catenary parameter a = H/w of a fully suspended line (L^2 - Z^2 = (2a sinh(X/2a))^2)."""
    target = np.sqrt(length**2 - rise**2)

    def gap(log_a: float) -> float:
        a = np.exp(log_a)
        arg = span / (2.0 * a)
        return (np.log(a) + arg + np.log1p(-np.exp(-2 * arg)) if arg > 30
                else np.log(2.0 * a * np.sinh(arg))) - np.log(target)

    return float(np.exp(brentq(gap, np.log(span) - 12.0, np.log(span) + 40.0, xtol=1e-12)))


def catenary_profile(span: float, rise: float, length: float,
                     arc: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Coordinates of the points at ``arc`` from the anchor, and the tension there divided
    by the weight per length [m] (zero on a straight chord).

    Anchor at (0, 0), fairlead at (span, rise), seabed at height 0 (when rise > 0).
    """
    chord = np.hypot(span, rise)
    if length <= chord or span < 1e-9:
        frac = arc / length
        return frac * span, frac * rise, np.zeros_like(arc)
    a = _suspended_parameter(span, rise, length)
    x0 = span / 2.0 - a * np.arcsinh(rise / (2.0 * a * np.sinh(span / (2.0 * a))))
    if x0 <= 0.0 or rise <= 0.0:                      # fully suspended, vertex left of anchor
        s = a * np.sinh(-x0 / a) + arc
        x = x0 + a * np.arcsinh(s / a)
        return x, a * (np.cosh((x - x0) / a) - np.cosh(x0 / a)), np.hypot(a, s)

    def gap(suspended: float) -> float:
        a_s = (suspended**2 - rise**2) / (2.0 * rise)
        return length - suspended + a_s * np.arcsinh(suspended / a_s) - span

    lo = rise * (1 + 1e-9)
    if gap(lo) >= 0.0:                                 # longer than an L: slack on the bed
        suspended = lo
    else:
        suspended = brentq(gap, lo, length) if gap(length) > 0.0 else length
    a_s = (suspended**2 - rise**2) / (2.0 * rise)
    lying = length - suspended
    u = np.clip(arc - lying, 0.0, None)
    x = np.where(arc <= lying, arc * min(1.0, span / max(lying, 1e-12)),
                 lying + a_s * np.arcsinh(u / a_s))
    z = a_s * (np.sqrt(1.0 + (u / a_s) ** 2) - 1.0)
    return x, z, np.hypot(a_s, u)


def shoot(mesh: Mesh, anchor: np.ndarray, first_tension: np.ndarray) -> np.ndarray:
    """March the discrete line up from the padeye given the first segment's tension vector.

    Node balance ``t_i = t_(i-1) + W_i e_z`` (weight only; a frictionless seabed at the padeye
    level carries the nodes whose tension would point downward), each segment along its
    tension with the elastic length ``L (1 + |t| / EA)``. Returns the node positions.
    """
    node_weight = mesh.lumped(mesh.weight * mesh.length)
    cum = np.concatenate([[0.0], np.cumsum(node_weight[1:-1])])
    t = np.empty((mesh.n_segments, 3))
    t[:, :2] = first_tension[:2]
    t[:, 2] = np.maximum(first_tension[2] + cum, 0.0)
    mag = np.linalg.norm(t, axis=1)
    unit = t / np.where(mag > 0, mag, 1.0)[:, None]
    steps = unit * (mesh.length * (1.0 + mag / mesh.axial_stiffness))[:, None]
    return np.vstack([anchor, anchor + np.cumsum(steps, axis=0)])


def _shooting(mesh: Mesh, anchor: np.ndarray, fairlead: np.ndarray,
              top_tension: np.ndarray) -> np.ndarray | None:
    """Positions of the weight-only discrete line through both ends, shot from the padeye on
    the first segment's tension (started from the catenary's ``top_tension``); None when the
    shot does not close on the fairlead."""
    scale = max(float(np.sum(np.abs(mesh.weight * mesh.length))), float(np.linalg.norm(top_tension)), 1.0)
    start = top_tension.copy()
    start[2] -= float(np.sum(mesh.lumped(mesh.weight * mesh.length)[1:-1]))

    def miss(p: np.ndarray) -> np.ndarray:
        return shoot(mesh, anchor, p * scale)[-1] - fairlead

    sol = root(miss, start / scale, method="hybr", options={"xtol": 1e-13})
    if not np.all(np.isfinite(sol.x)) or np.max(np.abs(miss(sol.x))) > 1e-6 * float(np.max(mesh.length)):
        return None
    return shoot(mesh, anchor, sol.x * scale)


def initial_positions(model: LineModel, mesh: Mesh, fairlead: np.ndarray) -> np.ndarray:
    """Node positions (n_nodes, 3) from the padeye to ``fairlead`` to start Newton from.

    First the uniform catenary (mean weight, inextensible; a straight chord where the line
    is too short to sag) gives the tension at the fairlead; from it the discrete elastic line
    with the sections' own weights is shot from the padeye onto the fairlead
    (:func:`shoot`). A slack line on an embedded padeye starts with its embedded part
    hanging straight up to the mudline (a slack chain cuts down to its padeye), the rest
    shot from there. Where the shot does not close, the catenary itself is returned, its
    segments stretched by its own tension so that none starts slack.
    """
    anchor = model.anchor.copy()
    chord = float(np.linalg.norm(fairlead - anchor))
    buried = max(0.0, model.environment.mudline - anchor[2])
    arc = mesh.arc_length
    if buried > 0.0 and arc[-1] > chord:
        rise = buried - _sinking_depth(model, mesh, buried)
        first = min(max(int(np.searchsorted(arc, rise)), 1), mesh.n_segments - 1)
        riser_length = arc[first] * (1.0 + RISER_STRAIN)
        direction = _plane(anchor, fairlead)[1]
        rise = min(rise, riser_length)
        top = anchor + np.sqrt(riser_length**2 - rise**2) * direction + np.array([0, 0, rise])
        riser = anchor + np.outer(arc[:first + 1] / arc[first], top - anchor)
        return np.vstack([riser[:-1], _free_line(_sub_mesh(mesh, first), top, fairlead)])
    return _free_line(mesh, anchor, fairlead)


def _plane(anchor: np.ndarray, fairlead: np.ndarray) -> tuple[float, np.ndarray]:
    """Horizontal span [m] and horizontal unit vector from the anchor to the fairlead (x for a
    vertical line)."""
    horizontal = fairlead[:2] - anchor[:2]
    span = float(np.linalg.norm(horizontal))
    return span, np.append(horizontal / span if span > 1e-9 else np.array([1.0, 0.0]), 0.0)


def _sinking_depth(model: LineModel, mesh: Mesh, buried: float) -> float:
    """Depth at which the soil's bearing carries the first section's weight lying flat."""
    soil = model.soil
    per_strength = soil.e_normal * soil.nc * mesh.diameter[0]
    excess = mesh.weight[0] / per_strength - soil.su0 if per_strength > 0 else np.inf
    if excess <= 0.0:
        return 0.0
    return min(buried, excess / soil.su_gradient) if soil.su_gradient > 0 else buried


def _sub_mesh(mesh: Mesh, first: int) -> Mesh:
    """The segments ``first:`` of ``mesh``."""
    return Mesh(**{f.name: getattr(mesh, f.name)[first:] for f in fields(mesh)})


def _free_line(mesh: Mesh, anchor: np.ndarray, fairlead: np.ndarray) -> np.ndarray:
    """The catenary-then-shooting guess of :func:`initial_positions` for one free span."""
    unstretched = mesh.arc_length
    span, direction = _plane(anchor, fairlead)
    rise = float(fairlead[2] - anchor[2])
    chord = float(np.hypot(span, rise))
    weight = float(np.sum(mesh.weight * mesh.length) / unstretched[-1])
    if unstretched[-1] < chord:               # taut: uniform tension stretches it to the chord
        tension = (chord - unstretched[-1]) / float(np.sum(mesh.length / mesh.axial_stiffness))
        strain = tension / mesh.axial_stiffness
        top = tension * (fairlead - anchor) / chord
        top[2] += 0.5 * weight * unstretched[-1]
    else:                                     # slack: the catenary's tension at mid-segment
        mid = 0.5 * (unstretched[:-1] + unstretched[1:])
        x, z, t_over_w = catenary_profile(span, rise, unstretched[-1],
                                          np.append(mid, unstretched[-1]))
        strain = abs(weight) * t_over_w[:-1] / mesh.axial_stiffness
        slope = np.array([x[-1] - x[-2], z[-1] - z[-2]])
        slope /= np.linalg.norm(slope)
        top = abs(weight) * t_over_w[-1] * (slope[0] * direction + slope[1] * np.array([0, 0, 1.0]))
    shot = _shooting(mesh, anchor, fairlead, top)
    if shot is not None:
        shot[-1] = fairlead
        return shot
    arc = np.concatenate([[0.0], np.cumsum(mesh.length * (1.0 + strain))])
    x, z, _ = catenary_profile(span, rise, arc[-1], arc)
    positions = anchor + x[:, None] * direction + z[:, None] * np.array([0.0, 0.0, 1.0])
    positions[-1] = fairlead
    return positions
