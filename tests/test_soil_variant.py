"""The soil option ``Soil.dynamic_bearing = "without-nc"``: the dynamic bearing capacity
(Eq. 31) without the factor N_c, the statics unchanged (issue 9, item 7).

The paper states N_c for the bearing in both the statics (Eq. 9-11) and the dynamics; with
it moorline does not reach the paper's TDP excursions of Case A (the xfails of
tests/test_section52.py). Without N_c in the dynamics only, Table 4 and the peaks are
unchanged and the TDP moves as far as the paper's. The default stays the paper's model.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from moorline import ConfigError, Soil, solve_static
from moorline.forces.soil import capacities, embedment
from moorline.mesh import discretise
from moorline.motions import Surge
from moorline.runs import LoadCase, run_case
from validation.xiong2016 import WAVE_PEAK_A, WAVE_SURGE, WAVE_TDP_RANGE


def without_nc(model):
    return replace(model, soil=replace(model.soil, dynamic_bearing="without-nc"))


def test_default_is_the_papers_model():
    assert Soil().dynamic_bearing == "paper" and Soil().dynamic_bearing_factor == 7.6
    with pytest.raises(ConfigError, match="soil.dynamic_bearing"):
        Soil(dynamic_bearing="none")


@pytest.mark.unit
def test_statics_unchanged_dynamic_capacity_divided_by_nc(case):
    model = case("A")
    variant = without_nc(model)
    ours, theirs = solve_static(model), solve_static(variant)
    np.testing.assert_array_equal(ours.positions, theirs.positions)
    mesh = discretise(model)
    emb = embedment(mesh, model.soil, model.environment.mudline, ours.positions)
    (f1, b1), (f2, b2) = capacities(mesh, model.soil, emb), capacities(mesh, variant.soil, emb)
    assert b1.max() > 0
    np.testing.assert_array_equal(f1, f2)
    np.testing.assert_allclose(b2 * model.soil.nc, b1, rtol=1e-15)


@pytest.mark.validation
@pytest.mark.slow
def test_without_nc_reaches_the_papers_tdp_range_at_6m_10s(case):
    """Case A, 6 m / 10 s: TDP x within the paper's 6.7-15.4 m, +-1.5 m at each end (the
    tolerance of tests/test_section52.py, where the paper's model reaches 12.2 m), and the
    peak fairlead tension within 4% of 5604.3 kN as the paper's model."""
    result = run_case(LoadCase(line=without_nc(case("A")), motion=Surge(*WAVE_SURGE),
                               duration=4 * WAVE_SURGE[1]))
    assert result.ok, result.failure
    tdp = result.statistics["tdp_x"]
    assert tdp["min"] == pytest.approx(WAVE_TDP_RANGE[0], abs=1.5)
    assert tdp["max"] == pytest.approx(WAVE_TDP_RANGE[1], abs=1.5)
    assert result.statistics["fairlead_tension"]["max"] / 1e3 == pytest.approx(WAVE_PEAK_A,
                                                                               rel=0.04)


@pytest.mark.unit
def test_the_option_travels_through_toml_and_moordyn_decks(case, tmp_path):
    from moorline.io.config import model_from_dict
    from moorline.io.moordyn import read_moordyn, write_moordyn

    path = tmp_path / "a.dat"
    write_moordyn(without_nc(case("A")), path)
    assert "0 SoilDynNc" in path.read_text()
    assert read_moordyn(path).soil == without_nc(case("A")).soil
    data = {"environment": {"water_depth": 100.0}, "anchor": {"position": [0, 0, -100]},
            "fairlead": {"position": [50.0, 0.0, 0.0]}, "soil": {"dynamic_bearing": "without-nc"},
            "sections": [{"length": 120.0, "diameter": 0.1, "axial_stiffness": 1e9,
                          "wet_mass": 100.0}]}
    assert model_from_dict(data).soil.dynamic_bearing == "without-nc"
