"""Build MooringLine.fmu: an FMI 2.0 co-simulation FMU of one moorline mooring line.

    python build_fmu.py [--config CASE_OR_FILE] [--out DIR]

``--config`` is the default of the FMU's ``config`` parameter (a bundled case name, default
xiong2016-A, or a .toml file, which is copied into the FMU); the inputs' start values are
that config's fairlead. The FMU is self-contained apart from the Python interpreter: its
resources hold the slave module (``fmu_src/moorline_fmu_slave.py``), the fairlead-path
module, the ``moorline`` package with its bundled cases, pythonfmu's Python part and a
requirements.txt (numpy, scipy) for the host. The host must run the FMU inside a Python
process that has numpy and scipy (fmpy, libcosimpy), or preload libpython in a C host.
"""
from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent
FMU_SRC = ROOT / "fmu_src"
SLAVE = FMU_SRC / "moorline_fmu_slave.py"
PATH_MODULE = FMU_SRC / "moorline_fmu_path.py"
PACKAGE = ROOT / "moorline"
MODEL_NAME = "MooringLine"
#: The host's requirements (pythonfmu's deploy command reads resources/requirements.txt).
REQUIREMENTS = "numpy>=1.23\nscipy>=1.9\ntomli>=2; python_version < '3.11'\n"
#: What of the package goes into the FMU: the code and the bundled cases' data.
PACKAGE_GLOBS = ("**/*.py", "cases/*.toml", "cases/*.dat")


def _stage_package(dest: Path) -> None:
    for pattern in PACKAGE_GLOBS:
        for src in PACKAGE.glob(pattern):
            if "__pycache__" in src.parts:
                continue
            target = dest / src.relative_to(PACKAGE)
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, target)


def build(config: str = "xiong2016-A", out: str | Path = ".") -> Path:
    """Build ``MooringLine.fmu`` into ``out`` and return its path.

    Raises
    ------
    moorline.errors.ConfigError  when ``config`` is neither a bundled case nor a config file.
    """
    sys.path.insert(0, str(ROOT))
    sys.path.insert(0, str(FMU_SRC))     # pythonfmu imports the slave, which imports these
    from moorline.io.config import load_config
    from pythonfmu import FmuBuilder

    config_path = Path(config)
    is_file = config_path.suffix != "" and config_path.is_file()
    model = load_config(config_path if is_file else config)   # fail early on a bad config
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="moorline_fmu_") as tmp:
        stage = Path(tmp)
        _stage_package(stage / "moorline")
        shutil.copy2(PATH_MODULE, stage / PATH_MODULE.name)
        (stage / "requirements.txt").write_text(REQUIREMENTS, encoding="utf-8")
        project_files = [stage / "moorline", stage / PATH_MODULE.name,
                         stage / "requirements.txt", stage / "moorline_fmu_defaults.json"]
        default = config
        if is_file:
            (stage / "configs").mkdir()
            shutil.copy2(config_path, stage / "configs" / config_path.name)
            project_files.append(stage / "configs")
            default = config_path.name
        (stage / "moorline_fmu_defaults.json").write_text(
            json.dumps({"config": default, "fairlead": model.fairlead.tolist()}, indent=1),
            encoding="utf-8")
        fmu = FmuBuilder.build_FMU(SLAVE, dest=out / f"{MODEL_NAME}.fmu",
                                   project_files=project_files,
                                   canGetAndSetFMUstate=True, canSerializeFMUstate=True)
    return Path(fmu)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--config", default="xiong2016-A",
                        help="default line config: bundled case name or .toml file "
                             "(default: %(default)s)")
    parser.add_argument("--out", default=".", help="output folder (default: current)")
    args = parser.parse_args(argv)
    fmu = build(args.config, args.out)
    print(f"built {fmu}")
    try:
        from fmpy.validation import validate_fmu
    except ImportError:
        return 0
    problems = validate_fmu(str(fmu))
    for problem in problems:
        print(f"validate_fmu: {problem}")
    print(f"validate_fmu: {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
