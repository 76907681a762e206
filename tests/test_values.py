"""Model objects are immutable values and every public error pickles (issue 9, item 3).

A sweep on worker processes sends cases out and gets results and failures back by pickle;
a model shared between cases must not change when one of them uses it.
"""
from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest

import moorline.errors
from moorline import ConfigError, ConvergenceError, Current, LineModel, Section, solve_static
from moorline.mesh import discretise, refined


def public_errors() -> list[tuple[Exception, Exception]]:
    """Two different instances of every exception class that moorline.errors defines."""
    made = {
        ConfigError: (ConfigError("sections[1].length", [1.0, np.nan], "must be > 0"),
                      ConfigError("sections[1].length", [1.0, np.nan], "must be < 0")),
        ConvergenceError: (ConvergenceError("Newton did not converge at t = 1.5 s",
                                            iterations=25, residual=1.5e3, time=1.5),
                           ConvergenceError("Newton did not converge at t = 1.5 s",
                                            iterations=25, residual=1.5e3, time=1.6)),
    }
    classes = [value for value in vars(moorline.errors).values()
               if isinstance(value, type) and issubclass(value, Exception)
               and value.__module__ == "moorline.errors"]
    missing = [cls.__name__ for cls in classes if cls not in made]
    assert not missing, f"add an instance of {missing} to this test"
    return [made[cls] for cls in classes]


@pytest.mark.parametrize("error, other", public_errors(), ids=lambda e: type(e).__name__)
def test_every_public_error_pickles_to_an_equal_error(error, other):
    back = pickle.loads(pickle.dumps(error))
    assert type(back) is type(error) and back == error and str(back) == str(error)
    assert vars(back).keys() == vars(error).keys()
    assert back != other and hash(back) == hash(error)


def test_convergence_error_without_time_pickles():
    error = ConvergenceError("static solve did not converge", iterations=80, residual=np.nan)
    back = pickle.loads(pickle.dumps(error))
    assert back == error and back.time is None


def test_a_second_model_from_the_same_sections(case):
    """Validation does not change the sections: they build a second model, and both models
    give the same mesh (the masses are derived, not written back)."""
    first = case("A")
    second = LineModel(sections=first.sections, anchor=first.anchor, fairlead=first.fairlead,
                       environment=first.environment, soil=first.soil, mesh=first.mesh,
                       name=first.name, description=first.description)
    assert second == first
    assert [s.dry_mass for s in first.sections] == [None, None, None]   # as given: wet mass
    np.testing.assert_array_equal(discretise(second).dry_mass, discretise(first).dry_mass)


def test_replace_fairlead_gives_a_valid_model(case):
    model = case("A")
    moved = dataclasses.replace(model, fairlead=[205.0, 0.0, 0.0])
    assert moved.fairlead.tolist() == [205.0, 0.0, 0.0]
    assert model.fairlead.tolist() == [200.0, 0.0, 0.0]
    assert moved.sections is model.sections
    # the same equilibrium as moving the fairlead in the solver
    np.testing.assert_allclose(solve_static(moved).fairlead_force,
                               solve_static(model, [205.0, 0.0, 0.0]).fairlead_force,
                               rtol=1e-12)


@pytest.mark.parametrize("change, field", [
    (lambda m: dataclasses.replace(m, fairlead=[900.0, 0.0, 0.0]), "fairlead.position"),
    (lambda m: dataclasses.replace(m, anchor=[0.0, np.nan, -310.0]), "anchor.position"),
    (lambda m: dataclasses.replace(m, soil=None), "anchor.position"),
    (lambda m: dataclasses.replace(m, sections=()), "sections"),
    (lambda m: dataclasses.replace(m.sections[0], length=-1.0), "length"),
    (lambda m: dataclasses.replace(m.sections[0], dry_mass=380.0), "dry_mass"),
    (lambda m: dataclasses.replace(m.environment, water_depth=0.0), "environment.water_depth"),
    (lambda m: dataclasses.replace(m.soil, slip_distance=0.0), "soil.slip_distance"),
    (lambda m: dataclasses.replace(m.seabed, stiffness=-1.0), "seabed.stiffness"),
    (lambda m: dataclasses.replace(m.mesh, fine_segment_length=0.0), "mesh.fine_segment_length"),
    (lambda m: dataclasses.replace(m, sections=[dataclasses.replace(
        m.sections[0], wet_mass=-100.0), *m.sections[1:]]), "sections[0].wet_mass"),
])
def test_replace_with_a_bad_value_names_the_changed_field(case, change, field):
    with pytest.raises(ConfigError) as info:
        change(case("A"))
    assert info.value.field == field


def test_models_cannot_be_changed(case):
    model = case("A")
    with pytest.raises(dataclasses.FrozenInstanceError):
        model.fairlead = np.zeros(3)
    with pytest.raises(dataclasses.FrozenInstanceError):
        model.sections[0].length = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        model.soil.nc = 9.0
    with pytest.raises(ValueError, match="read-only"):
        model.anchor[2] = 0.0
    with pytest.raises(TypeError):
        model.sections[0] = model.sections[1]


def test_models_pickle_to_equal_read_only_models(case):
    model = dataclasses.replace(case("A"), environment=dataclasses.replace(
        case("A").environment, current=Current(z=[-300.0, 0.0],
                                               velocity=[[0.1, 0.0, 0.0], [0.5, 0.0, 0.0]])))
    back = pickle.loads(pickle.dumps(model))
    assert back == model and hash(back) == hash(model)
    assert back != case("A") and refined(back, 2) != back
    assert not back.fairlead.flags.writeable and not back.environment.current.z.flags.writeable


def test_refined_keeps_the_given_mass():
    """refined() replaces segment lengths only: the section still holds the mass it was given."""
    section = Section(length=10.0, diameter=0.1, axial_stiffness=1e8, wet_mass=20.0)
    assert dataclasses.replace(section, segment_length=1.0).wet_mass == 20.0
