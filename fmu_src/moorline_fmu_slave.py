"""MooringLine.fmu: one moorline mooring line as an FMI 2.0 co-simulation slave.

A declaration over :mod:`moorline.fmu` (the adapter, the channel table, the engine), run
from the moorline package bundled in each instance's own resources folder
(:mod:`moorline.fmu.bundle`), never from whatever moorline the host process has imported.
pythonfmu imports this module once per process by its (unique) name and keeps it; every
instance then loads its own resources' package, so this file stays a stable shell.
"""
import importlib.util
from pathlib import Path

from pythonfmu import Fmi2Slave


def _bundled(resources):
    """The moorline package in ``resources``, loaded by path under a name of its own."""
    loader = Path(resources) / "moorline" / "fmu" / "bundle.py"
    spec = importlib.util.spec_from_file_location("moorline_fmu_bundle_loader", loader)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.load(resources)


class MooringLine(Fmi2Slave):
    """Lumped-mass mooring line with embedded anchor chain (Xiong, Yang & Zhao 2016)."""

    def __new__(cls, **kwargs):
        moorline = _bundled(kwargs["resources"])
        return moorline.fmu.adapter.declare(
            "MooringLine", moorline.fmu.line.LineEngine, version=moorline.__version__,
            description=(
                "Lumped-mass mooring line with embedded anchor chain (Xiong, Yang & Zhao "
                "2016, moorline). Inputs: fairlead position (optional velocity); outputs: "
                "fairlead and padeye forces, touchdown point and its tension. "
                "input_timing 'standard': inputs at t, C1 extrapolated path to t + h."),
        )(**kwargs)

    def do_step(self, current_time, step_size):    # never called: __new__ returns the
        return False                               # bundled class's instance

    # pythonfmu calls these two on this class, not on the instance
    @staticmethod
    def _fmu_state_to_bytes(state):
        return state.to_bytes()

    @staticmethod
    def _fmu_state_from_bytes(data):
        return bytes(data)        # decoded by the instance's _set_fmu_state
