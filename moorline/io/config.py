"""Line models from TOML configuration files and the bundled cases.

A configuration is a TOML document in SI units (N, m, s, kg, Pa) in the global frame of
docs/reference.md ("Conventions"): z = 0 at the still water level, z up, the mudline at
z = -water_depth. Every key is checked: an unknown key, a missing required one or a value of
the wrong type raises :class:`~moorline.errors.ConfigError` naming the dotted field, e.g.
``sections[1].axial_stifness``. Example (Case A of Xiong et al. 2016)::

    name = "xiong2016-A"                  # optional, defaults to the file name
    description = "padeye 10 m below the mudline, soil on"   # optional

    [environment]
    water_depth = 300.0                   # required [m]
    water_density = 1025.0                # [kg/m^3]
    gravity = 9.80665                     # [m/s^2]
    current = [[-300.0, 0.1, 0.0],        # optional rows [z, ux, uy] [m, m/s, m/s],
               [0.0, 0.5, 0.0]]           # z increasing; linear in between, w = 0

    [soil]                                # optional: clay below the mudline (Eq. 8-12)
    su0 = 0.0                             # S_u at the mudline [Pa]
    su_gradient = 1450.0                  # growth of S_u with depth [Pa/m]
    nc = 7.6                              # bearing capacity factor
    e_tangential = 8.0                    # friction width multiplier
    e_normal = 2.5                        # bearing width multiplier
    slip_distance = 0.01                  # dynamic build-up distance [m]
    dynamic_bearing = "paper"             # or "without-nc": dynamic bearing E_n D S_u

    [seabed]                              # optional: penalty contact when there is no soil
    stiffness = 3.0e6                     # [Pa/m]
    damping = 3.0e5                       # [Pa s/m]

    [mesh]                                # optional
    fine_length = 20.0                    # first metres from the padeye meshed finely [m]
    fine_segment_length = 2.0             # [m]

    [anchor]
    position = [0.0, 0.0, -310.0]         # required, the padeye [m]
    mid_water = false                     # optional: true lets the end be above the mudline

    [fairlead]
    position = [200.0, 0.0, 0.0]          # required [m]

    [[sections]]                          # at least one, from the padeye to the fairlead
    name = "ground chain"
    length = 100.0                        # required, unstretched [m]
    diameter = 0.147                      # required, volume-equivalent [m]
    axial_stiffness = 1.22e9              # required, EA [N]
    wet_mass = 367.0                      # exactly one of wet_mass, dry_mass [kg/m]
    cdn = 2.4                             # normal drag coefficient
    cdt = 0.4                             # tangential drag coefficient
    can = 1.0                             # normal added-mass coefficient
    cat = 0.0                             # tangential added-mass coefficient
    segment_length = 10.0                 # longest segment [m]
    axial_damping = 0.0                   # [N s]
    breaking_load = 1.5e7                 # optional, minimum breaking load [N] (utilisation)

Omitted optional keys take the defaults of the :mod:`moorline.model` dataclasses.
"""
from __future__ import annotations

import math
import sys
from importlib.resources import files
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ConfigError
from ..model import Current, Environment, LineModel, MeshSpec, Seabed, Section, Soil

if TYPE_CHECKING:
    from importlib.resources.abc import Traversable
if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

_TOP = ("name", "description", "environment", "soil", "seabed", "mesh", "anchor", "fairlead",
        "sections")
_ENVIRONMENT = ("water_depth", "water_density", "gravity", "current")
_SOIL = ("su0", "su_gradient", "nc", "e_tangential", "e_normal", "slip_distance",
         "dynamic_bearing")
_SEABED = ("stiffness", "damping")
_MESH = ("fine_length", "fine_segment_length")
_POINT = ("position",)
_ANCHOR = ("position", "mid_water")
_SECTION = ("name", "length", "diameter", "axial_stiffness", "dry_mass", "wet_mass", "cdn",
            "cdt", "can", "cat", "segment_length", "axial_damping", "breaking_load")
_SECTION_REQUIRED = ("length", "diameter", "axial_stiffness")
_MOORDYN_SUFFIXES = (".dat", ".txt")


def _cases_folder() -> Traversable:
    # this copy's own package (an FMU loads its bundled copy under another name)
    return files(__name__.split(".")[0]) / "cases"


def bundled_cases() -> list[tuple[str, str]]:
    """Names and descriptions of the cases shipped in ``moorline/cases``, sorted by name."""
    cases = []
    for entry in sorted(_cases_folder().iterdir(), key=lambda e: e.name):
        if entry.name.endswith(".toml"):
            data = _parse(entry.read_text(encoding="utf-8"), entry.name)
            cases.append((entry.name[:-len(".toml")], str(data.get("description", ""))))
    return cases


def load_config(source: str | Path) -> LineModel:
    """Load a line model from a bundled case name or a configuration file.

    Parameters
    ----------
    source : str or Path
        A bundled case name (``moorline cases`` lists them, e.g. ``"xiong2016-A"``), a TOML
        file, or a MoorDyn input file (``.dat`` or ``.txt``, read by
        :func:`moorline.io.moordyn.read_moordyn`).

    Raises
    ------
    ConfigError
        When ``source`` is neither, the file is not valid TOML, or the configuration is
        invalid.
    """
    name = str(source)
    if isinstance(source, str) and "/" not in name and "\\" not in name:
        bundled = _cases_folder() / f"{name}.toml"
        if bundled.is_file():
            text = bundled.read_text(encoding="utf-8")
            return model_from_dict(_parse(text, name), default_name=name)
    path = config_file(source, "a bundled case name", bundled_cases())
    if is_moordyn_deck(path):
        from .moordyn import read_moordyn
        return read_moordyn(path)
    return model_from_dict(_parse(config_text(path, name), name), default_name=path.stem)


def config_file(source: str | Path, bundled_kind: str,
                bundled: list[tuple[str, str]]) -> Path:
    """``source`` as an existing file; else a ConfigError on ``config`` that lists the
    ``bundled`` (name, description) pairs as the allowed names."""
    path = Path(source)
    if not path.is_file():
        known = ", ".join(case for case, _ in bundled)
        raise ConfigError("config", str(source),
                          f"{bundled_kind} ({known}) or an existing .toml/.dat file")
    return path


def is_moordyn_deck(path: Path) -> bool:
    """Whether ``path`` is read as a MoorDyn input file (by its suffix)."""
    return path.suffix.lower() in _MOORDYN_SUFFIXES


def config_text(path: Path, name: str) -> str:
    """The text of a TOML config file; a ConfigError on ``config`` = ``name`` if it is not
    UTF-8."""
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError("config", name, f"not a UTF-8 text file: {exc}") from None


def _parse(text: str, name: str) -> dict:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError("config", name, f"invalid TOML: {exc}") from None


def model_from_dict(data: dict, *, default_name: str = "") -> LineModel:
    """Build and validate a :class:`~moorline.model.LineModel` from a configuration mapping.

    Parameters
    ----------
    data : dict
        The parsed TOML document (schema in the module docstring).
    default_name : str
        Name of the model when ``data`` has no ``name``.

    Raises
    ------
    ConfigError
        On an unknown key, a missing required key or an invalid value.
    """
    top = _table(data, "", _TOP, ("environment", "anchor", "fairlead", "sections"))
    env = _table(top["environment"], "environment", _ENVIRONMENT, ("water_depth",))
    current = _current(env["current"]) if "current" in env else None
    environment = Environment(**{k: v for k, v in env.items() if k != "current"},
                              current=current)
    sections_value = top["sections"]
    if not isinstance(sections_value, list) or not sections_value:
        raise ConfigError("sections", sections_value,
                          "must be a non-empty array of tables [[sections]]")
    sections = []
    for i, value in enumerate(sections_value):
        where = f"sections[{i}]"
        section = _table(value, where, _SECTION, _SECTION_REQUIRED)
        _string(section, where, "name")
        try:
            sections.append(Section(**section))
        except ConfigError as exc:
            raise exc.within(where) from None
    optional = {}
    for key, allowed, cls in (("soil", _SOIL, Soil), ("seabed", _SEABED, Seabed),
                              ("mesh", _MESH, MeshSpec)):
        if key in top:
            optional[key] = cls(**_table(top[key], key, allowed))
    anchor = _table(top["anchor"], "anchor", _ANCHOR, _POINT)
    _check_anchor_height(anchor, environment)
    return LineModel(
        sections=sections,
        anchor=anchor["position"],
        fairlead=_table(top["fairlead"], "fairlead", _POINT, _POINT)["position"],
        environment=environment,
        name=_string(top, "", "name") or default_name,
        description=_string(top, "", "description"),
        **optional,
    )


def _check_anchor_height(anchor: dict, environment) -> None:
    """A config's anchor is a padeye at or below the mudline, unless ``mid_water = true``
    declares a point held in the water column; above the still water level it is refused.
    (Models built in code may place their ends anywhere below the water.)"""
    mid_water = anchor.get("mid_water", False)
    if not isinstance(mid_water, bool):
        raise ConfigError("anchor.mid_water", mid_water, "must be true or false")
    position = anchor["position"]
    try:
        z = float(position[2])
    except (TypeError, ValueError, IndexError):
        return                       # LineModel names the bad point itself
    mudline = environment.mudline
    if z >= 0.0:
        raise ConfigError("anchor.position", position,
                          "z must be below the still water level (z = 0 m)")
    if z > mudline + 1e-9 and not mid_water:
        raise ConfigError("anchor.position", position,
                          f"z is above the mudline ({mudline:g} m); a padeye is at or below "
                          f"it; set [anchor] mid_water = true for a point held in the water "
                          f"column")


def _dotted(where: str, key: str) -> str:
    return f"{where}.{key}" if where else key


def _table(value: Any, where: str, allowed: tuple[str, ...],
           required: tuple[str, ...] = ()) -> dict:
    """Check that ``value`` is a table with only ``allowed`` keys and all ``required`` ones."""
    if not isinstance(value, dict):
        raise ConfigError(where or "config", value, "must be a table")
    for key in value:
        if key not in allowed:
            raise ConfigError(_dotted(where, key), value[key],
                              f"unknown key; allowed keys: {', '.join(allowed)}")
    for key in required:
        if key not in value:
            raise ConfigError(_dotted(where, key), None, "required")
    return value


def _string(table: dict, where: str, key: str) -> str:
    value = table.get(key, "")
    if not isinstance(value, str):
        raise ConfigError(_dotted(where, key), value, "must be a string")
    return value


def _current(value: Any) -> Current:
    """A current profile from rows ``[z, ux, uy]`` with z strictly increasing."""
    field = "environment.current"
    rows_ok = isinstance(value, list) and value and all(
        isinstance(row, list) and len(row) == 3 and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in row)
        for row in value)
    if not rows_ok:
        raise ConfigError(field, value, "must be a non-empty array of rows [z, ux, uy] of "
                                        "finite numbers [m, m/s, m/s]")
    table = np.array(value, dtype=float)
    velocity = np.column_stack([table[:, 1], table[:, 2], np.zeros(len(table))])
    try:
        return Current(z=table[:, 0], velocity=velocity)
    except ConfigError as exc:            # z not increasing: name the rows as given
        raise ConfigError(field, value, f"{exc.allowed} (first column)") from None
