"""A sweep spec whose base case is a mooring system (``base.system``): the system, its
6-DOF motion and the dotted paths into the system configuration, as validated
:class:`~moorline.sweep.system_case.SystemCase`.

The varied names of a system case: ``motion.<field>`` (``dof``, ``amplitude``, ``period``,
``heading``, ``ramp_periods``; ``file`` of a pose table), ``duration``, ``output_dt``,
``window``, ``solver.<option>``, ``pattern.<field>`` (a system TOML with a ``[pattern]``:
``fairlead_radius``, ``anchor_radius``, ``headings_deg``, ...), ``line.<field>`` (the same
change on every line) and ``lines[i].<field>`` (line i, from 0), where ``<field>`` is a
line model's dotted path (``sections[0].length``, ``soil.su_gradient``, ...).
"""
from __future__ import annotations

import copy
import re
from dataclasses import fields, replace
from pathlib import Path
from typing import Any, Callable

from ..errors import ConfigError
from ..io.config import _table
from ..system.model import MooringSystem
from .fields import solver_options, with_model_field
from .system_case import PoseHarmonic, PoseTable, SystemCase

_BASE_KEYS = ("system", "duration", "output_dt", "solver", "motion", "window")
_LINES = re.compile(r"lines\[(\d+)\]\.(.+)$")
_LINE_UNKNOWN = ("unknown line field; a line's fields are environment.<field>, soil.<field>, "
                 "seabed.<field>, mesh.<field> and sections[i].<field>")
_UNKNOWN = ("unknown field; a system case varies motion.<field>, duration, output_dt, window, "
            "solver.<option>, pattern.<field>, line.<line field> (every line) or "
            "lines[i].<line field>")


def system_builder(base: dict, folder: Path) -> Callable[[tuple], SystemCase]:
    """The builder of a system base case: ``varied`` (name, value) pairs -> SystemCase."""
    _table(base, "base", _BASE_KEYS, ("system", "duration", "motion"))
    source = base["system"]
    if not isinstance(source, str):
        raise ConfigError("base.system", source, "must be a bundled system name or a file "
                                                 "path")
    system, data, data_folder = _load(source, folder)
    solver_options(base.get("solver", {}), {})
    return lambda varied: _system_case(system, data, data_folder, base, varied, folder)


def _load(source: str, folder: Path) -> tuple[MooringSystem, dict | None, Path | None]:
    """The system, its configuration mapping (None for a MoorDyn deck) and the folder its
    relative paths are in."""
    from ..io.config import _parse, config_text, is_moordyn_deck
    from ..system.config import _systems_folder, load_system

    path = folder / source
    if path.is_file():
        system = load_system(str(path))
        data = None if is_moordyn_deck(path) else _parse(config_text(path, source), source)
        return system, data, path.parent
    try:
        system = load_system(source)
    except ConfigError as exc:
        if exc.field == "config" and exc.value == source:     # neither bundled nor a file
            raise ConfigError("base.system", source, exc.allowed + " (relative to the "
                                                                    "spec)") from None
        raise
    bundled = _systems_folder() / f"{source}.toml"
    data = _parse(bundled.read_text(encoding="utf-8"), source) if bundled.is_file() else None
    return system, data, None


def _system_case(system: MooringSystem, data: dict | None, data_folder: Path | None,
                 base: dict, varied: tuple, folder: Path) -> SystemCase:
    """The case of ``base`` with the ``varied`` (name, value) pairs set."""
    motion = base["motion"]
    if not isinstance(motion, dict):
        raise ConfigError("base.motion", motion, "must be a table: dof, amplitude, period "
                                                 "(heading) or kind = \"table\", file")
    motion, options, solver, pattern, line_changes = dict(motion), dict(base), {}, {}, []
    for name, value in varied:
        if name.startswith("motion."):
            motion[name[len("motion."):]] = value
        elif name.startswith("solver."):
            solver[name[len("solver."):]] = value
        elif name in ("duration", "output_dt", "window"):
            options[name] = value
        elif name.startswith("pattern."):
            pattern[name[len("pattern."):]] = (name, value)
        elif name.startswith("line.") or _LINES.match(name):
            line_changes.append((name, value))
        else:
            raise ConfigError(name, value, _UNKNOWN)
    if pattern:
        system = _with_pattern(system, data, data_folder, pattern)
    for name, value in line_changes:
        system = _with_line_field(system, name, value)
    kwargs = {k: options[k] for k in ("output_dt", "window") if k in options}
    try:
        return SystemCase(system=system, motion=pose_motion(motion, folder),
                          duration=options["duration"],
                          solver=solver_options(base.get("solver", {}), solver), **kwargs)
    except ConfigError as exc:
        if exc.field in ("duration", "output_dt", "window"):
            raise exc.within("base") from None
        raise


def _with_pattern(system: MooringSystem, data: dict | None, data_folder: Path | None,
                  pattern: dict) -> MooringSystem:
    """The system rebuilt from its configuration with ``pattern`` fields changed."""
    from ..system.config import system_from_dict

    name, value = next(iter(pattern.values()))
    if data is None or "pattern" not in data:
        raise ConfigError(name, value, "the system has no [pattern] (only a system TOML "
                                       "with a [pattern] table has these fields)")
    changed = copy.deepcopy(data)
    if not isinstance(changed["pattern"], dict):
        raise ConfigError("pattern", changed["pattern"], "must be a table")
    changed["pattern"].update({key: v for key, (_, v) in pattern.items()})
    return system_from_dict(changed, default_name=system.name, folder=data_folder)


def _with_line_field(system: MooringSystem, name: str, value: Any) -> MooringSystem:
    """``system`` with the line field ``line.<path>`` (every line) or ``lines[i].<path>``
    set to ``value``."""
    match = _LINES.match(name)
    if match:
        index, inner = int(match.group(1)), match.group(2)
        if index >= system.n_lines:
            raise ConfigError(name, value, f"the system has {system.n_lines} lines "
                                           f"(lines[0] .. lines[{system.n_lines - 1}])")
        indices, prefix = [index], f"lines[{index}]"
    else:
        indices, prefix, inner = range(system.n_lines), "line", name[len("line."):]
    lines = list(system.lines)
    try:
        for i in indices:
            lines[i] = with_model_field(lines[i], inner, value, _LINE_UNKNOWN)
    except ConfigError as exc:          # the field itself, or what it makes invalid
        raise ConfigError(name, value, exc.allowed if exc.field == inner else
                          f"makes {prefix}.{exc.field} = {exc.value!r}: {exc.allowed}") \
            from None
    try:
        return replace(system, lines=tuple(lines))
    except ConfigError as exc:
        raise ConfigError(name, value, f"{exc.field}: {exc.allowed}") from None


def pose_motion(table: dict, folder: Path = Path("."), where: str = "base.motion"):
    """A :class:`PoseHarmonic` (``kind = "harmonic"``, the default: ``dof``, ``amplitude``
    [m or rad], ``period`` [s], ``heading`` [deg], ``ramp_periods``) or a
    :class:`PoseTable` (``kind = "table"``, ``file``: a CSV ``time,x,y,z,roll,pitch,yaw``
    relative to the spec)."""
    options = dict(table)
    kind = options.pop("kind", "harmonic")
    if kind == "table":
        for key in options:
            if key != "file":
                raise ConfigError(f"{where}.{key}", options[key], "unknown pose table field; "
                                                                  "allowed: file")
        file = options.get("file")
        if not isinstance(file, str):
            raise ConfigError(f"{where}.file", file, "required: a CSV file time,x,y,z,roll,"
                                                     "pitch,yaw (SI)")
        if not (folder / file).is_file():
            raise ConfigError(f"{where}.file", file, "must be a file (relative to the spec)")
        try:
            return PoseTable.from_csv(folder / file, source=file)
        except ConfigError as exc:
            raise ConfigError(f"{where}.file", file, exc.allowed) from None
    if kind != "harmonic":
        raise ConfigError(f"{where}.kind", kind, "must be harmonic (a dof) or table (a pose "
                                                 "file)")
    _table(options, where, tuple(f.name for f in fields(PoseHarmonic)), ("amplitude", "period"))
    try:
        return PoseHarmonic(**{"dof": "surge", **options})
    except ConfigError as exc:
        raise exc.within(where) from None
