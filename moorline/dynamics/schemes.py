"""Time-integration schemes: Newmark-beta (Eq. 27, the paper's) and generalised-alpha.

Both are written as the generalised-alpha family of Chung & Hulbert (1993): the equation of
motion is enforced at ``t_(n+1-alpha_f)`` for the loads and ``t_(n+1-alpha_m)`` for the
inertia, with Newmark's update (Eq. 27)

    a_(n+1) = (y_(n+1) - y_n - dt v_n) / (beta dt^2) - (1/(2 beta) - 1) a_n
    v_(n+1) = v_n + dt ((1 - gamma) a_n + gamma a_(n+1)).

Newmark-beta is ``alpha_m = alpha_f = 0``; average acceleration (the default) has
beta = 1/4, gamma = 1/2: second order, unconditionally stable, no numerical damping.
Generalised-alpha with spectral radius ``rho_inf`` < 1 damps the spurious high-frequency
axial modes while staying second order.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..errors import ConfigError


@dataclass(frozen=True)
class Scheme:
    """Parameters of one member of the generalised-alpha family."""

    name: str
    alpha_m: float
    alpha_f: float
    beta: float
    gamma: float


def newmark(beta: float = 0.25, gamma: float = 0.5) -> Scheme:
    """Newmark-beta (Eq. 27; the paper's alpha is gamma here)."""
    if not (0.0 < beta <= 0.5):
        raise ConfigError("beta", beta, "must be in (0, 0.5]")
    if not (0.5 <= gamma <= 1.0):
        raise ConfigError("gamma", gamma, "must be in [0.5, 1]")
    return Scheme("newmark", 0.0, 0.0, beta, gamma)


def generalized_alpha(rho_inf: float) -> Scheme:
    """Generalised-alpha with high-frequency spectral radius ``rho_inf`` in [0, 1]."""
    if not (0.0 <= rho_inf <= 1.0):
        raise ConfigError("rho_inf", rho_inf, "must be in [0, 1]")
    alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0)
    alpha_f = rho_inf / (rho_inf + 1.0)
    gamma = 0.5 - alpha_m + alpha_f
    return Scheme("generalized-alpha", alpha_m, alpha_f, 0.25 * (1.0 - alpha_m + alpha_f) ** 2,
                  gamma)


#: Scheme builders by name, each taking the spectral radius (ignored by Newmark).
SCHEMES = {"newmark": lambda rho_inf: newmark(), "generalized-alpha": generalized_alpha}


def make_scheme(name: str, rho_inf: float = 1.0) -> Scheme:
    """The scheme called ``name``: "newmark" (average acceleration) or "generalized-alpha"."""
    if name not in SCHEMES:
        raise ConfigError("scheme", name, f"must be one of {sorted(SCHEMES)}")
    return SCHEMES[name](rho_inf)
