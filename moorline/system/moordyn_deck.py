"""MoorDyn v2 decks of a moored vessel: one ``Coupled`` body and lines to ``Body1`` points.

The deck's text, LINE TYPES, LINES and OPTIONS are read by :mod:`moorline.io.moordyn` (same
column mapping, same soil extension options); here the BODIES and POINTS tables and the
walk from every ``Fixed`` point along its chain of lines and massless ``Free`` points to a
point on the body. Each chain becomes one moorline line (multi-section lines through free
points as for a single-line deck). The body's ``X0 Y0 Z0 r0 p0 y0`` (angles in degrees) is
the system's neutral pose and the ``Body1`` points' coordinates are the fairleads in the
body frame; the system uses MoorDyn's Euler sequence, ``"xyz"``
(:mod:`moorline.system.kinematics`), so that a pose means the same to both tools.

Rods, failures, external loads, several bodies, a body that is not ``Coupled``, coupled
points and bridles raise :class:`~moorline.errors.ConfigError` naming the file's line.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..io import moordyn as md
from ..model import DEFAULT_SEABED_DAMPING, DEFAULT_SEABED_STIFFNESS, LineModel, Seabed
from .kinematics import body_points
from .model import MooringSystem

#: Sections of a system deck that moorline does not model.
_UNSUPPORTED = {"rods": "rods", "failures": "line failures",
                "external loads": "external loads", "control": "line control"}


@dataclass(frozen=True)
class SystemDeck:
    """A MoorDyn deck read as a mooring system.

    Attributes
    ----------
    system : MooringSystem
    dt_max : float or None  [s]  the deck's ``dtM``.
    body_id : int  MoorDyn ID of the coupled body.
    fairlead_points : tuple of int  MoorDyn IDs of each line's body point.
    line_ids : tuple of tuple of int  each system line's MoorDyn lines, padeye first.
    flipped : tuple of tuple of bool  True where a MoorDyn line runs from end B to end A.
    """

    system: MooringSystem
    dt_max: float | None
    body_id: int
    fairlead_points: tuple[int, ...]
    line_ids: tuple[tuple[int, ...], ...]
    flipped: tuple[tuple[bool, ...], ...]


@dataclass(frozen=True)
class _BodyPoint:
    row: md._Row
    ident: int
    kind: str                  # "fixed", "free" or "body"
    position: tuple[float, float, float]


def _body(where, rows: list) -> tuple[int, np.ndarray]:
    """BODIES: ID Attachment X0 Y0 Z0 r0 p0 y0 ...: exactly one Coupled body."""
    if len(rows) != 1:
        row = rows[1] if rows else None
        raise ConfigError(where(row), " ".join(row.fields) if row else None,
                          "a system deck needs exactly one body (Coupled)")
    row = rows[0]
    md._require_columns(where, row, 8, "BODIES")
    if row.fields[1].lower() not in ("coupled", "vessel", "cpld"):
        raise ConfigError(where(row), row.fields[1],
                          "the body must be Coupled (its pose is the input)")
    ident = int(md._number(where, row, 0, "ID"))
    values = [md._number(where, row, i, name) for i, name in
              zip(range(2, 8), ("X0", "Y0", "Z0", "r0", "p0", "y0"))]
    return ident, np.array(values[:3] + [math.radians(v) for v in values[3:]])


def _points(where, rows: list, body_id: int) -> dict[int, _BodyPoint]:
    """POINTS: Fixed, Free (massless, dragless) or Body<ID> points."""
    points = {}
    for row in rows:
        md._require_columns(where, row, 9, "POINTS")
        word = row.fields[1].lower()
        if word in md._FIXED:
            kind = "fixed"
        elif word in md._FREE:
            kind = "free"
        elif word == f"body{body_id}":
            kind = "body"
        else:
            raise ConfigError(where(row), row.fields[1],
                              f"a point of a system deck must be Fixed/Anchor, Free or "
                              f"Body{body_id}")
        ident = int(md._number(where, row, 0, "ID"))
        x, y, z, mass, volume, cda = (md._number(where, row, i, name) for i, name in
                                      zip(range(2, 8), ("X", "Y", "Z", "M", "V", "CdA")))
        if kind != "fixed" and (mass, volume, cda) != (0.0, 0.0, 0.0):
            raise ConfigError(where(row), " ".join(row.fields),
                              "points with mass, volume or drag area are not supported")
        points[ident] = _BodyPoint(row, ident, kind, (x, y, z))
    return points


def _chains(where, points: dict[int, _BodyPoint], lines: list):
    """From every fixed point, the chain of lines to a body point."""
    attached: dict[int, list] = {ident: [] for ident in points}
    for line in lines:
        for end in line.ends:
            if end not in points:
                raise ConfigError(where(line.row), end, "line attached to an unknown point")
            attached[end].append(line)
    for point in points.values():
        wanted = 2 if point.kind == "free" else 1
        if len(attached[point.ident]) != wanted:
            raise ConfigError(where(point.row), " ".join(point.row.fields),
                              f"{len(attached[point.ident])} lines meet here; a "
                              f"{point.kind} point of a system deck joins {wanted} (bridles "
                              f"are not supported)")
    chains, used = [], set()
    for anchor in (p for p in points.values() if p.kind == "fixed"):
        ordered, current, previous = [], anchor.ident, None
        while True:
            line = next(l for l in attached[current] if l is not previous)
            flipped = line.ends[1] == current
            ordered.append((line, flipped))
            used.add(line.ident)
            current, previous = line.ends[0 if flipped else 1], line
            if points[current].kind != "free":
                break
        if points[current].kind != "body":
            raise ConfigError(where(points[current].row), " ".join(points[current].row.fields),
                              "a chain from a Fixed point must end on the body")
        chains.append((anchor, points[current], ordered))
    if not chains:
        raise ConfigError(where(), None, "POINTS needs at least one Fixed point (padeye)")
    stray = [l for l in lines if l.ident not in used]
    if stray:
        raise ConfigError(where(stray[0].row), " ".join(stray[0].row.fields),
                          "line is on no chain from a padeye to the body")
    return chains


def read_system_deck(path: str | Path) -> SystemDeck:
    """Read a MoorDyn v2 deck of a vessel moored by N lines (see the module).

    Raises
    ------
    ConfigError  on a malformed row or a feature moorline does not model.
    """
    path = Path(path)
    where = md._Where(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError("config", str(path), f"not a UTF-8 text file: {exc}") from None
    rows, title = md._rows_by_section(text.splitlines())
    for kind, feature in _UNSUPPORTED.items():
        if rows.get(kind):
            row = rows[kind][0]
            raise ConfigError(where(row), " ".join(row.fields), f"{feature} are not supported")
    body_id, pose = _body(where, rows.get("bodies", []))
    types = md._line_types(where, rows.get("types", []))
    points = _points(where, rows.get("points", []), body_id)
    lines = md._lines(where, rows.get("lines", []), types)
    options = md._options(where, rows.get("options", []))
    environment = md._environment(where, options)
    soil = md._soil(where, options)
    seabed = Seabed(stiffness=md._option(where, options, ("kbot",), DEFAULT_SEABED_STIFFNESS),
                    damping=md._option(where, options, ("cbot",), DEFAULT_SEABED_DAMPING))
    models, fairleads, fairlead_ids, line_ids, flips = [], [], [], [], []
    for k, (anchor, fairlead, ordered) in enumerate(_chains(where, points, lines)):
        if soil is None and anchor.position[2] < environment.mudline - 1e-9:
            raise ConfigError(where(anchor.row), " ".join(anchor.row.fields),
                              f"the padeye is below WtrDpth ({environment.water_depth:g} m): "
                              f"give the Soil* options for an embedded padeye")
        local = np.array(fairlead.position)
        models.append(LineModel(
            sections=[md._section(line, types[line.type_name]) for line, _ in ordered],
            anchor=anchor.position, fairlead=body_points(pose, local[None, :], "xyz")[0],
            environment=environment, soil=soil, seabed=seabed, name=f"line{k + 1}",
            description=f"MoorDyn lines {', '.join(str(l.ident) for l, _ in ordered)}"))
        fairleads.append(local)
        fairlead_ids.append(fairlead.ident)
        line_ids.append(tuple(line.ident for line, _ in ordered))
        flips.append(tuple(flipped for _, flipped in ordered))
    system = MooringSystem(lines=tuple(models), fairleads=np.array(fairleads),
                           neutral_pose=pose, euler_order="xyz", name=path.stem,
                           description=title)
    return SystemDeck(system=system, dt_max=md._option(where, options, ("dtm",), None),
                      body_id=body_id, fairlead_points=tuple(fairlead_ids),
                      line_ids=tuple(line_ids), flipped=tuple(flips))


def read_system_moordyn(path: str | Path) -> MooringSystem:
    """The mooring system of a MoorDyn deck (see :func:`read_system_deck`)."""
    return read_system_deck(path).system
