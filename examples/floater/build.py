"""Build Floater.fmu (the rigid floater of ``floater_fmu.py``) with a parameter set.

    python examples/floater/build.py [--config oc4.toml] [--out DIR]

The parameter file is bundled in the FMU (its ``config`` parameter's default).
"""
from __future__ import annotations

import argparse
import importlib.util
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
SLAVE = HERE / "floater_fmu.py"


def floater_module():
    """``floater_fmu.py`` imported by path (the FMU's slave module and the plain model)."""
    spec = importlib.util.spec_from_file_location("moorline_example_floater", SLAVE)
    module = sys.modules.get(spec.name)
    if module is None:
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module
        spec.loader.exec_module(module)
    return module


def build(config: str | Path = HERE / "oc4.toml", out: str | Path = ".") -> Path:
    """Build ``Floater.fmu`` into ``out``; its path."""
    import moorline
    from moorline.fmu.build import build as build_slave

    engine = floater_module().make_engine(moorline)
    return build_slave(SLAVE, engine, str(config), out)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--config", default=str(HERE / "oc4.toml"))
    parser.add_argument("--out", default=".")
    args = parser.parse_args(argv)
    print(f"built {build(args.config, args.out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
