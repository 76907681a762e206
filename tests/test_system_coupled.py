"""The coupled OC4 study (examples/coupled_oc4): the floater FMU and MooringSystem.fmu
co-simulated by a plain fmpy loop and by libcosim from an OspSystemStructure.xml, against
the monolithic reference (floater and mooring iterated to convergence within each step),
all at a 0.1 s communication step.

Tolerances are the issue's: periods within 1%, logarithmic decrements within 5% of the
monolithic run's; the small-offset surge period within 3% of 2 pi sqrt((M + A11) / K11)
from the same parameters (M and A11 of examples/floater/oc4.toml, K11 moorline's analytic
stiffness of oc4-semi), which neglects the surge-pitch coupling and the chain's drag.
"""
from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from optional_deps import require

require("pythonfmu")
require("fmpy")

pytestmark = [pytest.mark.integration, pytest.mark.slow]

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("moorline_example_coupled",
                                               ROOT / "examples" / "coupled_oc4" / "coupled.py")
coupled = importlib.util.module_from_spec(_spec)
sys.modules[_spec.name] = coupled
_spec.loader.exec_module(coupled)

STEP = 0.1
#: Decays: DOF, offset [m, rad], duration [s] (four extremes at least).
DECAYS = {"surge-10m": ("surge", 10.0, 250.0), "heave": ("heave", 1.0, 45.0),
          "pitch": ("pitch", 0.05, 70.0)}


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    return coupled.build_fmus(tmp_path_factory.mktemp("coupled"))


@pytest.fixture(scope="module")
def reference():
    runs = {}

    def run(key):
        if key not in runs:
            dof, offset, duration = DECAYS[key]
            runs[key] = coupled.monolithic(dof, offset, duration, STEP)
        return runs[key]
    return run


@pytest.mark.parametrize("key", DECAYS)
@pytest.mark.parametrize("master", ["fmpy", "libcosim"])
def test_cosimulation_matches_the_monolithic_decay(fmus, reference, key, master):
    if master == "libcosim":
        require("libcosimpy")
    dof, offset, duration = DECAYS[key]
    run = getattr(coupled, f"{master}_master")(*fmus, dof, offset, duration, STEP)
    period, decrement = run.stats(dof)
    ref_period, ref_decrement = reference(key).stats(dof)
    assert period == pytest.approx(ref_period, rel=0.01)
    assert decrement == pytest.approx(ref_decrement, rel=0.05)
    assert decrement > 0.02                        # it does decay


def test_small_offset_surge_period_is_the_linear_one():
    """From 2 m: 2 pi sqrt((M + A11)/K11) within 3% and near the published ~107 s."""
    from moorline.system import SystemStatics, load_system

    model = coupled.floater_module().FloaterModel.load(coupled.FLOATER_CONFIG)
    k11 = SystemStatics(load_system("oc4-semi")).stiffness()[0, 0]
    linear = 2 * math.pi * math.sqrt((model.mass[0, 0] + model.added_mass[0, 0]) / k11)
    period, decrement = coupled.monolithic("surge", 2.0, 250.0, STEP).stats("surge")
    assert period == pytest.approx(linear, rel=0.03)
    assert period == pytest.approx(107.0, rel=0.05)
    assert decrement > 0.0


def test_cosimulation_error_shrinks_with_the_step(fmus):
    """The heave decay's end position by fmpy against the monolithic run at the same step:
    the difference falls as the communication step shrinks (0.2 -> 0.1 -> 0.05 s)."""
    errors = []
    for step in (0.2, 0.1, 0.05):
        ref = coupled.monolithic("heave", 1.0, 20.0, step)
        run = coupled.fmpy_master(*fmus, "heave", 1.0, 20.0, step)
        errors.append(float(np.max(np.abs(run.pose[:, 2] - ref.pose[:, 2]))))
    assert errors[0] > errors[1] > errors[2]
