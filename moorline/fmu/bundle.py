"""Load the moorline package bundled in an FMU's resources, whatever the process holds.

pythonfmu imports an FMU's slave module by name into the host's one Python interpreter and
puts the instance's resources folder at the front of ``sys.path`` for every instance. A
plain ``import moorline`` in the slave would therefore run whichever moorline the process
met first: the host's own (pip-installed) one, or the copy of the first FMU extracted, of
another version or config, possibly from a folder the master has deleted since. Instead
:func:`load` executes ``<resources>/moorline`` under a module name of its own
(``moorline_fmu_<digest of the folder>``), so that every package copy is separate and the
package's relative imports stay inside it, and imports all its modules at once
(instantiation), so that nothing is loaded later from a folder that may be gone.

The package's log messages while it loads (the kernels' cache fallbacks, see
:mod:`moorline.kernels.cache`) are kept in the package's ``FMU_LOAD_MESSAGES`` instead of
going to the host's stderr; the first instance reports them to the master's logger.

This file is executed by the slave modules in ``fmu_src/`` straight from the resources
(``importlib`` by file path) and so uses the standard library only.
"""
from __future__ import annotations

import hashlib
import importlib
import importlib.util
import logging
import sys
from contextlib import contextmanager
from pathlib import Path
from types import ModuleType

PREFIX = "moorline_fmu_"
#: Modules not imported at instantiation: the command line's entry point runs on import.
SKIP = {"__main__"}


def package_name(resources) -> str:
    """The module name of the package bundled in ``resources``."""
    root = str(Path(resources).resolve() / "moorline")
    return PREFIX + hashlib.sha1(root.encode("utf-8")).hexdigest()[:16]


def load(resources) -> ModuleType:
    """The moorline package in ``resources``, loaded (once per folder) under its own name.

    Raises
    ------
    ImportError  when the folder holds no package or one of its modules fails to import
    (a module of an optional dependency that is missing is skipped).
    """
    _unlist(resources)
    root = Path(resources).resolve() / "moorline"
    name = package_name(resources)
    package = sys.modules.get(name)
    if package is not None:
        return package
    _forget_vanished()
    spec = importlib.util.spec_from_file_location(
        name, root / "__init__.py", submodule_search_locations=[str(root)])
    if spec is None or spec.loader is None:
        raise ImportError(f"no moorline package in {root}")
    package = importlib.util.module_from_spec(spec)
    sys.modules[name] = package
    try:
        with captured_logs() as messages:
            _import_all(spec, package, root, name)
        package.FMU_LOAD_MESSAGES = messages
    except BaseException:
        for key in [k for k in sys.modules if k == name or k.startswith(name + ".")]:
            del sys.modules[key]
        raise
    return package


def _import_all(spec, package, root: Path, name: str) -> None:
    """Execute the package and import every module of it."""
    spec.loader.exec_module(package)
    for module in sorted(root.rglob("*.py")):
        parts = module.relative_to(root).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if not parts or parts[-1] in SKIP:
            continue
        try:
            importlib.import_module(".".join((name, *parts)))
        except ImportError as exc:
            if exc.name is None or exc.name.split(".")[0] == name:
                raise


class _Kept(logging.Handler):
    def __init__(self):
        super().__init__(logging.INFO)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.messages.append(record.getMessage())


@contextmanager
def captured_logs(logger: str = "moorline"):
    """The messages of ``logger`` and its children logged inside the block (a list, filled
    as they come), for an FMU's logger instead of the host's stderr."""
    handler = _Kept()
    target = logging.getLogger(logger)
    target.addHandler(handler)
    try:
        yield handler.messages
    finally:
        target.removeHandler(handler)


def _unlist(resources) -> None:
    """Keep the resources folder once on ``sys.path``: pythonfmu inserts it again for every
    instance (500 instances, 500 entries); this package is loaded by path and needs it
    only for pythonfmu's own import of the slave module. Folders that are gone (fmpy
    deletes what it extracted) leave ``sys.path`` and the importer cache."""
    folder = str(resources)
    seen = False
    kept = []
    for entry in sys.path:
        if entry == folder:
            if seen:
                continue
            seen = True
        elif entry.endswith("resources") and not Path(entry).is_dir():
            sys.path_importer_cache.pop(entry, None)
            continue
        kept.append(entry)
    sys.path[:] = kept


def _forget_vanished() -> None:
    """Drop the package copies whose folder is gone (fmpy deletes the folder it extracted
    after a run); instances still alive keep their modules."""
    roots = {}
    for key, module in list(sys.modules.items()):
        if key.startswith(PREFIX) and "." not in key:
            roots[key] = Path(getattr(module, "__file__", "") or "").parent
    for key, root in roots.items():
        if not root.is_dir():
            for sub in [k for k in sys.modules if k == key or k.startswith(key + ".")]:
                del sys.modules[sub]
