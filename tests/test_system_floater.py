"""The floater example (examples/floater): its rigid-body model and Floater.fmu."""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
from scipy.integrate import trapezoid
import pytest

from optional_deps import require

require("pythonfmu")

pytestmark = pytest.mark.unit

ROOT = Path(__file__).resolve().parents[1]


def _load(name, path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = sys.modules.get(name) or importlib.util.module_from_spec(spec)
    if name not in sys.modules:
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return module


floater = _load("moorline_example_floater", ROOT / "examples" / "floater" / "floater_fmu.py")
build = _load("moorline_example_floater_build", ROOT / "examples" / "floater" / "build.py")
MODEL = floater.FloaterModel.load(ROOT / "examples" / "floater" / "oc4.toml")


def test_oc4_parameters():
    """Total mass and the gravity term: C55 = C55_hydro - m g z_G, so that the pitch period
    of the hull alone is near the published coupled 26.8 s (28.1 s: the mooring adds
    stiffness), heave 17.2 s (published 17.3 s); buoyancy less weight (1.885 MN) is the
    mooring's vertical pull (1.892 MN at rest) to 0.4%."""
    assert MODEL.total_mass == pytest.approx(1.4073e7, rel=1e-4)
    assert MODEL.restoring[4, 4] == pytest.approx(-3.776e8 - MODEL.total_mass * 9.80665
                                                  * MODEL.z_g)
    assert MODEL.natural_period(2) == pytest.approx(17.3, rel=0.01)
    assert MODEL.natural_period(4) == pytest.approx(28.1, rel=0.01)
    assert MODEL.preload[2] == pytest.approx(1.892e6, rel=0.005)


def test_undamped_heave_decay_has_the_natural_period():
    """Without damping, heave from 1 m oscillates at 2 pi sqrt((M + A)33 / C33): the zero
    up-crossings of 5 periods within 1e-4 (RK4 at 0.01 s: phase error ~ (w h)^4)."""
    data = floater.tomllib.loads((ROOT / "examples" / "floater" / "oc4.toml").read_text())
    data["damping"] = {}
    model = floater.FloaterModel(data)
    q0 = np.zeros(6)
    q0[2] = 1.0
    state = floater.FloaterState(0.0, q0, np.zeros(6))
    load = -model.preload                        # the mooring's pull, held constant
    period = model.natural_period(2)
    times, z = [0.0], [1.0]
    while state.time < 5 * period:
        state = floater.integrate(model, state, state.time + 0.1, load, load)
        times.append(state.time)
        z.append(state.q[2])
    z = np.array(z)
    up = np.flatnonzero((z[:-1] < 0) & (z[1:] >= 0))
    crossings = [times[k] - z[k] * (times[k + 1] - times[k]) / (z[k + 1] - z[k]) for k in up]
    assert np.mean(np.diff(crossings)) == pytest.approx(period, rel=1e-4)
    assert max(np.abs(z)) == pytest.approx(1.0, rel=1e-4)   # no numerical damping


@pytest.mark.slow
def test_floater_fmu_state_restore(tmp_path):
    require("fmpy")
    import moorline
    from fmpy.validation import validate_fmu

    from moorline.fmu.host import FmuFile, FmuInstance

    fmu = FmuFile.open(build.build(out=tmp_path))
    assert validate_fmu(str(fmu.path)) == []
    channels = floater.make_engine(moorline).channels
    body = FmuInstance(fmu, "body", channels=channels, inputs=-MODEL.preload, z0=0.5)
    loads = [-MODEL.preload] * 20
    times = np.arange(21) * 0.1
    first = body.run(times[:11], loads[:11])
    state = body.slave.getFMUstate()
    rest = body.run(times, loads, first=11)
    body.slave.setFMUstate(state)
    np.testing.assert_array_equal(body.run(times, loads, first=11), rest)
    assert first[0][2] < 0.5                     # heave falls back toward equilibrium
    body.slave.freeFMUstate(state)
    body.close()


def test_jonswap_components():
    """The sampled JONSWAP sea has the spectrum's variance Hs^2 / 16 (IEC's normalisation C
    is an approximation: within 2%), the force of a unit transfer table the wave's
    amplitudes, and a floater config with [excitation.jonswap] loads them."""
    omega = np.linspace(0.2, 3.0, 2000)
    m0 = trapezoid(floater.jonswap_spectrum(omega, 6.0, 10.0), omega)
    assert m0 == pytest.approx(6.0**2 / 16, rel=0.02)
    unit = np.zeros((2, 13))
    unit[:, 0] = [0.2, 3.0]
    unit[:, 1] = 1.0                            # surge force 1 N per m of wave
    rows = floater.jonswap_components(6.0, 10.0, unit, n=400)
    assert np.sum(rows[:, 1] ** 2) / 2 == pytest.approx(m0, rel=0.01)
    assert np.all(rows[:, 2:7] == 0.0)
    data = floater.tomllib.loads((ROOT / "examples" / "floater" / "oc4.toml").read_text())
    data["excitation"] = {"jonswap": {"hs": 6.0, "tp": 10.0, "transfer": unit.tolist()}}
    model = floater.FloaterModel(data)
    assert model.excitation.shape == (200, 13)
    assert abs(model.wave_force(12.3)[0]) > 0.0 and model.wave_force(12.3)[2] == 0.0
