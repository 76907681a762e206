"""MoorDyn v2 input files ("decks"): read one line into a LineModel, write one back.

A deck describes one moorline line when its POINTS and LINES form a single chain: one
``Fixed``/``Anchor`` point (the padeye), one ``Coupled``/``Vessel`` point (the fairlead), and
between them lines joined end to end by ``Free`` points without mass, volume or drag area.
Each MoorDyn line becomes one :class:`~moorline.model.Section` whose ``segment_length`` is
``UnstrLen / NumSegs``, so the two tools discretise the line identically (moorline's
``mesh.fine_length`` is 0 for a deck; the writer turns a fine zone into a line of its own).

Column mapping of LINE TYPES (MoorDyn on the left, :class:`~moorline.model.Section` right):

- ``Diam`` -> ``diameter`` (volume-equivalent), ``Mass/m`` -> ``dry_mass`` (mass in air),
  ``EA`` -> ``axial_stiffness``, ``Cd`` -> ``cdn``, ``Ca`` -> ``can``, ``CaAx`` -> ``cat``.
- ``CdAx`` -> ``cdt = pi * CdAx``: MoorDyn's axial drag acts on the wetted surface,
  ``1/2 rho CdAx (pi d) l |v_t| v_t``, while Eq. 5 of the paper uses the diameter,
  ``1/2 rho C_dt d l |v_t| v_t``; the factor pi makes the two forces equal.
- ``BA/-zeta`` -> ``axial_damping`` [N s]. A negative value is MoorDyn's damping ratio
  ``zeta = -BA``, converted as MoorDyn does: ``BA = zeta * (UnstrLen / NumSegs) * sqrt(EA *
  Mass/m)`` (critical damping of one segment's axial mode, up to MoorDyn's factor 2).
- ``EI`` is ignored (moorline has no bending stiffness; a warning when it is not zero).

OPTIONS read: ``WtrDpth`` (required), ``rho``/``WtrDnsty``, ``g``/``gravity``, ``kBot``,
``cBot`` and ``dtM`` (MoorDyn's explicit time step, returned as
:attr:`MoorDynDeck.dt_max`). moorline's soil extension, options that MoorDyn itself ignores
with a warning ("Unrecognized option") and still runs the deck:

==================  ==========================  ==========
option              :class:`~moorline.model.Soil`  unit
==================  ==========================  ==========
``SoilSu0``         ``su0``                     Pa
``SoilSuGradient``  ``su_gradient``             Pa/m
``SoilNc``          ``nc``                      -
``SoilEt``          ``e_tangential``            -
``SoilEn``          ``e_normal``                -
``SoilSlip``        ``slip_distance``           m
``SoilDynNc``       ``dynamic_bearing``         1 ("paper") or 0 ("without-nc")
==================  ==========================  ==========

Any of them switches the soil on (the others take the Soil defaults); the padeye may then lie
below ``WtrDpth`` (embedded). MoorDyn's own solver options (time scheme, initial-condition
solver, outputs) are accepted silently, physics moorline does not model (waves, currents,
seabed friction) is warned about when switched on, and unknown options are warned about.

Bodies, rods, line failures, external loads, several fairleads or anchors and bridles raise
:class:`~moorline.errors.ConfigError` naming the file's line number and the feature.
"""
from __future__ import annotations

import math
import re
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..mesh import Mesh, discretise
from ..model import (DEFAULT_SEABED_DAMPING, DEFAULT_SEABED_STIFFNESS, Environment, LineModel,
                     Seabed, Section, Soil)

#: Section headers, as phrases of the header line's words, and the kind of section.
_HEADERS = (
    ("LINE TYPES", "types"), ("LINE DICTIONARY", "types"),
    ("ROD TYPES", "rod types"), ("ROD DICTIONARY", "rod types"),
    ("BODIES", "bodies"), ("BODY LIST", "bodies"), ("BODY PROPERTIES", "bodies"),
    ("RODS", "rods"), ("ROD LIST", "rods"), ("ROD PROPERTIES", "rods"),
    ("POINTS", "points"), ("POINT LIST", "points"), ("POINT PROPERTIES", "points"),
    ("CONNECTION PROPERTIES", "points"), ("NODE PROPERTIES", "points"),
    ("LINES", "lines"), ("LINE LIST", "lines"), ("LINE PROPERTIES", "lines"),
    ("OPTIONS", "options"), ("OUTPUTS", "outputs"), ("OUTPUT", "outputs"),
    ("FAILURE", "failures"), ("FAILURES", "failures"),
    ("EXTERNAL LOADS", "external loads"), ("CONTROL", "control"),
)
#: Sections whose first two lines are the column names and the units.
_TABLES = frozenset({"types", "rod types", "bodies", "rods", "points", "lines"})
#: Sections describing features moorline does not model: any row in them is an error.
_UNSUPPORTED = {"bodies": "bodies", "rods": "rods", "failures": "line failures",
                "external loads": "external loads", "control": "line control"}
_FIXED = frozenset({"fixed", "fix", "anchor"})
_COUPLED = frozenset({"coupled", "vessel", "vel", "cpld"})
_FREE = frozenset({"free", "connect", "con"})

#: moorline's soil extension options and the Soil field each sets.
SOIL_OPTIONS = {"SoilSu0": "su0", "SoilSuGradient": "su_gradient", "SoilNc": "nc",
                "SoilEt": "e_tangential", "SoilEn": "e_normal", "SoilSlip": "slip_distance"}
#: The option for Soil.dynamic_bearing: 1 for "paper", 0 for "without-nc".
SOIL_DYNAMIC_BEARING = "SoilDynNc"
_USED = frozenset({"wtrdpth", "rho", "wtrdnsty", "g", "gravity", "kbot", "cbot", "dtm",
                   SOIL_DYNAMIC_BEARING.lower(), *(name.lower() for name in SOIL_OPTIONS)})
#: MoorDyn options that only steer MoorDyn's own solver or output.
_SOLVER = frozenset({"dtout", "tscheme", "cfl", "icgendynamic", "tmaxic", "cdscaleic",
                     "threshic", "dtic", "icdfac", "icthresh", "ictmax", "writelog",
                     "writeunits", "dtwave", "disablevtk", "outswitch", "inertialf",
                     "inertialf_rampt"})
#: MoorDyn physics that moorline does not model, ignored with a warning unless zero.
_IGNORED_PHYSICS = frozenset({"wavekin", "currents", "friccoeff", "fricdamp",
                              "statdynfricscale", "mu_kt", "mu_ka", "mu_st", "seafloorfile",
                              "unifycurrentgrid"})


@dataclass
class MoorDynDeck:
    """A MoorDyn input file read as one moorline line.

    Attributes
    ----------
    model : LineModel
        The line, padeye first.
    dt_max : float or None  [s]
        The deck's ``dtM``, MoorDyn's explicit time step: a safe (small) ``dt_max`` for
        :class:`~moorline.dynamics.LineSimulator`, which is implicit and usually runs well
        with steps 100 times longer. None when the deck gives no ``dtM``.
    fairlead_point : int
        MoorDyn ID of the coupled point.
    line_ids : tuple of int
        MoorDyn IDs of the lines, from the padeye to the fairlead.
    flipped : tuple of bool
        For each of ``line_ids``, True when the line's end A is on the fairlead side.
    """

    model: LineModel
    dt_max: float | None
    fairlead_point: int
    line_ids: tuple[int, ...]
    flipped: tuple[bool, ...]


# ------------------------------------------------------------------ reading: text to rows
@dataclass(frozen=True)
class _Row:
    """One data line of the file: its 1-based line number and its fields."""

    number: int
    fields: tuple[str, ...]


def _section_kind(line: str) -> str:
    """The kind of section a ``---`` header line opens ("other" for an unknown header)."""
    words = " ".join(re.findall(r"[A-Za-z]+", line.upper()))
    for phrase, kind in _HEADERS:
        if re.search(rf"\b{phrase}\b", words):
            return kind
    return "other"


def _rows_by_section(lines: list[str]) -> tuple[dict[str, list[_Row]], str]:
    """Split the file into data rows per section kind; also return the title text.

    ``#`` starts a comment (as in MoorDyn); blank lines are skipped; the first two lines of
    a table section are its column names and units. The title is the text before the first
    known section (after MoorDyn's "MoorDyn Input File" header line).
    """
    rows: dict[str, list[_Row]] = {}
    title: list[str] = []
    kind, skip = None, 0
    for number, raw in enumerate(lines, start=1):
        text = raw.split("#", 1)[0].strip()
        if text.startswith("---"):
            header = _section_kind(text)
            if kind is not None or header != "other":
                kind, skip = header, 2 if header in _TABLES else 0
            continue
        if not text:
            continue
        if kind is None:
            title.append(text)
        elif skip:
            skip -= 1
        elif kind == "outputs" and text.upper() == "END":
            kind = "other"
        else:
            rows.setdefault(kind, []).append(_Row(number, tuple(text.split())))
    return rows, " ".join(title)


# ------------------------------------------------------------------ reading: rows to values
class _Where:
    """Names the file in errors: ``where(row)`` -> ``"deck.dat:12"``."""

    def __init__(self, path: Path):
        self.name = path.name

    def __call__(self, row: _Row | None = None) -> str:
        return self.name if row is None else f"{self.name}:{row.number}"


def _number(where: _Where, row: _Row, index: int, column: str, hint: str = "") -> float:
    """Field ``index`` of ``row`` as a finite float; ``hint`` completes the error message."""
    try:
        value = float(row.fields[index])
    except ValueError:
        raise ConfigError(where(row), row.fields[index],
                          f"{column} must be a number{hint}") from None
    if not math.isfinite(value):
        raise ConfigError(where(row), row.fields[index], f"{column} must be finite")
    return value


def _require_columns(where: _Where, row: _Row, count: int, what: str) -> None:
    if len(row.fields) < count:
        raise ConfigError(where(row), " ".join(row.fields),
                          f"a {what} row needs {count} columns, got {len(row.fields)}")


@dataclass(frozen=True)
class _LineType:
    row: _Row
    diameter: float
    dry_mass: float
    ea: float
    ba: float
    cdn: float
    can: float
    cdax: float
    caax: float


@dataclass(frozen=True)
class _Point:
    row: _Row
    ident: int
    kind: str
    position: tuple[float, float, float]


@dataclass(frozen=True)
class _Line:
    row: _Row
    ident: int
    type_name: str
    ends: tuple[int, int]
    length: float
    segments: int


def _line_types(where: _Where, rows: list[_Row]) -> dict[str, _LineType]:
    """LINE TYPES: TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx."""
    names = ("Diam", "Mass/m", "EA", "BA/-zeta", "EI", "Cd", "Ca", "CdAx", "CaAx")
    types = {}
    for row in rows:
        _require_columns(where, row, 10, "LINE TYPES")
        d, m, ea, ba, ei, cd, ca, cdax, caax = (
            _number(where, row, i + 1, name, " (tables and viscoelastic properties are not "
                                             "supported)") for i, name in enumerate(names))
        if ei != 0.0:
            warnings.warn(f"{where(row)}: EI = {ei:g} N m^2 ignored (moorline has no bending "
                          f"stiffness)", stacklevel=2)
        types[row.fields[0]] = _LineType(row, d, m, ea, ba, cd, ca, cdax, caax)
    return types


def _attachment(where: _Where, row: _Row) -> str:
    """The kind of a point: "fixed", "coupled" or "free"."""
    word = row.fields[1].lower()
    if word in _FIXED:
        return "fixed"
    if word in _COUPLED:
        return "coupled"
    if word in _FREE:
        return "free"
    if word.startswith("body"):
        raise ConfigError(where(row), row.fields[1], "points on bodies are not supported")
    if word.startswith(("turbine", "vessel", "cpld")):
        raise ConfigError(where(row), row.fields[1],
                          "several fairleads (turbines, vessels) are not supported")
    raise ConfigError(where(row), row.fields[1],
                      "point attachment must be Fixed/Anchor, Coupled/Vessel or Free")


def _points(where: _Where, rows: list[_Row]) -> dict[int, _Point]:
    """POINTS: ID Attachment X Y Z M V CdA CA; a free point must be massless and dragless."""
    points = {}
    for row in rows:
        _require_columns(where, row, 9, "POINTS")
        ident = int(_number(where, row, 0, "ID"))
        kind = _attachment(where, row)
        x, y, z, mass, volume, cda = (_number(where, row, i, name) for i, name in
                                      zip(range(2, 8), ("X", "Y", "Z", "M", "V", "CdA")))
        if kind == "free" and (mass, volume, cda) != (0.0, 0.0, 0.0):
            raise ConfigError(where(row), " ".join(row.fields),
                              "free points with mass, volume or drag area (clump weights, "
                              "buoys) are not supported yet")
        points[ident] = _Point(row, ident, kind, (x, y, z))
    return points


def _point_id(where: _Where, row: _Row, token: str) -> int:
    """A line end's attachment: a point ID (``3``, ``P3`` or ``C3``); rods are errors."""
    match = re.fullmatch(r"[PpCc]?(\d+)", token)
    if match:
        return int(match.group(1))
    if token[:1] in "Rr":
        raise ConfigError(where(row), token, "lines attached to rods are not supported")
    raise ConfigError(where(row), token, "a line end must be a point ID")


def _lines(where: _Where, rows: list[_Row], types: dict[str, _LineType]) -> list[_Line]:
    """LINES: ID LineType AttachA AttachB UnstrLen NumSegs [Outputs]."""
    lines = []
    for row in rows:
        _require_columns(where, row, 6, "LINES")
        if row.fields[1] not in types:
            raise ConfigError(where(row), row.fields[1],
                              f"unknown line type; LINE TYPES has {', '.join(types)}")
        segments = _number(where, row, 5, "NumSegs")
        if segments < 1 or segments != int(segments):
            raise ConfigError(where(row), row.fields[5], "NumSegs must be a whole number >= 1")
        ends = (_point_id(where, row, row.fields[2]), _point_id(where, row, row.fields[3]))
        lines.append(_Line(row, int(_number(where, row, 0, "ID")), row.fields[1], ends,
                           _number(where, row, 4, "UnstrLen"), int(segments)))
    return lines


def _options(where: _Where, rows: list[_Row]) -> dict[str, tuple[str, _Row]]:
    """OPTIONS rows ``value name [description]``, keyed by the lower-case name.

    Warns about options moorline does not know or does not model.
    """
    options = {}
    for row in rows:
        _require_columns(where, row, 2, "OPTIONS")
        name = row.fields[1].lower()
        if name in _IGNORED_PHYSICS and row.fields[0] not in ("0", "0.0"):
            warnings.warn(f"{where(row)}: option {row.fields[1]} = {row.fields[0]} is ignored "
                          f"(moorline does not model it)", stacklevel=2)
        elif name not in _USED | _SOLVER | _IGNORED_PHYSICS:
            warnings.warn(f"{where(row)}: unknown option {row.fields[1]!r} ignored",
                          stacklevel=2)
        options[name] = (row.fields[0], row)
    return options


def _option(where: _Where, options: dict, names: tuple[str, ...],
            default: float | None) -> float | None:
    """The first of ``names`` given in OPTIONS, as a number, else ``default``."""
    for name in names:
        if name in options:
            row = options[name][1]
            return _number(where, row, 0, row.fields[1])
    return default


# ------------------------------------------------------------------ reading: the chain
def _single(where: _Where, points: dict[int, _Point], kind: str, role: str) -> _Point:
    """The one point of ``kind``; none or several is an error."""
    found = [p for p in points.values() if p.kind == kind]
    if not found:
        raise ConfigError(where(), None, f"POINTS needs one {role} point")
    if len(found) > 1:
        feature = "several fairleads" if kind == "coupled" else "several anchors (bridles)"
        raise ConfigError(where(found[1].row), " ".join(found[1].row.fields),
                          f"{feature} are not supported: one line from one padeye to one "
                          f"fairlead")
    return found[0]


def _chain(where: _Where, points: dict[int, _Point], lines: list[_Line]
           ) -> tuple[_Point, _Point, list[tuple[_Line, bool]]]:
    """Walk from the fixed point to the coupled one; return both and the lines in order,
    each with True where it runs from end B to end A."""
    if not lines:
        raise ConfigError(where(), None, "LINES needs at least one line")
    attached: dict[int, list[_Line]] = {ident: [] for ident in points}
    for line in lines:
        for end in line.ends:
            if end not in points:
                raise ConfigError(where(line.row), end, "line attached to an unknown point")
            attached[end].append(line)
    anchor = _single(where, points, "fixed", "Fixed/Anchor (padeye)")
    fairlead = _single(where, points, "coupled", "Coupled/Vessel (fairlead)")
    for point in points.values():
        wanted = 2 if point.kind == "free" else 1
        if len(attached[point.ident]) > wanted:
            raise ConfigError(where(point.row), " ".join(point.row.fields),
                              f"{len(attached[point.ident])} lines meet here: bridles and "
                              f"several lines are not supported")
        if len(attached[point.ident]) < wanted:
            raise ConfigError(where(point.row), " ".join(point.row.fields),
                              "point is not joined into one line from padeye to fairlead")
    ordered, current, previous = [], anchor.ident, None
    while current != fairlead.ident:
        line = next(l for l in attached[current] if l is not previous)
        flipped = line.ends[1] == current
        ordered.append((line, flipped))
        current, previous = line.ends[0 if flipped else 1], line
    if len(ordered) != len(lines):
        stray = next(l for l in lines if all(l is not o for o, _ in ordered))
        raise ConfigError(where(stray.row), " ".join(stray.row.fields),
                          "line is not on the chain from the padeye to the fairlead: several "
                          "lines are not supported")
    return anchor, fairlead, ordered


def _section(line: _Line, kind: _LineType) -> Section:
    """One MoorDyn line as a Section (conversions in the module docstring)."""
    segment = line.length / line.segments
    damping = kind.ba
    if damping < 0:
        damping = -kind.ba * segment * math.sqrt(kind.ea * kind.dry_mass)
    return Section(length=line.length, diameter=kind.diameter, axial_stiffness=kind.ea,
                   dry_mass=kind.dry_mass, cdn=kind.cdn, cdt=math.pi * kind.cdax,
                   can=kind.can, cat=kind.caax, segment_length=segment,
                   axial_damping=damping, name=f"{line.type_name} (line {line.ident})")


def _soil(where: _Where, options: dict) -> Soil | None:
    """A Soil from the Soil* extension options, None when there are none."""
    given = {field: _option(where, options, (name.lower(),), None)
             for name, field in SOIL_OPTIONS.items() if name.lower() in options}
    flag = _option(where, options, (SOIL_DYNAMIC_BEARING.lower(),), None)
    if flag is not None:
        if flag not in (0.0, 1.0):
            raise ConfigError(where(options[SOIL_DYNAMIC_BEARING.lower()][1]), flag,
                              f"{SOIL_DYNAMIC_BEARING} must be 1 (paper) or 0 (without N_c)")
        given["dynamic_bearing"] = "paper" if flag else "without-nc"
    return Soil(**given) if given else None


def _environment(where: _Where, options: dict) -> Environment:
    depth = _option(where, options, ("wtrdpth",), None)
    if depth is None:
        raise ConfigError(where(), None, "OPTIONS must give WtrDpth (water depth) [m]")
    return Environment(water_depth=depth,
                       water_density=_option(where, options, ("rho", "wtrdnsty"), 1025.0),
                       gravity=_option(where, options, ("g", "gravity"), 9.80665))


def read_moordyn_deck(path: str | Path) -> MoorDynDeck:
    """Read a MoorDyn v2 input file describing one line.

    Parameters
    ----------
    path : str or Path
        The input file (``.dat`` or ``.txt``).

    Returns
    -------
    MoorDynDeck
        The line model, MoorDyn's ``dtM`` [s] and the MoorDyn IDs of the fairlead and lines.

    Raises
    ------
    ConfigError
        On a malformed row, a feature moorline does not model (named with the file's line
        number), or an invalid line.
    """
    path = Path(path)
    where = _Where(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError("config", str(path), f"not a UTF-8 text file: {exc}") from None
    rows, title = _rows_by_section(text.splitlines())
    for kind, feature in _UNSUPPORTED.items():
        if rows.get(kind):
            row = rows[kind][0]
            raise ConfigError(where(row), " ".join(row.fields), f"{feature} are not supported")
    types = _line_types(where, rows.get("types", []))
    points = _points(where, rows.get("points", []))
    lines = _lines(where, rows.get("lines", []), types)
    options = _options(where, rows.get("options", []))
    anchor, fairlead, ordered = _chain(where, points, lines)
    environment = _environment(where, options)
    soil = _soil(where, options)
    if soil is None and anchor.position[2] < environment.mudline - 1e-9:
        raise ConfigError(where(anchor.row), " ".join(anchor.row.fields),
                          f"the padeye is below WtrDpth ({environment.water_depth:g} m): give "
                          f"the Soil* options (moorline's extension) for an embedded padeye")
    sections = []
    for line, _ in ordered:
        try:
            sections.append(_section(line, types[line.type_name]))
        except ConfigError as exc:
            raise exc.within(where(line.row)) from None
    model = LineModel(
        sections=sections,
        anchor=anchor.position, fairlead=fairlead.position, environment=environment,
        soil=soil,
        seabed=Seabed(stiffness=_option(where, options, ("kbot",), DEFAULT_SEABED_STIFFNESS),
                      damping=_option(where, options, ("cbot",), DEFAULT_SEABED_DAMPING)),
        name=path.stem, description=title)
    return MoorDynDeck(model=model, dt_max=_option(where, options, ("dtm",), None),
                       fairlead_point=fairlead.ident,
                       line_ids=tuple(line.ident for line, _ in ordered),
                       flipped=tuple(flipped for _, flipped in ordered))


def read_moordyn(path: str | Path) -> LineModel:
    """The line model of a MoorDyn v2 input file (see :func:`read_moordyn_deck`)."""
    return read_moordyn_deck(path).model


# ------------------------------------------------------------------ writing
#: Courant number of the default dtM: dtM = CFL * min(segment length / axial wave speed).
DEFAULT_CFL = 0.25


def moordyn_time_step(mesh: Mesh) -> float:
    """A stable explicit time step for MoorDyn's RK4 on ``mesh`` [s].

    ``DEFAULT_CFL * min(L_j / c_j)`` with the axial wave speed ``c_j = sqrt(EA_j / m_j)``
    (dry mass): the highest axial mode of a segment chain has ``omega = 2 c / L``, so
    ``omega * dtM = 0.5``, well inside RK4's stability limit of 2.8 on the imaginary axis.
    """
    wave_speed = np.sqrt(mesh.axial_stiffness / mesh.dry_mass)
    return float(DEFAULT_CFL * np.min(mesh.length / wave_speed))


def _runs(mesh: Mesh) -> list[tuple[int, int, float]]:
    """Runs of equal segments in one section: (section index, segment count, run length)."""
    runs: list[list] = []
    for j in range(mesh.n_segments):
        section, length = int(mesh.section[j]), float(mesh.length[j])
        if runs and runs[-1][0] == section and runs[-1][2] == length:
            runs[-1][1] += 1
        else:
            runs.append([section, 1, length])
    return [(section, count, count * length) for section, count, length in runs]


def _junctions(model: LineModel, mesh: Mesh, nodes: list[int],
               positions: np.ndarray | None) -> np.ndarray:
    """Positions of the nodes ``nodes`` [m], rounded to the micrometre: taken from
    ``positions`` (every node of the line, e.g. a static solution), or on the chord."""
    if positions is None:
        share = mesh.arc_length[nodes] / mesh.arc_length[-1]
        return model.anchor + share[:, None] * (model.fairlead - model.anchor)
    positions = np.asarray(positions, dtype=float)
    if positions.shape != (mesh.n_nodes, 3) or not np.all(np.isfinite(positions)):
        raise ConfigError("positions", positions.shape,
                          f"must be the {mesh.n_nodes} node positions (n, 3) of the line [m]")
    return np.round(positions[nodes], 6) + 0.0


def _type_names(model: LineModel) -> list[str]:
    """One unique MoorDyn type name per section (no spaces)."""
    names = []
    for i, section in enumerate(model.sections):
        name = re.sub(r"\W+", "_", section.name).strip("_") or f"section{i + 1}"
        names.append(name if name not in names else f"{name}_{i + 1}")
    return names


def _fmt(value: float) -> str:
    """Shortest text that reads back as the same float."""
    return repr(float(value))


def _type_rows(model: LineModel, names: list[str]) -> list[str]:
    rows = ["TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx",
            "(name) (m) (kg/m) (N) (N-s/-) (N-m^2) (-) (-) (-) (-)"]
    rho = model.environment.water_density
    for name, s in zip(names, model.sections):
        rows.append(" ".join([name, *map(_fmt, (
            s.diameter, s.masses(rho)[0], s.axial_stiffness, s.axial_damping, 0.0, s.cdn, s.can,
            s.cdt / math.pi, s.cat))]))
    return rows


def _point_rows(model: LineModel, junctions: np.ndarray) -> list[str]:
    rows = ["ID Attachment X Y Z M V CdA CA", "(#) (-) (m) (m) (m) (kg) (m^3) (m^2) (-)"]
    ends = [("Fixed", model.anchor), *(("Free", p) for p in junctions),
            ("Coupled", model.fairlead)]
    for ident, (kind, p) in enumerate(ends, start=1):
        rows.append(" ".join([str(ident), kind, *map(_fmt, p), "0", "0", "0", "0"]))
    return rows


def _line_rows(runs: list[tuple[int, int, float]], names: list[str]) -> list[str]:
    rows = ["ID LineType AttachA AttachB UnstrLen NumSegs Outputs",
            "(#) (name) (#) (#) (m) (-) (-)"]
    for ident, (section, count, length) in enumerate(runs, start=1):
        rows.append(f"{ident} {names[section]} {ident} {ident + 1} {_fmt(length)} {count} -")
    return rows


def _option_rows(model: LineModel, dt: float, options: Mapping[str, object]) -> list[str]:
    env = model.environment
    values: dict[str, object] = {
        "dtM": _fmt(dt), "tScheme": "RK4", "WtrDpth": _fmt(env.water_depth),
        "rho": _fmt(env.water_density), "g": _fmt(env.gravity),
        "kBot": _fmt(model.seabed.stiffness), "cBot": _fmt(model.seabed.damping)}
    rows = []
    if model.soil is not None:
        rows += ["# Soil omitted in MoorDyn, which has no soil model: the Soil* options below",
                 "# are moorline's extension (MoorDyn warns 'Unrecognized option' and ignores",
                 "# them). A padeye below WtrDpth makes MoorDyn lower its seabed to the",
                 "# padeye (it warns), so MoorDyn runs this deck as a line without soil."]
        values.update({option: _fmt(getattr(model.soil, field))
                       for option, field in SOIL_OPTIONS.items()})
        values[SOIL_DYNAMIC_BEARING] = "1" if model.soil.dynamic_bearing == "paper" else "0"
    lower = {name.lower(): name for name in values}
    for name, value in options.items():
        values.pop(lower.get(name.lower(), name), None)
        values[name] = value
    return rows + [f"{value} {name}" for name, value in values.items()]


def write_moordyn(model: LineModel, path: str | Path, *, positions: np.ndarray | None = None,
                  dt_max: float | None = None,
                  options: Mapping[str, object] | None = None) -> None:
    """Write ``model`` as a MoorDyn v2 input file that MoorDyn runs.

    Every run of equal segments of a section becomes one MoorDyn line (the fine zone of
    ``model.mesh`` is a line of its own), joined by massless Free points, so that
    :func:`read_moordyn` gives back the same discretisation. The soil cannot be modelled by
    MoorDyn: it is written as the Soil* extension options with a comment.

    Parameters
    ----------
    model : LineModel
        The line; a current profile cannot be written (MoorDyn reads currents from files).
    path : str or Path
        The file to write.
    positions : ndarray (n_nodes, 3), optional  [m]
        Node positions of the line (``discretise(model)``'s nodes, e.g. the static
        equilibrium's), where the Free points are placed so that MoorDyn's initial-condition
        solver starts near them; default: on the chord from padeye to fairlead.
    dt_max : float, optional  [s]
        MoorDyn's ``dtM``; default :func:`moordyn_time_step` of the mesh.
    options : mapping, optional
        Further OPTIONS rows ``name -> value`` (e.g. ``{"ICgenDynamic": 1}``); a name that
        the writer also sets (case-insensitively) replaces its value. The writer sets
        ``dtM``, ``tScheme RK4`` (MoorDyn's default RK2 amplifies undamped axial modes),
        ``WtrDpth``, ``rho``, ``g``, ``kBot``, ``cBot`` and the Soil* options.

    Raises
    ------
    ConfigError
        When the model has a current profile, ``dt_max`` is not positive or ``positions``
        are not the line's nodes.
    """
    if model.environment.current is not None:
        raise ConfigError("environment.current", "profile",
                          "a current cannot be written to a MoorDyn input file")
    if dt_max is not None and not (math.isfinite(dt_max) and dt_max > 0):
        raise ConfigError("dt_max", dt_max, "must be a positive number of seconds")
    mesh = discretise(model)
    runs = _runs(mesh)
    nodes = np.cumsum([count for _, count, _ in runs])[:-1].tolist()
    names = _type_names(model)
    title = f"{model.name}: {model.description}" if model.description else model.name
    text = "\n".join([
        "--------------------- MoorDyn Input File ------------------------------------",
        f"{title} (written by moorline; SI units, z = 0 at still water, z up)",
        "---------------------- LINE TYPES -----------------------------------",
        *_type_rows(model, names),
        "---------------------- POINTS ---------------------------------------",
        *_point_rows(model, _junctions(model, mesh, nodes, positions)),
        "---------------------- LINES ----------------------------------------",
        *_line_rows(runs, names),
        "---------------------- OPTIONS --------------------------------------",
        *_option_rows(model, moordyn_time_step(mesh) if dt_max is None else dt_max,
                      options or {}),
        "---------------------- OUTPUTS --------------------------------------",
        f"FairTen{len(runs)}", "AnchTen1",
        "------------------------- need this line ----------------------------", ""])
    Path(path).write_text(text, encoding="utf-8")
