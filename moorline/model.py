"""The line model: sections, environment, soil, seabed and end points.

All quantities are SI (N, m, s, kg, Pa). The global frame has z = 0 at the still water
level, z up, and the mudline at z = -water_depth (REFERENCE.md section 3). Every dataclass
validates itself on construction and raises :class:`~moorline.errors.ConfigError` naming
the field, its value and the allowed range.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .errors import ConfigError

#: Largest mean strain of the chord (straight line from padeye to fairlead) accepted by the
#: configuration check; beyond it the fairlead is out of the line's reach.
MAX_CHORD_STRAIN = 0.10

#: Default seabed contact stiffness per unit penetration and unit contact area [Pa/m]
#: (MoorDyn's default kBot).
DEFAULT_SEABED_STIFFNESS = 3.0e6

#: Default seabed contact damping per unit penetration rate and unit area [Pa s/m]
#: (MoorDyn's default cBot).
DEFAULT_SEABED_DAMPING = 3.0e5


def _finite(name: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(name, value, "must be a finite number")
    return float(value)


def _positive(name: str, value: float, *, allow_zero: bool = False) -> float:
    value = _finite(name, value)
    if value < 0 or (value == 0 and not allow_zero):
        raise ConfigError(name, value, "must be >= 0" if allow_zero else "must be > 0")
    return float(value)


def _point(name: str, value) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(name, value, "must be three numbers [x, y, z] in m") from None
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ConfigError(name, value, "must be three finite numbers [x, y, z] in m")
    return arr


@dataclass
class Section:
    """A uniform length of line (Table 2 of the paper gives three).

    Give exactly one of ``dry_mass`` and ``wet_mass``; the other follows from the
    volume-equivalent ``diameter``: ``dry_mass = wet_mass + rho_w * pi * D**2 / 4``.

    Attributes
    ----------
    length : float  [m]  unstretched length.
    diameter : float  [m]  volume-equivalent (hydrodynamic) diameter D.
    axial_stiffness : float  [N]  EA.
    dry_mass, wet_mass : float  [kg/m]  mass in air; submerged weight per length / g.
    cdn, cdt : float  normal and tangential drag coefficients (Eq. 5).
    can, cat : float  normal and tangential added-mass coefficients (Eq. 6-7).
    segment_length : float  [m]  longest segment used to mesh this section.
    axial_damping : float  [N s]  structural damping c (tension c * strain rate), default 0.
    name : str  label used in tables.
    """

    length: float
    diameter: float
    axial_stiffness: float
    dry_mass: float | None = None
    wet_mass: float | None = None
    cdn: float = 1.2
    cdt: float = 0.0
    can: float = 1.0
    cat: float = 0.0
    segment_length: float = 10.0
    axial_damping: float = 0.0
    name: str = ""

    def validate(self, where: str, water_density: float) -> None:
        """Check every field; fill in the missing mass from the displaced volume."""
        self.length = _positive(f"{where}.length", self.length)
        self.diameter = _positive(f"{where}.diameter", self.diameter)
        self.axial_stiffness = _positive(f"{where}.axial_stiffness", self.axial_stiffness)
        for name in ("cdn", "cdt", "can", "cat", "axial_damping"):
            setattr(self, name, _positive(f"{where}.{name}", getattr(self, name), allow_zero=True))
        self.segment_length = _positive(f"{where}.segment_length", self.segment_length)
        displaced = water_density * math.pi * self.diameter**2 / 4.0
        if (self.dry_mass is None) == (self.wet_mass is None):
            raise ConfigError(f"{where}.dry_mass", self.dry_mass,
                              "give exactly one of dry_mass and wet_mass [kg/m]")
        if self.dry_mass is not None:
            self.dry_mass = _positive(f"{where}.dry_mass", self.dry_mass)
            self.wet_mass = self.dry_mass - displaced
        else:
            self.wet_mass = _finite(f"{where}.wet_mass", self.wet_mass)
            self.dry_mass = self.wet_mass + displaced
            if self.dry_mass <= 0:
                raise ConfigError(f"{where}.wet_mass", self.wet_mass,
                                  f"must be > {-displaced:.6g} kg/m (dry mass would be <= 0)")


@dataclass
class Current:
    """A steady current profile, linearly interpolated in depth.

    Attributes
    ----------
    z : ndarray  [m]  increasing depths of the profile points (global frame).
    velocity : ndarray (n, 3)  [m/s]  current velocity at those points (w = 0).
    """

    z: np.ndarray
    velocity: np.ndarray

    def at(self, z: np.ndarray) -> np.ndarray:
        """Current velocity at heights ``z`` [m], shape ``z.shape + (3,)`` [m/s]."""
        return np.stack([np.interp(z, self.z, self.velocity[:, k]) for k in range(3)], axis=-1)


@dataclass
class Environment:
    """Water and gravity. The mudline is at z = -water_depth."""

    water_depth: float
    water_density: float = 1025.0
    gravity: float = 9.80665
    current: Current | None = None

    def validate(self) -> None:
        self.water_depth = _positive("environment.water_depth", self.water_depth)
        self.water_density = _positive("environment.water_density", self.water_density)
        self.gravity = _positive("environment.gravity", self.gravity)

    @property
    def mudline(self) -> float:
        """Height of the mudline [m]."""
        return -self.water_depth


@dataclass
class Soil:
    """Clay soil carrying the embedded chain (Eq. 8-12, Degenkamp & Dutta 1989).

    Undrained shear strength ``S_u = su0 + su_gradient * s`` with ``s`` the depth below the
    mudline.

    Attributes
    ----------
    su0 : float  [Pa]  S_u at the mudline.
    su_gradient : float  [Pa/m]  k, growth of S_u with depth.
    nc : float  bearing capacity factor N_c (Eq. 11).
    e_tangential : float  E_tau, effective width multiplier for friction (Eq. 8).
    e_normal : float  E_n, effective width multiplier for bearing (Eq. 9).
    slip_distance : float  [m]  elastic displacement over which the dynamic soil resistance
        builds up to its capacity (the regularisation of Eq. 30-31, see forces.soil).
    """

    su0: float = 0.0
    su_gradient: float = 1450.0
    nc: float = 7.6
    e_tangential: float = 8.0
    e_normal: float = 2.5
    slip_distance: float = 0.01

    def validate(self) -> None:
        for name in ("su0", "su_gradient", "nc", "e_tangential", "e_normal"):
            setattr(self, name, _positive(f"soil.{name}", getattr(self, name), allow_zero=True))
        self.slip_distance = _positive("soil.slip_distance", self.slip_distance)


@dataclass
class Seabed:
    """Penalty contact of the line on a rigid mudline, used where no soil is configured.

    Attributes
    ----------
    stiffness : float  [Pa/m]  vertical force per unit length = stiffness * D * penetration.
    damping : float  [Pa s/m]  vertical force per unit length = damping * D * penetration rate.
    """

    stiffness: float = DEFAULT_SEABED_STIFFNESS
    damping: float = DEFAULT_SEABED_DAMPING

    def validate(self) -> None:
        self.stiffness = _positive("seabed.stiffness", self.stiffness)
        self.damping = _positive("seabed.damping", self.damping, allow_zero=True)


@dataclass
class MeshSpec:
    """How the line is cut into segments.

    The first ``fine_length`` metres of line from the padeye are cut into segments no longer
    than ``fine_segment_length`` (2 m in the paper, where the chain is embedded); the rest of
    each section into segments no longer than that section's ``segment_length``.
    """

    fine_length: float = 0.0
    fine_segment_length: float = 2.0

    def validate(self) -> None:
        self.fine_length = _positive("mesh.fine_length", self.fine_length, allow_zero=True)
        self.fine_segment_length = _positive("mesh.fine_segment_length", self.fine_segment_length)


@dataclass
class LineModel:
    """One mooring line from its padeye (anchor, node 0) to its fairlead (last node).

    Attributes
    ----------
    sections : list of Section  ordered from the padeye to the fairlead.
    anchor, fairlead : ndarray (3,)  [m]  end points in the global frame.
    environment : Environment
    soil : Soil or None  clay below the mudline; None for a rigid seabed (``seabed``).
    seabed : Seabed  contact used where ``soil`` is None.
    mesh : MeshSpec
    name, description : str
    """

    sections: list[Section]
    anchor: np.ndarray
    fairlead: np.ndarray
    environment: Environment
    soil: Soil | None = None
    seabed: Seabed = field(default_factory=Seabed)
    mesh: MeshSpec = field(default_factory=MeshSpec)
    name: str = ""
    description: str = ""

    def __post_init__(self) -> None:
        self.environment.validate()
        if not isinstance(self.sections, list) or not self.sections:
            raise ConfigError("sections", self.sections, "must be a non-empty list of sections")
        for i, section in enumerate(self.sections):
            section.validate(f"sections[{i}]", self.environment.water_density)
        if self.soil is not None:
            self.soil.validate()
        self.seabed.validate()
        self.mesh.validate()
        self.anchor = _point("anchor.position", self.anchor)
        self.fairlead = self.check_fairlead(self.fairlead)
        mudline = self.environment.mudline
        if self.anchor[2] < mudline - 1e-9 and self.soil is None:
            raise ConfigError("anchor.position", self.anchor.tolist(),
                              f"z must be >= the mudline ({mudline:g} m) unless [soil] is given")

    @property
    def length(self) -> float:
        """Unstretched length of the whole line [m]."""
        return float(sum(s.length for s in self.sections))

    def check_fairlead(self, position, name: str = "fairlead.position") -> np.ndarray:
        """Validate a fairlead position: finite, above the mudline, within reach.

        Reach: the chord from padeye to fairlead may not exceed the unstretched length by
        more than :data:`MAX_CHORD_STRAIN`.
        """
        point = _point(name, position)
        mudline = self.environment.mudline
        if point[2] <= mudline:
            raise ConfigError(name, point.tolist(), f"z must be above the mudline ({mudline:g} m)")
        chord = float(np.linalg.norm(point - self.anchor))
        reach = self.length * (1.0 + MAX_CHORD_STRAIN)
        if chord > reach:
            raise ConfigError(name, point.tolist(),
                              f"is {chord:.6g} m from the padeye; the line reaches {reach:.6g} m "
                              f"(length {self.length:.6g} m at {MAX_CHORD_STRAIN:.0%} strain)")
        if chord < 1e-6:
            raise ConfigError(name, point.tolist(), "must not coincide with the padeye")
        return point
