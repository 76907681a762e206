"""Build an FMU from a slave module of ``fmu_src/`` and the moorline package.

:func:`build` stages what the FMU's resources hold: the moorline package (its code and
bundled cases; the FMU runs this copy, see :mod:`moorline.fmu.bundle`), a config file given
at build time (``configs/``), the defaults file (the ``config`` parameter's start value and
the inputs' start values: the config's rest position) and a requirements.txt for the host,
then calls pythonfmu's builder. The build checks the config first: a bad one raises
ConfigError before anything is written.
"""
from __future__ import annotations

import json
import shutil
import sys
import tempfile
from pathlib import Path

from .adapter import CONFIGS_DIR, DEFAULTS_FILE

#: The host's requirements (pythonfmu's deploy command reads resources/requirements.txt).
REQUIREMENTS = "numpy>=1.23\nscipy>=1.9\nnumba>=0.58\ntomli>=2; python_version < '3.11'\n"
#: What of the package goes into the FMU: the code and the bundled cases' data.
PACKAGE_GLOBS = ("**/*.py", "cases/*.toml", "cases/*.dat", "cases/systems/*.toml",
                 "cases/systems/*.dat")
#: The model options every moorline FMU declares.
OPTIONS = {"canGetAndSetFMUstate": True, "canSerializeFMUstate": True}


def package_folder() -> Path:
    """The moorline package this module belongs to (what is bundled by default)."""
    return Path(__file__).resolve().parents[1]


def stage_package(source: Path, dest: Path) -> None:
    """Copy the package's code and case data from ``source`` to ``dest``."""
    for pattern in PACKAGE_GLOBS:
        for src in source.glob(pattern):
            if "__pycache__" in src.parts:
                continue
            target = dest / src.relative_to(source)
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, target)


def build(slave: str | Path, engine: type, config: str, out: str | Path = ".", *,
          package: str | Path | None = None) -> Path:
    """Build the FMU of ``slave`` (a module of ``fmu_src/``) into ``out``; its path.

    Parameters
    ----------
    slave : path  the slave module; its class names the FMU.
    engine : type  the engine the slave declares (:class:`moorline.fmu.adapter.Engine`):
        loads and checks ``config`` and gives the inputs' start values.
    config : str  a bundled case name or a config file (copied into the FMU).
    out : path  folder for the FMU.
    package : path, optional  the moorline package folder to bundle (default: this one).

    Raises
    ------
    moorline.errors.ConfigError  when ``config`` is neither a bundled case nor a valid file.
    """
    from pythonfmu import FmuBuilder

    slave = Path(slave).resolve()
    config_path = Path(config)
    is_file = config_path.suffix != "" and config_path.is_file()
    model = engine.load_model(config_path if is_file else config)   # fail early
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    saved_path = list(sys.path)
    with tempfile.TemporaryDirectory(prefix="moorline_fmu_") as tmp:
        stage = Path(tmp)
        stage_package(Path(package) if package else package_folder(), stage / "moorline")
        # the warmed kernel cache (issue 10; numba ignores it where a copy's kernels
        # differ), with a system's compiled advance of all its lines: without those files
        # kernels.system.usable() is false in the FMU and its lines step one at a time
        from ..kernels import system
        from ..kernels.cache import ship
        system.warm()
        ship(stage / "moorline" / "kernels", (system,))
        (stage / "requirements.txt").write_text(REQUIREMENTS, encoding="utf-8")
        files = [stage / "moorline", stage / "requirements.txt", stage / DEFAULTS_FILE]
        default = str(config)
        if is_file:
            (stage / CONFIGS_DIR).mkdir()
            shutil.copy2(config_path, stage / CONFIGS_DIR / config_path.name)
            files.append(stage / CONFIGS_DIR)
            default = config_path.name
        inputs = [float(v) for v in engine.default_inputs(model)]
        (stage / DEFAULTS_FILE).write_text(json.dumps({"config": default, "inputs": inputs},
                                                      indent=1), encoding="utf-8")
        try:
            fmu = FmuBuilder.build_FMU(slave, dest=out / f"{slave_class_name(slave)}.fmu",
                                       project_files=files, **OPTIONS)
        finally:          # pythonfmu's builder leaves its folders on sys.path and the
            sys.path[:] = saved_path        # slave module imported: take both back
            sys.modules.pop(slave.stem, None)
    return Path(fmu)


def slave_class_name(slave: Path) -> str:
    """The name of the class the FMU's loader finds in ``slave`` (``class X(Fmi2Slave):``)."""
    import re
    for line in Path(slave).read_text(encoding="utf-8").splitlines():
        match = re.match(r"class (\w+)\(\s*Fmi2Slave\s*\)\s*:", line)
        if match:
            return match.group(1)
    raise ValueError(f"{slave}: no class extending Fmi2Slave")
