"""Mooring systems from TOML files, MoorDyn decks and the bundled system cases.

A system configuration is a TOML document in SI units (angles of the pattern in degrees, as
named). The lines are given by a pattern or listed. A pattern (the OC4 semi)::

    name = "oc4-semi"
    description = "..."
    euler_order = "zyx"                   # optional: "zyx" (default) or "xyz" (MoorDyn)
    neutral_pose = [0, 0, 0, 0, 0, 0]     # optional [m, m, m, rad, rad, rad]

    [pattern]
    headings_deg = [60.0, 180.0, 300.0]   # or n = 3 (and first_heading_deg = 0.0): evenly
    fairlead_radius = 40.868              # [m] from the reference point, body frame
    fairlead_z = -14.0                    # [m] body frame
    anchor_radius = 837.6                 # [m] from the neutral pose's reference point
    anchor_z = -200.0                     # optional [m], default the mudline

    [line]                                # one line definition for every line: the tables
    [line.environment]                    # of a line configuration (moorline.io.config)
    water_depth = 200.0                   # without anchor and fairlead ...
    [[line.sections]]
    length = 835.35
    ...

``[line]`` may instead name a line case, ``case = "xiong2016-A"`` (a bundled case or a
file, relative to this one), whose anchor and fairlead are replaced. Listed lines::

    [[lines]]
    name = "bow"                          # optional
    fairlead = [40.0, 0.0, -14.0]         # body frame [m]
    anchor = [800.0, 0.0, -200.0]         # global frame [m]
    case = "..."                          # optional: this line's own definition, or its
    [lines.environment]                   # own tables; otherwise the [line] table
    ...

A MoorDyn v2 deck (``.dat``/``.txt``) with one ``Coupled`` body is read by
:func:`moorline.system.moordyn_deck.read_system_deck`.
"""
from __future__ import annotations

import math
from dataclasses import replace
from importlib.resources import files
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..io.config import (_parse, _string, _table, config_file, config_text, is_moordyn_deck,
                         load_config, model_from_dict)
from ..model import LineModel
from .kinematics import body_points, check_order, check_pose
from .model import MooringSystem

_TOP = ("name", "description", "euler_order", "neutral_pose", "pattern", "line", "lines")
_PATTERN = ("n", "headings_deg", "first_heading_deg", "fairlead_radius", "fairlead_z",
            "anchor_radius", "anchor_z")
_PATTERN_REQUIRED = ("fairlead_radius", "fairlead_z", "anchor_radius")
_LINE_TABLES = ("name", "description", "environment", "soil", "seabed", "mesh", "sections")
_LISTED = ("fairlead", "anchor", "case", *_LINE_TABLES)


def _systems_folder():
    return files("moorline") / "cases" / "systems"


def bundled_systems() -> list[tuple[str, str]]:
    """Names and descriptions of the bundled system cases, sorted by name."""
    out = []
    for entry in sorted(_systems_folder().iterdir(), key=lambda e: e.name):
        stem, _, suffix = entry.name.rpartition(".")
        if suffix == "toml":
            out.append((stem, str(_parse(entry.read_text(encoding="utf-8"),
                                         entry.name).get("description", ""))))
        elif suffix == "dat":
            out.append((stem, "MoorDyn deck"))
    return out


def load_system(source: str | Path) -> MooringSystem:
    """A mooring system from a bundled system name, a TOML file or a MoorDyn deck.

    Raises
    ------
    ConfigError  naming the field, its value and what is allowed.
    """
    name = str(source)
    if isinstance(source, str) and "/" not in name and "\\" not in name:
        for suffix in ("toml", "dat"):
            bundled = _systems_folder() / f"{name}.{suffix}"
            if bundled.is_file():
                if suffix == "dat":
                    from .moordyn_deck import read_system_moordyn
                    with _as_path(bundled) as path:
                        return read_system_moordyn(path)
                data = _parse(bundled.read_text(encoding="utf-8"), name)
                return system_from_dict(data, default_name=name)
    path = config_file(source, "a bundled system", bundled_systems())
    if is_moordyn_deck(path):
        from .moordyn_deck import read_system_moordyn
        return read_system_moordyn(path)
    return system_from_dict(_parse(config_text(path, name), name), default_name=path.stem,
                            folder=path.parent)


class _as_path:
    """A bundled resource as a file system path (a context manager)."""

    def __init__(self, resource):
        from importlib.resources import as_file
        self._ctx = as_file(resource)

    def __enter__(self) -> Path:
        return self._ctx.__enter__()

    def __exit__(self, *exc):
        return self._ctx.__exit__(*exc)


def system_from_dict(data: dict, *, default_name: str = "",
                     folder: Path | None = None) -> MooringSystem:
    """Build and validate a :class:`MooringSystem` from a configuration mapping (schema in
    the module docstring); ``folder`` resolves relative ``case`` paths."""
    top = _table(data, "", _TOP)
    order = check_order(top.get("euler_order", "zyx"))
    pose = check_pose(top.get("neutral_pose", [0.0] * 6), "neutral_pose")
    default_line = top.get("line")
    if ("pattern" in top) == ("lines" in top):
        raise ConfigError("pattern", top.get("pattern"),
                          "give exactly one of [pattern] (with [line]) and [[lines]]")
    if "pattern" in top:
        if default_line is None:
            raise ConfigError("line", None, "required with [pattern]: the line definition")
        fairleads, anchors, names = _pattern(top["pattern"], pose, order)
        definitions = [default_line] * len(fairleads)
        wheres = ["line"] * len(fairleads)
    else:
        fairleads, anchors, names, definitions, wheres = _listed(top["lines"], default_line)
    placed = body_points(pose, np.array(fairleads), order)
    lines = []
    for i, (definition, where, anchor, fairlead, line_name) in enumerate(
            zip(definitions, wheres, anchors, placed, names)):
        line = _line(definition, where, anchor, fairlead, folder)
        lines.append(replace(line, name=line_name or f"line{i + 1}"))
    return MooringSystem(lines=tuple(lines), fairleads=np.array(fairleads),
                         neutral_pose=pose, euler_order=order,
                         name=_string(top, "", "name") or default_name,
                         description=_string(top, "", "description"))


def _number(where: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(where, value, "must be a finite number")
    return float(value)


def _pattern(value: Any, pose: np.ndarray, order: str):
    """Fairleads (body frame) and anchors (global) of n lines spread about the vessel."""
    table = _table(value, "pattern", _PATTERN, _PATTERN_REQUIRED)
    if "headings_deg" in table:
        if "n" in table or "first_heading_deg" in table:
            raise ConfigError("pattern.headings_deg", table["headings_deg"],
                              "give headings_deg or n (with first_heading_deg), not both")
        raw = table["headings_deg"]
        if not isinstance(raw, list) or not raw:
            raise ConfigError("pattern.headings_deg", raw, "must be a non-empty array [deg]")
        headings = [_number(f"pattern.headings_deg[{i}]", h) for i, h in enumerate(raw)]
    else:
        n = table.get("n")
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise ConfigError("pattern.n", n, "must be a whole number >= 1 (or give "
                                              "headings_deg)")
        first = _number("pattern.first_heading_deg", table.get("first_heading_deg", 0.0))
        headings = [first + 360.0 * k / n for k in range(n)]
    r_f = _number("pattern.fairlead_radius", table["fairlead_radius"])
    z_f = _number("pattern.fairlead_z", table["fairlead_z"])
    r_a = _number("pattern.anchor_radius", table["anchor_radius"])
    z_a = _number("pattern.anchor_z", table["anchor_z"]) if "anchor_z" in table else None
    fairleads, anchors = [], []
    for h in headings:
        c, s = math.cos(math.radians(h)), math.sin(math.radians(h))
        fairleads.append([r_f * c, r_f * s, z_f])
        anchors.append(None if z_a is None else [pose[0] + r_a * c, pose[1] + r_a * s, z_a])
    if z_a is None:   # on the mudline of the line definition, known once it is read
        anchors = [("mudline", pose[0] + r_a * math.cos(math.radians(h)),
                    pose[1] + r_a * math.sin(math.radians(h))) for h in headings]
    return fairleads, anchors, [""] * len(headings)


def _listed(value: Any, default_line: Any):
    if not isinstance(value, list) or not value:
        raise ConfigError("lines", value, "must be a non-empty array of tables [[lines]]")
    fairleads, anchors, names, definitions, wheres = [], [], [], [], []
    for i, entry in enumerate(value):
        where = f"lines[{i}]"
        table = _table(entry, where, _LISTED, ("fairlead", "anchor"))
        for key in ("fairlead", "anchor"):
            point = table[key]
            if not (isinstance(point, list) and len(point) == 3):
                raise ConfigError(f"{where}.{key}", point, "must be [x, y, z] [m]")
            [_number(f"{where}.{key}[{k}]", v) for k, v in enumerate(point)]
        own = {k: v for k, v in table.items() if k not in ("fairlead", "anchor")}
        names.append(_string(table, where, "name"))
        own.pop("name", None)
        if own:
            definitions.append(own)
            wheres.append(where)
        elif default_line is not None:
            definitions.append(default_line)
            wheres.append("line")
        else:
            raise ConfigError(f"{where}.sections", None,
                              "required: give the line's own definition or a [line] table")
        fairleads.append([float(v) for v in table["fairlead"]])
        anchors.append([float(v) for v in table["anchor"]])
    return fairleads, anchors, names, definitions, wheres


def _line(definition: Any, where: str, anchor, fairlead: np.ndarray,
          folder: Path | None) -> LineModel:
    """One line from its definition, with its padeye and fairlead."""
    if not isinstance(definition, dict):
        raise ConfigError(where, definition, "must be a table")
    if "case" in definition:
        extra = [k for k in definition if k not in ("case", "name", "description")]
        if extra:
            raise ConfigError(f"{where}.{extra[0]}", definition[extra[0]],
                              "not allowed with case (the case defines the line)")
        case = definition["case"]
        if not isinstance(case, str):
            raise ConfigError(f"{where}.case", case, "must be a case name or a file path")
        path = Path(case)
        if folder is not None and ("/" in case or "\\" in case or path.suffix) \
                and not path.is_absolute():
            path = folder / path
        try:
            base = load_config(str(path) if path.suffix else case)
        except ConfigError as exc:
            raise ConfigError(f"{where}.case: {exc.field}", exc.value, exc.allowed) from None
        anchor_point = _anchor_point(anchor, base.environment.mudline)
        try:
            return replace(base, anchor=anchor_point, fairlead=fairlead)
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc.field}", exc.value, exc.allowed) from None
    _table(definition, where, _LINE_TABLES, ("environment", "sections"))
    depth = definition["environment"].get("water_depth") \
        if isinstance(definition["environment"], dict) else None
    mudline = -_number(f"{where}.environment.water_depth", depth) if depth is not None else 0.0
    data = {**definition, "anchor": {"position": _anchor_point(anchor, mudline).tolist()},
            "fairlead": {"position": fairlead.tolist()}}
    try:
        return model_from_dict(data)
    except ConfigError as exc:
        raise ConfigError(f"{where}.{exc.field}", exc.value, exc.allowed) from None


def _anchor_point(anchor, mudline: float) -> np.ndarray:
    if isinstance(anchor, tuple) and anchor and anchor[0] == "mudline":
        return np.array([anchor[1], anchor[2], mudline])
    return np.asarray(anchor, dtype=float)
