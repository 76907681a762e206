"""Fields of a case that a sweep varies: a line model's field by its dotted path, and the
solver options."""
from __future__ import annotations

import re
from dataclasses import fields, replace
from typing import Any

from ..errors import ConfigError
from ..model import LineModel
from ..runs import SolverOptions

_MODEL_PARTS = ("environment", "soil", "seabed", "mesh")
_SECTION = re.compile(r"sections\[(\d+)\]\.(\w+)$")
#: The error of an unknown varied name of a line case.
_UNKNOWN = ("unknown field; vary motion.<field>, duration, output_dt, window, solver.<option>, "
            "environment.<field>, soil.<field>, seabed.<field>, mesh.<field> or "
            "sections[i].<field>")


def with_model_field(model: LineModel, name: str, value, unknown: str = _UNKNOWN) -> LineModel:
    """``model`` with the field at dotted path ``name`` set to ``value`` (``unknown``: the
    error of a name that is no model field)."""
    match = _SECTION.match(name)
    if match:
        index, key = int(match.group(1)), match.group(2)
        if index >= len(model.sections):
            raise ConfigError(name, value, f"the line has {len(model.sections)} sections")
        section = model.sections[index]
        if key not in {f.name for f in fields(section)}:
            raise ConfigError(name, value, "unknown section field")
        try:
            changed = replace(section, **{key: value})
        except ConfigError as exc:
            raise exc.within(f"sections[{index}]") from None
        return replace(model, sections=[*model.sections[:index], changed,
                                        *model.sections[index + 1:]])
    part, _, key = name.partition(".")
    if part not in _MODEL_PARTS or not key:
        raise ConfigError(name, value, unknown)
    current = getattr(model, part)
    if current is None:
        raise ConfigError(name, value, f"the line has no [{part}]")
    if key not in {f.name for f in fields(current)}:
        raise ConfigError(name, value, f"unknown {part} field")
    return replace(model, **{part: replace(current, **{key: value})})


def solver_options(solver: Any, varied: dict) -> SolverOptions:
    """``base.solver`` (a table) with the varied ``solver.<option>`` values set."""
    if not isinstance(solver, dict):
        raise ConfigError("base.solver", solver, "must be a table of solver options")
    options = {**solver, **varied}
    try:
        return SolverOptions(**options)
    except TypeError as exc:
        raise ConfigError("base.solver", options, str(exc)) from None
