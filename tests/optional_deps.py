"""Optional test dependencies, loud under CI.

``require(name)`` replaces ``pytest.importorskip``: on a developer's machine a missing
optional dependency (fmpy, pythonfmu, moordyn, libcosimpy, moorpy) skips the tests that
need it, but under CI (``CI=true`` in the environment, as CI services set it) it is an
error: a failed install must not silently drop every FMU or MoorDyn check.
"""
from __future__ import annotations

import importlib
import os
from types import ModuleType

import pytest

#: The optional dependencies of the tests (pyproject's ``test`` extra).
OPTIONAL = ("fmpy", "pythonfmu", "moordyn", "libcosimpy", "moorpy", "distributed")


def in_ci() -> bool:
    """Whether the tests run under CI (``CI`` set to true, 1 or yes)."""
    return os.environ.get("CI", "").strip().lower() in ("true", "1", "yes")


def require(name: str) -> ModuleType:
    """Import ``name``; if it cannot be imported, skip, or fail under CI.

    A module that is installed but cannot load (libcosimpy's native library: OSError) counts
    as missing too.
    """
    try:
        return importlib.import_module(name)
    except (ImportError, OSError) as exc:
        message = f"optional test dependency {name!r} cannot be imported: {exc}"
        if in_ci():
            pytest.fail(f"{message} (CI=true: install the 'test' extra)", pytrace=False)
        pytest.skip(message, allow_module_level=True)
