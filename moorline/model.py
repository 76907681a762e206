"""The line model: sections, environment, soil, seabed and end points.

All quantities are SI (N, m, s, kg, Pa). The global frame has z = 0 at the still water
level, z up, and the mudline at z = -water_depth (docs/reference.md, "Conventions"). Every
dataclass is frozen (an immutable value) and validates itself on construction: an invalid
field raises :class:`~moorline.errors.ConfigError` naming the field, its value and the
allowed range. Validation never changes an object; values derived from several objects (a
section's masses depend on the water) are computed where they are needed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from functools import cached_property

import numpy as np

from .errors import ConfigError

#: Largest mean strain of the chord (straight line from padeye to fairlead) accepted by the
#: configuration check; beyond it the fairlead is out of the line's reach.
MAX_CHORD_STRAIN = 0.10

#: Default seabed contact stiffness per unit penetration and unit contact area [Pa/m]
#: (MoorDyn's default kBot).
DEFAULT_SEABED_STIFFNESS = 3.0e6

#: Bearing capacities of the dynamic soil law (:attr:`Soil.dynamic_bearing`).
DYNAMIC_BEARING = {
    "paper": "E_n N_c D S_u per length, as the statics (Eq. 9-11 and 31)",
    "without-nc": "E_n D S_u per length: the dynamic bearing without the factor N_c",
}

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
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(name, value, "must be three numbers [x, y, z] in m") from None
    if arr.shape != (3,) or not all(map(math.isfinite, arr.tolist())):
        raise ConfigError(name, value, "must be three finite numbers [x, y, z] in m")
    return _frozen_array(arr)


def _frozen_array(arr: np.ndarray) -> np.ndarray:
    """``arr`` made read-only (a model's arrays are part of its value)."""
    arr.flags.writeable = False
    return arr


def _string(name: str, value) -> str:
    if not isinstance(value, str):
        raise ConfigError(name, value, "must be a string")
    return value


def _set(obj, name: str, value) -> None:
    """Store a normalised field value of a frozen dataclass during its construction."""
    object.__setattr__(obj, name, value)


def _check(obj, cls: type, name: str):
    if not isinstance(obj, cls):
        raise ConfigError(name, obj, f"must be a {cls.__name__}")
    return obj


class _ArrayValue:
    """Equality, hash and pickling by value for the frozen dataclasses that hold arrays.

    Pickling rebuilds the object through its constructor, so an unpickled model is
    validated and read-only again.
    """

    def _values(self) -> tuple:
        return tuple(getattr(self, f.name) for f in fields(self))

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return all(np.array_equal(a, b) if isinstance(a, np.ndarray) else a == b
                   for a, b in zip(self._values(), other._values()))

    def __hash__(self) -> int:
        return hash(tuple(v.tobytes() if isinstance(v, np.ndarray) else v
                          for v in self._values()))

    def __reduce__(self):
        return type(self), self._values()


@dataclass(frozen=True)
class Section:
    """A uniform length of line (Table 2 of the paper gives three).

    Give exactly one of ``dry_mass`` and ``wet_mass``; the other one depends on the water and
    follows from the volume-equivalent ``diameter`` (:meth:`masses`). The fields keep what
    was given, so :func:`dataclasses.replace` of any field gives a valid section or a
    :class:`~moorline.errors.ConfigError` naming that field.

    Attributes
    ----------
    length : float  [m]  unstretched length.
    diameter : float  [m]  volume-equivalent (hydrodynamic) diameter D.
    axial_stiffness : float  [N]  EA.
    dry_mass, wet_mass : float or None  [kg/m]  mass in air; submerged weight per length / g.
    cdn, cdt : float  normal and tangential drag coefficients (Eq. 5).
    can, cat : float  normal and tangential added-mass coefficients (Eq. 6-7).
    segment_length : float  [m]  longest segment used to mesh this section.
    axial_damping : float  [N s]  structural damping c (tension c * strain rate), default 0.
    breaking_load : float or None  [N]  minimum breaking load, for utilisation checks only.
    name : str  label used in tables.

    Raises
    ------
    ConfigError
        Naming the field without the section's place in the line (``length``); a
        :class:`LineModel` and the readers name it in full (``sections[1].length``,
        :meth:`ConfigError.within`).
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
    breaking_load: float | None = None
    name: str = ""

    def __post_init__(self) -> None:
        for name in ("length", "diameter", "axial_stiffness", "segment_length"):
            _set(self, name, _positive(name, getattr(self, name)))
        for name in ("cdn", "cdt", "can", "cat", "axial_damping"):
            _set(self, name, _positive(name, getattr(self, name), allow_zero=True))
        if self.breaking_load is not None:
            _set(self, "breaking_load", _positive("breaking_load", self.breaking_load))
        if (self.dry_mass is None) == (self.wet_mass is None):
            raise ConfigError("dry_mass", self.dry_mass,
                              "give exactly one of dry_mass and wet_mass [kg/m]")
        if self.dry_mass is not None:
            _set(self, "dry_mass", _positive("dry_mass", self.dry_mass))
        else:
            _set(self, "wet_mass", _finite("wet_mass", self.wet_mass))
        _string("name", self.name)

    def displaced_mass(self, water_density: float) -> float:
        """Mass of the water the section displaces per length, ``rho_w pi D**2 / 4`` [kg/m]."""
        return water_density * math.pi * self.diameter**2 / 4.0

    def masses(self, water_density: float) -> tuple[float, float]:
        """Dry and wet mass per length [kg/m] in water of ``water_density`` [kg/m^3]:
        ``dry_mass = wet_mass + rho_w pi D**2 / 4`` (Eq. 4)."""
        displaced = self.displaced_mass(water_density)
        if self.dry_mass is not None:
            return self.dry_mass, self.dry_mass - displaced
        return self.wet_mass + displaced, self.wet_mass


@dataclass(frozen=True, eq=False)
class Current(_ArrayValue):
    """A steady current profile, linearly interpolated in depth.

    Attributes
    ----------
    z : ndarray  [m]  strictly increasing heights of the profile points (global frame).
    velocity : ndarray (n, 3)  [m/s]  current velocity at those points.
    """

    z: np.ndarray
    velocity: np.ndarray

    def __post_init__(self) -> None:
        try:
            z = np.array(self.z, dtype=float)
            velocity = np.array(self.velocity, dtype=float)
        except (TypeError, ValueError):
            raise ConfigError("current", self.z, "z and velocity must be numbers") from None
        if z.ndim != 1 or len(z) == 0 or not np.all(np.isfinite(z)):
            raise ConfigError("current.z", self.z, "must be a non-empty array of finite "
                                                   "heights [m]")
        if velocity.shape != (len(z), 3) or not np.all(np.isfinite(velocity)):
            raise ConfigError("current.velocity", self.velocity,
                              f"must be {len(z)} rows of three finite numbers [m/s]")
        if np.any(np.diff(z) <= 0):
            raise ConfigError("current.z", self.z, "z must be strictly increasing")
        _set(self, "z", _frozen_array(z))
        _set(self, "velocity", _frozen_array(velocity))

    def at(self, z: np.ndarray) -> np.ndarray:
        """Current velocity at heights ``z`` [m], shape ``z.shape + (3,)`` [m/s]."""
        return np.stack([np.interp(z, self.z, self.velocity[:, k]) for k in range(3)], axis=-1)


@dataclass(frozen=True)
class Environment:
    """Water and gravity. The mudline is at z = -water_depth.

    Attributes
    ----------
    water_depth : float  [m]
    water_density : float  [kg/m^3]
    gravity : float  [m/s^2]
    current : Current or None
    """

    water_depth: float
    water_density: float = 1025.0
    gravity: float = 9.80665
    current: Current | None = None

    def __post_init__(self) -> None:
        for name in ("water_depth", "water_density", "gravity"):
            _set(self, name, _positive(f"environment.{name}", getattr(self, name)))
        if self.current is not None:
            _check(self.current, Current, "environment.current")

    @property
    def mudline(self) -> float:
        """Height of the mudline [m]."""
        return -self.water_depth


@dataclass(frozen=True)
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
    dynamic_bearing : str  the bearing capacity the dynamic soil law (Eq. 31) slides at, one
        of :data:`DYNAMIC_BEARING`: "paper" (default, the paper's stated model:
        ``E_n N_c D S_u``, as in the statics) or "without-nc" (``E_n D S_u``, a variant the
        paper does not report: the statics are unchanged; on Case A it widens the TDP
        excursions, see validation/paper.py).
    """

    su0: float = 0.0
    su_gradient: float = 1450.0
    nc: float = 7.6
    e_tangential: float = 8.0
    e_normal: float = 2.5
    slip_distance: float = 0.01
    dynamic_bearing: str = "paper"

    def __post_init__(self) -> None:
        for name in ("su0", "su_gradient", "nc", "e_tangential", "e_normal"):
            _set(self, name, _positive(f"soil.{name}", getattr(self, name), allow_zero=True))
        _set(self, "slip_distance", _positive("soil.slip_distance", self.slip_distance))
        if self.dynamic_bearing not in DYNAMIC_BEARING:
            raise ConfigError("soil.dynamic_bearing", self.dynamic_bearing,
                              f"must be one of {', '.join(map(repr, DYNAMIC_BEARING))}")

    @property
    def dynamic_bearing_factor(self) -> float:
        """The factor on ``E_n D S_u`` of the dynamic bearing capacity: N_c, or 1."""
        return self.nc if self.dynamic_bearing == "paper" else 1.0


@dataclass(frozen=True)
class Seabed:
    """Penalty contact of the line on a rigid mudline, used where no soil is configured.

    Attributes
    ----------
    stiffness : float  [Pa/m]  vertical force per unit length = stiffness * D * penetration.
    damping : float  [Pa s/m]  vertical force per unit length = damping * D * penetration rate.
    """

    stiffness: float = DEFAULT_SEABED_STIFFNESS
    damping: float = DEFAULT_SEABED_DAMPING

    def __post_init__(self) -> None:
        _set(self, "stiffness", _positive("seabed.stiffness", self.stiffness))
        _set(self, "damping", _positive("seabed.damping", self.damping, allow_zero=True))


@dataclass(frozen=True)
class MeshSpec:
    """How the line is cut into segments.

    The first ``fine_length`` metres of line from the padeye are cut into segments no longer
    than ``fine_segment_length`` (2 m in the paper, where the chain is embedded); the rest of
    each section into segments no longer than that section's ``segment_length``.
    """

    fine_length: float = 0.0
    fine_segment_length: float = 2.0

    def __post_init__(self) -> None:
        _set(self, "fine_length", _positive("mesh.fine_length", self.fine_length,
                                            allow_zero=True))
        _set(self, "fine_segment_length", _positive("mesh.fine_segment_length",
                                                    self.fine_segment_length))


@dataclass(frozen=True, eq=False)
class LineModel(_ArrayValue):
    """One mooring line from its padeye (anchor, node 0) to its fairlead (last node).

    An immutable value: validated on construction, never changed after it;
    ``dataclasses.replace(model, fairlead=...)`` gives another valid model (or a
    :class:`~moorline.errors.ConfigError` naming the changed field), and the same sections
    can be shared by any number of models. Equal models compare equal and pickle.

    Attributes
    ----------
    sections : tuple of Section  ordered from the padeye to the fairlead (a list is accepted).
    anchor, fairlead : ndarray (3,)  [m]  end points in the global frame (read-only).
    environment : Environment
    soil : Soil or None  clay below the mudline; None for a rigid seabed (``seabed``).
    seabed : Seabed  contact used where ``soil`` is None.
    mesh : MeshSpec
    name, description : str
    """

    sections: tuple[Section, ...]
    anchor: np.ndarray
    fairlead: np.ndarray
    environment: Environment
    soil: Soil | None = None
    seabed: Seabed = field(default_factory=Seabed)
    mesh: MeshSpec = field(default_factory=MeshSpec)
    name: str = ""
    description: str = ""

    def __post_init__(self) -> None:
        env = _check(self.environment, Environment, "environment")
        if not isinstance(self.sections, (list, tuple)) or not self.sections:
            raise ConfigError("sections", self.sections, "must be a non-empty list of sections")
        _set(self, "sections", tuple(self.sections))
        for i, section in enumerate(self.sections):
            _check(section, Section, f"sections[{i}]")
            if section.masses(env.water_density)[0] <= 0:
                raise ConfigError(f"sections[{i}].wet_mass", section.wet_mass,
                                  f"must be > {-section.displaced_mass(env.water_density):.6g}"
                                  f" kg/m (dry mass would be <= 0)")
        if self.soil is not None:
            _check(self.soil, Soil, "soil")
        _check(self.seabed, Seabed, "seabed")
        _check(self.mesh, MeshSpec, "mesh")
        _string("name", self.name)
        _string("description", self.description)
        _set(self, "anchor", _point("anchor.position", self.anchor))
        _set(self, "fairlead", self.check_fairlead(self.fairlead))
        mudline = env.mudline
        if self.anchor[2] < mudline - 1e-9 and self.soil is None:
            raise ConfigError("anchor.position", self.anchor.tolist(),
                              f"z must be >= the mudline ({mudline:g} m) unless [soil] is given")

    @property
    def length(self) -> float:
        """Unstretched length of the whole line [m]."""
        return float(sum(s.length for s in self.sections))

    @cached_property
    def rated(self) -> bool:
        """Whether any section declares a ``breaking_load`` (its utilisation is reported
        and checked)."""
        return any(section.breaking_load is not None for section in self.sections)

    def check_fairlead(self, position, name: str = "fairlead.position") -> np.ndarray:
        """Validate a fairlead position: finite, above the mudline, within reach.

        Reach: the chord from padeye to fairlead may not exceed the unstretched length by
        more than :data:`MAX_CHORD_STRAIN`.
        """
        point = _point(name, position)
        x, y, z = point.tolist()      # plain floats: simulators check every step's target
        mudline = self.environment.mudline
        if z <= mudline:
            raise ConfigError(name, point.tolist(), f"z must be above the mudline ({mudline:g} m)")
        ax, ay, az = self.anchor.tolist()
        chord = math.sqrt((x - ax) ** 2 + (y - ay) ** 2 + (z - az) ** 2)
        reach = self.length * (1.0 + MAX_CHORD_STRAIN)
        if chord > reach:
            raise ConfigError(name, point.tolist(),
                              f"is {chord:.6g} m from the padeye; the line reaches {reach:.6g} m "
                              f"(length {self.length:.6g} m at {MAX_CHORD_STRAIN:.0%} strain)")
        if chord < 1e-6:
            raise ConfigError(name, point.tolist(), "must not coincide with the padeye")
        return point
