"""Build MooringLine.fmu (one moorline mooring line) and MooringSystem.fmu (the mooring
system of a floater) as FMI 2.0 co-simulation FMUs.

    python build_fmu.py [--config CASE_OR_FILE] [--system SYSTEM_OR_FILE] [--out DIR]

``--config`` is the default of the FMU's ``config`` parameter (a bundled case name, default
xiong2016-A, or a .toml file, which is copied into the FMU); the inputs' start values are
that config's fairlead. The FMU holds the slave module (``fmu_src/moorline_fmu_slave.py``),
the ``moorline`` package with its bundled cases (each instance runs this copy, whatever the
host has imported), pythonfmu's Python part and a requirements.txt (numpy, scipy). The host
runs it inside a Python process that has numpy and scipy (fmpy, libcosimpy), or preloads
libpython in a C host. Exit status: 0 built and valid, 1 fmpy's validation found problems,
2 a bad config (one line on stderr).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from moorline.errors import ConfigError
from moorline.fmu.build import build as build_slave
from moorline.fmu.line import LineEngine

SLAVE = Path(__file__).resolve().parent / "fmu_src" / "moorline_fmu_slave.py"
SYSTEM_SLAVE = Path(__file__).resolve().parent / "fmu_src" / "moorline_system_slave.py"


def build(config: str = "xiong2016-A", out: str | Path = ".", *,
          package: str | Path | None = None) -> Path:
    """Build ``MooringLine.fmu`` into ``out`` and return its path (ConfigError on a bad
    config); ``package``: another moorline package folder to bundle (default this one)."""
    return build_slave(SLAVE, LineEngine, config, out, package=package)


def build_system(config: str = "oc4-semi", out: str | Path = ".", *,
                 package: str | Path | None = None) -> Path:
    """Build ``MooringSystem.fmu`` (and its ``MooringSystem_OspModelDescription.xml`` beside
    it) into ``out``; its channels are those of ``config``'s line count."""
    from moorline.fmu.system import osp_model_description, system_engine
    from moorline.system.config import load_system

    is_file = Path(config).suffix != "" and Path(config).is_file()
    engine = system_engine(load_system(config if is_file else str(config)).n_lines)
    fmu = build_slave(SYSTEM_SLAVE, engine, config, out, package=package)
    (Path(out) / "MooringSystem_OspModelDescription.xml").write_text(
        osp_model_description(engine.channels), encoding="utf-8")
    return fmu


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--config", default="xiong2016-A",
                        help="default line config: bundled case name or .toml file "
                             "(default: %(default)s)")
    parser.add_argument("--system", default="oc4-semi",
                        help="default config of MooringSystem.fmu, built beside it: a bundled "
                             "system or a .toml/.dat file (default: %(default)s; 'none' "
                             "skips it)")
    parser.add_argument("--out", default=".", help="output folder (default: current)")
    args = parser.parse_args(argv)
    try:
        fmus = [build(args.config, args.out)]
        if args.system != "none":
            fmus.append(build_system(args.system, args.out))
    except ConfigError as exc:
        print(f"build_fmu: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    try:
        from fmpy.validation import validate_fmu
    except ImportError:
        validate_fmu = None
    status = 0
    for fmu in fmus:
        print(f"built {fmu}")
        if validate_fmu is None:
            continue
        problems = validate_fmu(str(fmu))
        for problem in problems:
            print(f"validate_fmu: {problem}")
        print(f"validate_fmu: {len(problems)} problem(s)")
        status = status or (1 if problems else 0)
    return status


if __name__ == "__main__":
    sys.exit(main())
