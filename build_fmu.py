"""Build MooringLine.fmu: an FMI 2.0 co-simulation FMU of one moorline mooring line.

    python build_fmu.py [--config CASE_OR_FILE] [--out DIR]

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


def build(config: str = "xiong2016-A", out: str | Path = ".", *,
          package: str | Path | None = None) -> Path:
    """Build ``MooringLine.fmu`` into ``out`` and return its path (ConfigError on a bad
    config); ``package``: another moorline package folder to bundle (default this one)."""
    return build_slave(SLAVE, LineEngine, config, out, package=package)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--config", default="xiong2016-A",
                        help="default line config: bundled case name or .toml file "
                             "(default: %(default)s)")
    parser.add_argument("--out", default=".", help="output folder (default: current)")
    args = parser.parse_args(argv)
    try:
        fmu = build(args.config, args.out)
    except ConfigError as exc:
        print(f"build_fmu: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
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
