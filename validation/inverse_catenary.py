"""Table 1 of the paper: the embedded chain against the inverse catenary of Neubecker &
Randolph (1995), Eq. 32-33, re-derived (the printed Eq. 33 is garbled; docs/reference.md,
"Validation targets"). Used by tests/test_statics_validation.py and validation/paper.py."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq

from moorline import Environment, LineModel, Section, Soil, solve_static

#: The embedded chain of the check: padeye depth H [m] and chain diameter [m] (Table 2).
DEPTH, DIAMETER = 10.0, 0.147
#: The paper's clay (Section 5), without friction (the analytic solution has none).
SOIL = Soil(su0=0.0, su_gradient=1450.0, nc=7.6, e_tangential=0.0, e_normal=2.5)


def inverse_catenary(t_star: float, theta0: float):
    """Embedded chain profile of Neubecker & Randolph (1995) re-derived.

    Assumptions: weightless chain, no friction, so the tension T is constant along the
    embedded length; bearing per unit length growing linearly with depth, ``Q = k' z``
    with ``k' = E_n D N_c k`` (Eq. 32). With s the arc length from the mudline downward and
    theta the angle below the horizontal, the normal balance is ``T dtheta/ds = Q``. With
    ``dz/ds = sin theta``: ``T sin(theta) dtheta = k' z dz``, so
    ``cos(theta) = cos(theta0) - z*^2 / (2 T*)`` in ``z* = z/H``, ``T* = T/(k' H^2)``
    (Eq. 33's T* = T_a/(H Q_a), Q_a = k'H), and ``dx*/dz* = cot(theta)``. Eq. 33 is the
    small-angle form of this.

    Returns
    -------
    x_of, arc_of : callable  ``x*(z*)``, the horizontal distance from the mudline point
        toward the padeye, and the arc length / H, from the mudline down to ``z*``.
    """
    cos_t = lambda z: np.cos(theta0) - z**2 / (2 * t_star)  # noqa: E731
    cot = lambda z: cos_t(z) / np.sqrt(1 - cos_t(z) ** 2)  # noqa: E731
    x_of = lambda z: quad(cot, 0.0, z, limit=200)[0]  # noqa: E731
    arc_of = lambda z: quad(lambda q: 1 / np.sqrt(1 - cos_t(q) ** 2), 0.0, z,  # noqa: E731
                            limit=200)[0]
    return x_of, arc_of


@dataclass(frozen=True)
class EmbeddedProfile:
    """moorline's embedded chain for one (T*, theta0) against the analytic profile.

    Attributes
    ----------
    t_star, theta_deg : the model's own T* and angle at the mudline [deg].
    z_star, x_model, x_exact : ndarray  node depths / H and x* of the model and the analytic
        curve at them.
    deviation : float  max |x*_model - x*_exact|.
    """

    t_star: float
    theta_deg: float
    z_star: np.ndarray
    x_model: np.ndarray
    x_exact: np.ndarray

    @property
    def deviation(self) -> float:
        return float(np.max(np.abs(self.x_model - self.x_exact)))


def pulled_embedded_chain(length, n_elements, x_mud, theta0, tension, soil, d) -> LineModel:
    """A weightless, stiff chain (EA 1e11 N) from a padeye 10 m below the mudline (300 m water),
    cut into ``n_elements``, pulled through the mudline with ``tension`` [N] at ``theta0``
    [rad] by a weightless soft spring (100 m, EA 10 T) whose far end is placed so that it
    pulls that way where the chain meets the mudline, ``x_mud`` [m] from the padeye."""
    spring = 100.0
    reach = spring * (1 + 0.1)
    fairlead = [x_mud + reach * np.cos(theta0), 0.0, -300.0 + reach * np.sin(theta0)]
    sections = [Section(length=length, diameter=d, axial_stiffness=1e11, wet_mass=0.0,
                        segment_length=length / n_elements * (1 + 1e-9)),
                Section(length=spring, diameter=d, axial_stiffness=10 * tension, wet_mass=0.0,
                        segment_length=spring)]
    return LineModel(sections, anchor=[0, 0, -300.0 - DEPTH], fairlead=fairlead,
                     environment=Environment(water_depth=300.0), soil=soil)


def embedded_profile(t_star: float, theta_deg: float, n_elements: int) -> EmbeddedProfile:
    """Solve the embedded chain of Table 1 with ``n_elements`` elements.

    Model: the embedded chain (padeye at depth H = 10 m, length from the analytic curve,
    weightless, no friction, EA = 1e11 N: strain < 1e-4, inextensible as the analytic
    solution) pulled through the mudline by a weightless soft spring (100 m, EA = 10 T) whose
    far end is placed so that it pulls with T at theta0: with both ends of a stiff chain held
    instead, T* would hang on the chain length to within its extreme sensitivity. The
    profile's x* is measured from the model's own mudline crossing (the TDP).
    """
    k_line = SOIL.e_normal * DIAMETER * SOIL.nc * SOIL.su_gradient
    tension = t_star * k_line * DEPTH**2
    theta0 = np.radians(theta_deg)
    x_of, arc_of = inverse_catenary(t_star, theta0)
    length, x_mud = DEPTH * arc_of(1.0), DEPTH * x_of(1.0)
    model = pulled_embedded_chain(length, n_elements, x_mud, theta0, tension, SOIL, DIAMETER)
    fairlead = model.fairlead
    # start Newton on the analytic curve (a weightless line has no catenary to start from)
    arc = np.linspace(length, 0.0, n_elements + 1) / DEPTH
    z_start = np.array([brentq(lambda z: arc_of(z) - a, 0.0, 1.0) if 0 < a < arc[0] else
                        float(a >= arc[0]) for a in arc])
    start = np.column_stack([x_mud - DEPTH * np.array([x_of(z) for z in z_start]),
                             np.zeros(n_elements + 1), -300.0 - DEPTH * z_start])
    res = solve_static(model, initial=np.vstack([start, fairlead]))
    chain = slice(0, n_elements + 1)
    pull = res.positions[n_elements + 1] - res.positions[n_elements]
    z_star = np.clip((-300.0 - res.positions[chain, 2]) / DEPTH, 0.0, None)
    return EmbeddedProfile(
        t_star=float(res.segment_tension[:n_elements].mean() / (k_line * DEPTH**2)),
        theta_deg=float(np.degrees(np.arctan2(pull[2], pull[0]))),
        z_star=z_star, x_model=(res.tdp_position[0] - res.positions[chain, 0]) / DEPTH,
        x_exact=np.array([x_of(z) for z in z_star]))
