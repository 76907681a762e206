"""Configuration loading: the bundled cases, and one ConfigError per kind of bad input."""
from __future__ import annotations

import copy
import math
import sys
import types
from dataclasses import replace
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest

from moorline import ConfigError, LineModel, discretise, solve_static
from moorline.io import bundled_cases, load_config, model_from_dict

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

CASES = ("xiong2016-A", "xiong2016-B", "xiong2016-C", "xiong2016-D")


def case_dict(name: str = "xiong2016-A") -> dict:
    """The bundled case ``name`` as a plain TOML dict."""
    return tomllib.loads((files("moorline") / "cases" / f"{name}.toml").read_text("utf-8"))


def test_bundled_cases_listed():
    assert [name for name, _ in bundled_cases()] == list(CASES)
    assert all(description for _, description in bundled_cases())


@pytest.mark.parametrize("name", CASES)
def test_bundled_case_loads(name):
    model = load_config(name)
    assert isinstance(model, LineModel)
    assert model.name == name
    assert model.environment.gravity == 9.80665
    assert [s.name for s in model.sections] == ["ground chain", "polyester", "fairlead chain"]
    rho = model.environment.water_density
    assert model.sections[0].masses(rho)[0] == pytest.approx(384.4, abs=0.05)
    assert model.sections[1].masses(rho)[0] == pytest.approx(42.63, abs=0.005)
    np.testing.assert_array_equal(model.fairlead, [200.0, 0.0, 0.0])


def test_case_a_mesh_has_36_segments():
    assert discretise(load_config("xiong2016-A")).n_segments == 36


def test_case_geometry():
    a, b, c, d = (load_config(name) for name in CASES)
    assert a.anchor[2] == -310 and a.environment.water_depth == 300 and a.soil is not None
    assert b.anchor[2] == -300 and b.soil is not None and b.length == a.length == 368
    assert d.anchor[2] == -310 and d.environment.water_depth == 310 and d.soil is None
    assert c.soil is None and c.environment.water_depth == 300


def test_case_c_matches_a_fresh_case_a_solve():
    """C's padeye is A's static TDP and C's length is A's suspended unstretched length."""
    a = solve_static(load_config("xiong2016-A"))
    c = load_config("xiong2016-C")
    assert np.linalg.norm(c.anchor - a.tdp_position) < 0.01
    assert abs(c.length - (368.0 - a.embedded_unstretched_length)) < 0.01


def test_load_from_path_matches_bundled(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text((files("moorline") / "cases" / "xiong2016-B.toml").read_text("utf-8"))
    model = load_config(path)
    assert model.name == "xiong2016-B"
    assert model.anchor.tolist() == load_config("xiong2016-B").anchor.tolist()


def test_optional_tables_and_current():
    data = case_dict()
    del data["name"], data["description"], data["mesh"]
    data["environment"]["current"] = [[-300.0, 0.1, 0.0], [0.0, 0.5, 0.2]]
    model = model_from_dict(data, default_name="fallback")
    assert model.name == "fallback"
    assert model.mesh.fine_length == 0.0
    np.testing.assert_allclose(model.environment.current.at(np.array([-150.0])),
                               [[0.3, 0.1, 0.0]])


def _set(path: str, value):
    """A mutation of the config dict: set the dotted ``path`` (``sections[1].length``)."""
    def mutate(data: dict) -> None:
        *parents, last = path.split(".")
        node = data
        for part in parents:
            node = _step(node, part)
        node[last] = value
    return mutate


def _step(node, part: str):
    if "[" in part:
        key, index = part[:-1].split("[")
        return node[key][int(index)]
    return node[part]


def _del(path: str):
    def mutate(data: dict) -> None:
        *parents, last = path.split(".")
        node = data
        for part in parents:
            node = _step(node, part)
        del node[last]
    return mutate


def _both(data: dict) -> None:
    data["sections"][0]["dry_mass"] = 384.4


BAD = [
    # (id, mutation, field named in the error, text of the value in the message)
    ("negative length", _set("sections[0].length", -5.0), "sections[0].length", "-5.0"),
    ("EA zero", _set("sections[1].axial_stiffness", 0.0), "sections[1].axial_stiffness", "0.0"),
    ("EA negative", _set("sections[2].axial_stiffness", -1e9), "sections[2].axial_stiffness",
     "-1000000000.0"),
    ("diameter zero", _set("sections[0].diameter", 0), "sections[0].diameter", "0"),
    ("dry and wet mass", _both, "sections[0].dry_mass", "384.4"),
    ("no mass", _del("sections[1].wet_mass"), "sections[1].dry_mass", "None"),
    ("negative su_gradient", _set("soil.su_gradient", -1450.0), "soil.su_gradient", "-1450.0"),
    ("negative nc", _set("soil.nc", -7.6), "soil.nc", "-7.6"),
    ("unknown top-level key", _set("anchors", {"position": [0, 0, 0]}), "anchors",
     "{'position': [0, 0, 0]}"),
    ("section key typo", _set("sections[1].axial_stifness", 3.48e8),
     "sections[1].axial_stifness", "348000000.0"),
    ("unknown soil key", _set("soil.friction", 0.5), "soil.friction", "0.5"),
    ("missing water_depth", _del("environment.water_depth"), "environment.water_depth", "None"),
    ("missing fairlead", _del("fairlead"), "fairlead", "None"),
    ("missing section length", _del("sections[2].length"), "sections[2].length", "None"),
    ("fairlead out of reach", _set("fairlead.position", [1000.0, 0.0, 0.0]),
     "fairlead.position", "[1000.0, 0.0, 0.0]"),
    ("fairlead below mudline", _set("fairlead.position", [200.0, 0.0, -305.0]),
     "fairlead.position", "[200.0, 0.0, -305.0]"),
    ("anchor in soil without soil", _del("soil"), "anchor.position", "[0.0, 0.0, -310.0]"),
    ("string length", _set("sections[0].length", "100"), "sections[0].length", "'100'"),
    ("boolean EA", _set("sections[0].axial_stiffness", True), "sections[0].axial_stiffness",
     "True"),
    ("empty sections", _set("sections", []), "sections", "[]"),
    ("sections not a list", _set("sections", {"length": 1.0}), "sections", "{'length': 1.0}"),
    ("environment not a table", _set("environment", 300.0), "environment", "300.0"),
    ("NaN position", _set("anchor.position", [0.0, math.nan, -310.0]), "anchor.position",
     "nan"),
    ("position of two numbers", _set("fairlead.position", [200.0, 0.0]), "fairlead.position",
     "[200.0, 0.0]"),
    ("current z not increasing", _set("environment.current", [[0.0, 0.5, 0.0],
                                                              [-300.0, 0.1, 0.0]]),
     "environment.current", "[[0.0, 0.5, 0.0], [-300.0, 0.1, 0.0]]"),
    ("current row too short", _set("environment.current", [[0.0, 0.5]]),
     "environment.current", "[[0.0, 0.5]]"),
    ("section name not a string", _set("sections[0].name", 3), "sections[0].name", "3"),
    ("negative water depth", _set("environment.water_depth", -300.0), "environment.water_depth",
     "-300.0"),
]


@pytest.mark.parametrize("mutate, field, value_text", [b[1:] for b in BAD],
                         ids=[b[0] for b in BAD])
def test_bad_config_raises(mutate, field, value_text):
    data = copy.deepcopy(case_dict())
    mutate(data)
    with pytest.raises(ConfigError) as info:
        model_from_dict(data)
    assert info.value.field == field
    message = str(info.value)
    assert message.startswith(f"{field} = ")
    assert value_text in message


def test_unknown_key_lists_allowed_keys():
    data = case_dict()
    data["sections"][1]["axial_stifness"] = data["sections"][1].pop("axial_stiffness")
    with pytest.raises(ConfigError, match=r"allowed keys: .*axial_stiffness"):
        model_from_dict(data)


def test_bad_toml_syntax(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[environment]\nwater_depth = = 300\n")
    with pytest.raises(ConfigError, match="invalid TOML") as info:
        load_config(path)
    assert info.value.field == "config"
    assert str(path) in str(info.value)


@pytest.mark.parametrize("source", ["xiong2016-E", "no/such/file.toml", Path("missing.dat")])
def test_unknown_case_or_missing_file(source):
    with pytest.raises(ConfigError, match="a bundled case name .*xiong2016-A") as info:
        load_config(source)
    assert info.value.field == "config"
    assert info.value.value == str(source)


@pytest.mark.parametrize("suffix", [".dat", ".txt"])
def test_moordyn_files_go_to_read_moordyn(suffix, tmp_path, monkeypatch):
    path = tmp_path / f"line{suffix}"
    path.write_text("MoorDyn input\n")
    fake = types.ModuleType("moorline.io.moordyn")
    fake.read_moordyn = lambda source: ("read", source)
    monkeypatch.setitem(sys.modules, "moorline.io.moordyn", fake)
    assert load_config(path) == ("read", path)


def test_refined_divides_every_segment_length():
    """``refined(model, 2)`` halves every segment, the fine zone's too, and keeps the line."""
    from moorline.mesh import discretise, refined

    model = load_config("xiong2016-A")
    coarse, fine = discretise(model), discretise(refined(model, 2))
    assert fine.n_segments == 2 * coarse.n_segments
    np.testing.assert_allclose(fine.length[::2], coarse.length / 2)
    np.testing.assert_allclose(fine.dry_mass[::2], coarse.dry_mass)
    model = replace(model, sections=[replace(model.sections[0], axial_damping=1e6),
                                     *model.sections[1:]])
    assert refined(model, 2).sections[0].axial_damping == 1e6
    assert refined(model, 2, keep_damping_ratio=True).sections[0].axial_damping == 5e5
    with pytest.raises(ConfigError, match="factor"):
        refined(model, 0)
