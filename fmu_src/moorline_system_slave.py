"""MooringSystem.fmu: the mooring system of a floater (N moorline lines on a 6-DOF vessel)
as an FMI 2.0 co-simulation slave.

A declaration over :mod:`moorline.fmu` (the adapter) and :mod:`moorline.fmu.system` (the
channels and the engine, whose per-line channels follow the line count of the config the
build bundled), run from the moorline package bundled in each instance's own resources.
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


class MooringSystem(Fmi2Slave):
    """Mooring system of a floater: pose in, force and moment out (moorline)."""

    def __new__(cls, **kwargs):
        moorline = _bundled(kwargs["resources"])
        return moorline.fmu.adapter.declare(
            "MooringSystem", moorline.fmu.system.engine_for_resources(kwargs["resources"]),
            version=moorline.__version__,
            description=(
                "Mooring system of a floater (moorline): N lumped-mass lines with fairleads "
                "fixed in the vessel. Inputs: pose of the reference point (x, y, z, roll, "
                "pitch, yaw; optional rates); outputs: force and moment of the lines on the "
                "vessel (global axes, about the reference point) and per line "
                "line[i].fairlead_tension, anchor_tension, uplift_angle, touchdown point. "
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
