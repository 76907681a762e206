"""The sweep spec (TOML): a base case and the parameters to vary, as validated cases.

The schema is in :mod:`moorline.sweep`. This module reads the spec, the grid of ``[vary]``,
the explicit case table and the line cases' fields and motions; the mooring-system base
case is :mod:`moorline.sweep.system_spec`.
"""
from __future__ import annotations

import csv
import itertools
import math
from dataclasses import fields
from pathlib import Path
from typing import Any, Callable

from ..errors import ConfigError
from ..model import LineModel
from ..motions import Harmonic, MotionTable, Surge
from ..runs import LoadCase
from .fields import solver_options, with_model_field
from .runner import SweepCase

_MOTIONS = {"surge": Surge, "harmonic": Harmonic}
#: Directions of a surge-kind motion's ``dof`` (before its ``heading``).
_DOFS = {"surge": (1.0, 0.0, 0.0), "sway": (0.0, 1.0, 0.0), "heave": (0.0, 0.0, 1.0)}
_BASE_KEYS = ("line", "duration", "output_dt", "solver", "motion", "fairlead_path", "window")
_SPEC_KEYS = ("base", "vary", "table")


def _motion_files(name: str, value: dict, folder: Path) -> list:
    """The motion files of ``{folder = "DIR", pattern = "*.csv"}`` (relative to the spec)."""
    if name != "motion.file":
        raise ConfigError(f"vary.{name}", value, "a folder of files varies motion.file only")
    unknown = set(value) - {"folder", "pattern"}
    if unknown:
        raise ConfigError(f"vary.{name}.{sorted(unknown)[0]}", value[sorted(unknown)[0]],
                          "unknown key; a folder is {folder = \"DIR\", pattern = \"*.csv\"}")
    where, pattern = value["folder"], value.get("pattern", "*.csv")
    if not isinstance(where, str) or not isinstance(pattern, str):
        raise ConfigError(f"vary.{name}.folder", where, "folder and pattern must be strings")
    if not (folder / where).is_dir():
        raise ConfigError(f"vary.{name}.folder", where, "must be a folder (relative to the "
                                                        "spec)")
    found = sorted(p.relative_to(folder).as_posix() for p in (folder / where).glob(pattern)
                   if p.is_file())
    if not found:
        raise ConfigError(f"vary.{name}.pattern", pattern, f"matches no file in {where}")
    return found


def _values(name: str, value, folder: Path = Path(".")) -> list:
    """A list of values, a range ``{from, to, count}`` (inclusive, evenly spaced), or for
    ``motion.file`` a folder ``{folder, pattern}`` (its matching files, sorted)."""
    if isinstance(value, dict) and "folder" in value:
        return _motion_files(name, value, folder)
    if isinstance(value, dict):
        if set(value) != {"from", "to", "count"}:
            raise ConfigError(f"vary.{name}", value, "a range is {from = A, to = B, count = N}")
        count = value["count"]
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise ConfigError(f"vary.{name}.count", count, "must be a whole number >= 1")
        lo, hi = value["from"], value["to"]
        for v in (lo, hi):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ConfigError(f"vary.{name}", value, "from and to must be finite numbers")
        return [lo + (hi - lo) * k / (count - 1) if count > 1 else lo for k in range(count)]
    if not isinstance(value, list) or not value:
        raise ConfigError(f"vary.{name}", value, "must be a non-empty list or a range "
                                                 "{from, to, count}")
    return value


def _motion_table(options: dict, folder: Path, where: str) -> MotionTable:
    """``kind = "table"``: a motion file (``file``, relative to the spec), with
    ``interpolation`` and ``relative`` as :meth:`MotionTable.from_csv`."""
    allowed = ("file", "interpolation", "relative")
    for key in options:
        if key not in allowed:
            raise ConfigError(f"{where}.{key}", options[key],
                              f"unknown table field; allowed: {', '.join(allowed)}")
    file = options.get("file")
    if not isinstance(file, str):
        raise ConfigError(f"{where}.file", file, "required: a CSV file time, x, y, z")
    if not (folder / file).is_file():
        raise ConfigError(f"{where}.file", file, "must be a file (relative to the spec)")
    return MotionTable.from_csv(folder / file,       # its errors name motion.<field>
                                interpolation=options.get("interpolation", "linear"),
                                relative=options.get("relative", False))


def _motion(table: dict, where: str = "base.motion", folder: Path = Path(".")):
    if not isinstance(table, dict):
        raise ConfigError(where, table, "must be a table with kind = \"surge\", "
                                        "\"harmonic\" or \"table\"")
    options = dict(table)
    kind = options.pop("kind", "surge")
    if kind == "table":
        return _motion_table(options, folder, where)
    heading = options.pop("heading", None)
    dof = options.pop("dof", None)
    if kind not in _MOTIONS:
        raise ConfigError(f"{where}.kind", kind,
                          f"must be one of {', '.join(_MOTIONS)}, table")
    if dof is not None:
        if kind != "surge":
            raise ConfigError(f"{where}.dof", dof, "only a surge-kind motion has a dof "
                                                   "(a harmonic sets each axis' amplitude)")
        if dof not in _DOFS:
            raise ConfigError(f"{where}.dof", dof, f"must be one of {', '.join(_DOFS)}")
        options["direction"] = _DOFS[dof]
    cls = _MOTIONS[kind]
    known = {f.name for f in fields(cls)}
    for key in options:
        if key not in known:
            raise ConfigError(f"{where}.{key}", options[key],
                              f"unknown {kind} field; allowed: {', '.join(sorted(known))}"
                              + (", heading, dof" if kind == "surge" else ""))
    if heading is not None:
        if kind != "surge":
            raise ConfigError(f"{where}.heading", heading, "only a surge has a heading")
        if isinstance(heading, bool) or not isinstance(heading, (int, float)):
            raise ConfigError(f"{where}.heading", heading, "must be a number of degrees")
        if dof == "heave":
            raise ConfigError(f"{where}.heading", heading, "a heave has no heading")
        x, y, _ = _DOFS[dof or "surge"]
        c, s = math.cos(math.radians(heading)), math.sin(math.radians(heading))
        options["direction"] = (c * x - s * y, s * x + c * y, 0.0)
    try:
        return cls(**options)
    except TypeError as exc:
        raise ConfigError(where, table, str(exc)) from None
    except ConfigError as exc:
        raise exc.within(where) from None


def _cell(text: str):
    """A value of a case table's cell: an integer, a number, true/false, or the text."""
    text = text.strip()
    if text.lower() in ("true", "false"):
        return text.lower() == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _table(name, folder: Path) -> list[tuple[str, tuple[tuple[str, Any], ...]]]:
    """The rows of an explicit case table (CSV: a header of varied names, one case a row),
    each as (where, ((name, value), ...))."""
    if not isinstance(name, str):
        raise ConfigError("table", name, "must be a CSV file of cases (relative to the spec)")
    path = folder / name
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            lines = [row for row in csv.reader(fh) if any(cell.strip() for cell in row)]
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError("table", name, f"a readable CSV file of cases ({exc})") from None
    if len(lines) < 2:
        raise ConfigError("table", name, "must have a header of varied names and one case "
                                         "a row")
    header = [cell.strip() for cell in lines[0]]
    if any(not h for h in header) or len(set(header)) != len(header):
        raise ConfigError(f"{name}:1", ",".join(lines[0]), "the header needs distinct, "
                                                           "non-empty names")
    rows = []
    for number, cells in enumerate(lines[1:], start=2):
        if len(cells) != len(header):
            raise ConfigError(f"{name}:{number}", ",".join(cells),
                              f"must have {len(header)} values ({', '.join(header)})")
        rows.append((f"{name}:{number}", tuple(zip(header, map(_cell, cells)))))
    return rows


def cases_from_spec(spec: dict, folder: Path = Path(".")) -> list[SweepCase]:
    """The cases of a parsed sweep spec (see :mod:`moorline.sweep`), each validated.

    Raises
    ------
    ConfigError  naming the field and value of the first invalid entry.
    """
    for key in spec:
        if key not in _SPEC_KEYS:
            raise ConfigError(key, spec[key], "unknown key; a spec has [base], [vary] and "
                                              "table = \"cases.csv\"")
    base = spec.get("base")
    if not isinstance(base, dict):
        raise ConfigError("base", base, "required: a table with line (or system), duration "
                                        "and motion")
    if "system" in base:
        from .system_spec import system_builder

        if "line" in base:
            raise ConfigError("base.line", base["line"], "give line (one line) or system (a "
                                                         "mooring system), not both")
        build = system_builder(base, folder)
    else:
        build = _line_builder(base, folder)
    vary = spec.get("vary", {})
    if not isinstance(vary, dict):
        raise ConfigError("vary", vary, "must be a table of dotted names and value lists")
    grid = {name: _values(name, value, folder) for name, value in vary.items()}
    table = _table(spec["table"], folder) if "table" in spec else [("", ())]
    for name, _ in table[0][1]:
        if name in grid:
            raise ConfigError(f"vary.{name}", vary[name], f"also a column of {spec['table']}; "
                                                          "vary it in one place")
    cases = []
    for where, row in table:
        for combination in itertools.product(*grid.values()):
            varied = row + tuple(zip(grid, combination))
            try:
                case = build(varied)
            except ConfigError as exc:
                if not where:
                    raise
                raise ConfigError(exc.field, exc.value, f"{exc.allowed} (case {where})") \
                    from None
            cases.append(SweepCase(case, varied))
    return cases


def _line_builder(base: dict, folder: Path) -> Callable[[tuple], LoadCase]:
    """The builder of a line base case: ``varied`` (name, value) pairs -> LoadCase."""
    from ..io.config import _table as check_keys, load_config

    check_keys(base, "base", _BASE_KEYS, ("line", "duration", "motion"))
    line = base["line"]
    if not isinstance(line, str):
        raise ConfigError("base.line", line, "must be a bundled case name or a file path")
    if (folder / line).is_file():
        line = str(folder / line)
    model = load_config(line)
    solver_options(base.get("solver", {}), {})
    return lambda varied: _case(model, base, varied, folder)


def _case(model: LineModel, base: dict, varied: tuple, folder: Path) -> LoadCase:
    """The load case of ``base`` with the ``varied`` (name, value) pairs set."""
    case_model = model
    motion = dict(base["motion"]) if isinstance(base["motion"], dict) else base["motion"]
    options = dict(base)
    solver = {}
    for name, value in varied:
        if name.startswith("motion."):
            if not isinstance(motion, dict):
                raise ConfigError("base.motion", motion, "must be a table")
            motion[name[len("motion."):]] = value
        elif name.startswith("solver."):
            solver[name[len("solver."):]] = value
        elif name in ("duration", "output_dt", "window"):
            options[name] = value
        else:
            case_model = with_model_field(case_model, name, value)
    solver_value = solver_options(base.get("solver", {}), solver)
    kwargs = {k: options[k] for k in ("output_dt", "fairlead_path", "window") if k in options}
    return LoadCase(line=case_model, motion=_motion(motion, folder=folder),
                    duration=options["duration"], solver=solver_value, **kwargs)


def load_spec(path: str | Path) -> list[SweepCase]:
    """The cases of the sweep spec file ``path`` (TOML)."""
    from ..io.config import _parse

    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError("spec", str(path), f"a readable TOML file ({exc.strerror})") from None
    return cases_from_spec(_parse(text, str(path)), path.parent)
