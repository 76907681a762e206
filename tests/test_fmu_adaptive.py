"""The FMUs' ``adaptive`` and ``rtol`` parameters (issue 15's error-controlled internal
steps): their defaults are the solver's, and at the communication points both FMUs give the
library's run with the same settings (the same engine and input path without the FMU,
``moorline.fmu.host.engine_reference``), not the fixed steps'."""
from __future__ import annotations

import importlib.util
import inspect
from pathlib import Path

import numpy as np
import pytest

from optional_deps import require

require("pythonfmu")
require("fmpy")

from moorline.dynamics import LineSimulator  # noqa: E402
from moorline.fmu.host import FmuFile, FmuInstance, engine_reference  # noqa: E402
from moorline.fmu.line import LineEngine  # noqa: E402
from moorline.fmu.system import system_engine  # noqa: E402
from moorline.io.config import load_config  # noqa: E402
from moorline.motions import Surge  # noqa: E402

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("build_fmu", ROOT / "build_fmu.py")
build_fmu = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(build_fmu)
#: A tolerance tight enough that the controller takes steps shorter than dt_max.
RTOL = 1e-3


@pytest.fixture(scope="module")
def fmus(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("fmu_adaptive")
    return {"line": FmuFile.open(build_fmu.build("xiong2016-D", out)),
            "system": FmuFile.open(build_fmu.build_system("oc4-semi", out))}


def run(fmu: FmuFile, engine, times, inputs, **params) -> np.ndarray:
    instance = FmuInstance(fmu, "adaptive", inputs=inputs[0], channels=engine.channels,
                           **params)
    try:
        return instance.run(times, inputs)
    finally:
        instance.close()


def test_the_parameters_start_at_the_solvers_defaults(fmus):
    defaults = inspect.signature(LineSimulator).parameters
    for fmu in fmus.values():
        variables = {v.name: v for v in fmu.md.modelVariables}
        assert variables["adaptive"].type == "Boolean"
        assert (variables["adaptive"].start == "true") == defaults["adaptive"].default
        assert float(variables["rtol"].start) == defaults["rtol"].default
        assert variables["rtol"].causality == variables["adaptive"].causality == "parameter"


@pytest.mark.parametrize("kind", ["line", "system"])
def test_adaptive_steps_through_the_fmu_are_the_librarys(fmus, kind):
    times = np.round(np.arange(0.0, 3.0 + 1e-9, 0.1), 10)
    if kind == "line":
        engine, config = LineEngine, "xiong2016-D"
        path = Surge(6.0, 10.0).path(load_config(config).fairlead)
        inputs = np.array([path(float(t))[0] for t in times])
    else:
        engine, config = system_engine(3), "oc4-semi"
        inputs = np.zeros((len(times), 6))
        inputs[:, 0] = 4.0 * np.sin(2 * np.pi * times / 8.0) * np.clip(times / 2.0, 0, 1)
    settings = {"adaptive": True, "rtol": RTOL}
    got = run(fmus[kind], engine, times, inputs, config=config, **settings)
    same = engine_reference(engine, config, times, inputs, **settings)[1:]
    fixed = engine_reference(engine, config, times, inputs, adaptive=False)[1:]
    scale = np.maximum(np.max(np.abs(same), axis=0), 1.0)
    assert np.max(np.abs(got - same) / scale) <= 1e-12
    # the parameters reached the solver: the fixed steps' values differ
    assert np.max(np.abs(got - fixed) / scale) > 1e-6
