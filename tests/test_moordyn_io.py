"""MoorDyn input files: the reader, the writer and the bundled decks (no MoorDyn needed)."""
from __future__ import annotations

import math
import warnings
from dataclasses import replace
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest

from moorline import ConfigError, Current, discretise, solve_static
from moorline.io.config import load_config
from moorline import cli
from moorline.io.moordyn import read_moordyn, read_moordyn_deck, write_moordyn

DATA = Path(__file__).parent / "data"

TYPES = """\
---------------------- LINE TYPES -----------------------------------
TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx
(name) (m) (kg/m) (N) (N-s/-) (N-m^2) (-) (-) (-) (-)
chain 0.2 300.0 1.0e9 {ba} 0.0 2.4 1.0 0.3 0.5
"""
POINTS = """\
---------------------- POINTS ---------------------------------------
ID Attachment X Y Z M V CdA CA
(#) (-) (m) (m) (m) (kg) (m^3) (m^2) (-)
"""
LINES = """\
---------------------- LINES ----------------------------------------
ID LineType AttachA AttachB UnstrLen NumSegs Outputs
(#) (name) (#) (#) (m) (-) (-)
"""
OPTIONS = """\
---------------------- OPTIONS --------------------------------------
0.001 dtM  - MoorDyn's time step
100 WtrDpth
"""


def deck(tmp_path: Path, points: str, lines: str, options: str = "", *, ba: str = "0",
         extra: str = "") -> Path:
    """A deck of one chain type with the given POINTS and LINES rows."""
    text = ("--------------------- MoorDyn Input File -------------------------\n"
            "a test deck\n" + TYPES.format(ba=ba) + extra + POINTS + points + LINES + lines
            + OPTIONS + options + "---------------------- OUTPUTS ---------\nFairTen2\n"
            "------------------------- need this line -------------------------\n")
    path = tmp_path / "deck.dat"
    path.write_text(text, encoding="utf-8")
    return path


TWO_LINES_POINTS = """\
1 Fixed -400 0 -100 0 0 0 0
2 Free -200 0 -100 0 0 0 0
3 Coupled 0 0 -10 0 0 0 0
"""
TWO_LINES = """\
1 chain 1 2 250 25 -
2 chain 2 3 200 10 -
"""


def test_two_lines_become_two_sections(tmp_path):
    d = read_moordyn_deck(deck(tmp_path, TWO_LINES_POINTS, TWO_LINES))
    model = d.model
    assert [s.length for s in model.sections] == [250.0, 200.0]
    assert [s.segment_length for s in model.sections] == [10.0, 20.0]
    assert discretise(model).n_segments == 35
    assert model.anchor.tolist() == [-400.0, 0.0, -100.0]
    assert model.fairlead.tolist() == [0.0, 0.0, -10.0]
    assert model.environment.water_depth == 100.0
    assert model.soil is None
    assert model.description == "a test deck"
    assert (d.dt_max, d.fairlead_point, d.line_ids, d.flipped) == (0.001, 3, (1, 2),
                                                                   (False, False))


def test_line_type_conversions(tmp_path):
    """Mass/m is the dry mass; CdAx on the wetted perimeter becomes pi * CdAx on D."""
    section = read_moordyn(deck(tmp_path, TWO_LINES_POINTS, TWO_LINES)).sections[0]
    assert section.dry_mass == 300.0
    assert section.masses(1025.0)[1] == pytest.approx(300.0 - 1025.0 * math.pi * 0.2**2 / 4, rel=1e-12)
    assert (section.diameter, section.axial_stiffness, section.cdn, section.can,
            section.cat) == (0.2, 1e9, 2.4, 1.0, 0.5)
    assert section.cdt == pytest.approx(math.pi * 0.3, rel=1e-15)


def test_negative_ba_is_moordyns_damping_ratio(tmp_path):
    """BA = -zeta: BA = zeta * (UnstrLen/NumSegs) * sqrt(EA * Mass/m), as MoorDyn logs it."""
    model = read_moordyn(deck(tmp_path, TWO_LINES_POINTS, TWO_LINES, ba="-0.5"))
    expected = [0.5 * length * math.sqrt(1e9 * 300.0) for length in (10.0, 20.0)]
    assert [s.axial_damping for s in model.sections] == pytest.approx(expected, rel=1e-15)


def test_line_direction_does_not_matter(tmp_path):
    """Lines may run fairlead to anchor (end A at the fairlead)."""
    flipped = "1 chain 2 1 250 25 -\n2 chain 3 2 200 10 -\n"
    d = read_moordyn_deck(deck(tmp_path, TWO_LINES_POINTS, flipped))
    assert d.flipped == (True, True)
    straight = read_moordyn(deck(tmp_path, TWO_LINES_POINTS, TWO_LINES))
    assert [s.length for s in d.model.sections] == [s.length for s in straight.sections]


def test_options_and_warnings(tmp_path):
    options = "1020 WtrDnsty\n9.81 gravity\n2e6 kBot\n1e5 cBot\nRK4 tScheme\n1 ICgenDynamic\n"
    with warnings.catch_warnings():
        warnings.simplefilter("error")      # MoorDyn's own solver options: no warning
        model = read_moordyn(deck(tmp_path, TWO_LINES_POINTS, TWO_LINES, options))
    assert (model.environment.water_density, model.environment.gravity) == (1020.0, 9.81)
    assert (model.seabed.stiffness, model.seabed.damping) == (2e6, 1e5)
    with pytest.warns(UserWarning, match=r"deck.dat:\d+: unknown option 'Bogus'"):
        read_moordyn(deck(tmp_path, TWO_LINES_POINTS, TWO_LINES, "3 Bogus\n"))
    with pytest.warns(UserWarning, match="WaveKin = 1 is ignored"):
        read_moordyn(deck(tmp_path, TWO_LINES_POINTS, TWO_LINES, "1 WaveKin\n"))


def test_soil_options_allow_an_embedded_padeye(tmp_path):
    points = TWO_LINES_POINTS.replace("1 Fixed -400 0 -100", "1 Fixed -400 0 -105")
    with pytest.raises(ConfigError, match="below WtrDpth") as info:
        read_moordyn(deck(tmp_path, points, TWO_LINES))
    assert info.value.field == "deck.dat:10"
    model = read_moordyn(deck(tmp_path, points, TWO_LINES, "1450 SoilSuGradient\n0.02 SoilSlip\n"))
    assert (model.soil.su_gradient, model.soil.slip_distance, model.soil.nc) == (1450.0, 0.02, 7.6)


ERRORS = [
    ("1 Fixed -400 0 -100 0 0 0 0\n2 Free -200 0 -100 50 0 0 0\n3 Coupled 0 0 -10 0 0 0 0\n",
     TWO_LINES, "deck.dat:11", "mass, volume or drag area"),
    ("1 Fixed -400 0 -100 0 0 0 0\n2 Body1 -200 0 -100 0 0 0 0\n3 Coupled 0 0 -10 0 0 0 0\n",
     TWO_LINES, "deck.dat:11", "bodies"),
    (TWO_LINES_POINTS + "4 Coupled 0 10 -10 0 0 0 0\n",
     TWO_LINES + "3 chain 2 4 200 10 -\n", "deck.dat:13", "several fairleads"),
    (TWO_LINES_POINTS + "4 Fixed -400 50 -100 0 0 0 0\n",
     TWO_LINES + "3 chain 4 2 200 10 -\n", "deck.dat:13", "several anchors"),
    (TWO_LINES_POINTS + "4 Free -300 50 -100 0 0 0 0\n",
     TWO_LINES + "3 chain 2 4 200 10 -\n", "deck.dat:11", "bridles"),
    (TWO_LINES_POINTS, "1 chain 1 2 250 25 -\n2 chain R1B 3 200 10 -\n", "deck.dat:17", "rods"),
    (TWO_LINES_POINTS, "1 chain 1 2 250 25.5 -\n2 chain 2 3 200 10 -\n", "deck.dat:16",
     "NumSegs"),
    (TWO_LINES_POINTS, "1 wire 1 2 250 25 -\n2 chain 2 3 200 10 -\n", "deck.dat:16",
     "unknown line type"),
]


@pytest.mark.parametrize("points, lines, field, message", ERRORS)
def test_unsupported_features_name_the_line(tmp_path, points, lines, field, message):
    with pytest.raises(ConfigError, match=message) as info:
        read_moordyn(deck(tmp_path, points, lines))
    assert info.value.field == field


def test_rod_section_is_an_error(tmp_path):
    rods = ("---------------------- RODS ----------\nID RodType AttachA AttachB NumSegs "
            "Outputs\n(#) (name) (#/key) (#/key) (-) (-)\n1 rod Body1 Body1 1 -\n")
    with pytest.raises(ConfigError, match="rods are not supported") as info:
        read_moordyn(deck(tmp_path, TWO_LINES_POINTS, TWO_LINES, extra=rods))
    assert info.value.field == "deck.dat:10"


def test_water_depth_is_required(tmp_path):
    path = deck(tmp_path, TWO_LINES_POINTS, TWO_LINES)
    path.write_text(path.read_text().replace("100 WtrDpth\n", ""))
    with pytest.raises(ConfigError, match="WtrDpth"):
        read_moordyn(path)


@pytest.mark.parametrize("letter", "ABCD")
def test_bundled_deck_gives_the_toml_statics(letter):
    """moorline/cases/xiong2016-X.dat discretises as the TOML case (the fine zone is a line of
    its own) and gives the same static solution to 1e-9."""
    toml = load_config(f"xiong2016-{letter}")
    dat = load_config(Path(str(files("moorline") / "cases" / f"xiong2016-{letter}.dat")))
    assert (toml.soil is None) == (dat.soil is None)
    mesh_toml, mesh_dat = discretise(toml), discretise(dat)
    np.testing.assert_allclose(mesh_dat.length, mesh_toml.length, rtol=1e-14)
    np.testing.assert_allclose(mesh_dat.weight, mesh_toml.weight, rtol=1e-14)
    a, b = solve_static(toml), solve_static(dat)
    for name in ("fairlead_force", "anchor_force", "tdp_force", "tdp_position"):
        ref = getattr(a, name)
        assert np.max(np.abs(getattr(b, name) - ref)) <= 1e-9 * np.max(np.abs(ref)), name
    assert b.embedded_length == pytest.approx(a.embedded_length, rel=1e-9, abs=1e-12)


def test_write_read_round_trip(tmp_path):
    """Every section property survives; the soil is written as the Soil* options."""
    model = load_config("xiong2016-A")
    path = tmp_path / "a.dat"
    write_moordyn(model, path, dt_max=2e-4, options={"ICgenDynamic": 1, "dtm": 1e-4})
    d = read_moordyn_deck(path)
    assert d.dt_max == 1e-4                       # the options override the writer's value
    assert d.model.soil == model.soil
    assert np.array_equal(d.model.anchor, model.anchor)
    again = discretise(d.model)
    np.testing.assert_allclose(again.length, discretise(model).length, rtol=1e-14)
    for field in ("axial_stiffness", "diameter", "dry_mass", "cdn", "cdt", "can", "cat"):
        np.testing.assert_allclose(getattr(again, field), getattr(discretise(model), field),
                                   rtol=1e-14, err_msg=field)
    assert "Soil omitted in MoorDyn" in path.read_text()


def test_writer_refuses_a_current(tmp_path):
    model = load_config("xiong2016-D")
    model = replace(model, environment=replace(
        model.environment, current=Current(z=np.array([-310.0, 0.0]), velocity=np.zeros((2, 3)))))
    with pytest.raises(ConfigError, match="current"):
        write_moordyn(model, tmp_path / "c.dat")


def test_export_moordyn_command(tmp_path, capsys):
    """``moorline export-moordyn`` places the Free points at the static equilibrium."""
    out = tmp_path / "d.dat"
    assert cli.main(["export-moordyn", "xiong2016-D", str(out)]) == 0
    assert "xiong2016-D: wrote" in capsys.readouterr().out
    static = solve_static(load_config("xiong2016-D"))
    assert solve_static(read_moordyn(out)).fairlead_tension == pytest.approx(
        static.fairlead_tension, rel=1e-9)
    free = [line.split() for line in out.read_text().splitlines() if " Free " in line]
    junction = discretise(load_config("xiong2016-D")).arc_length.tolist().index(20.0)
    np.testing.assert_allclose([float(v) for v in free[0][2:5]],
                               static.positions[junction], atol=1e-6)


def test_writer_places_free_points_where_it_is_told(tmp_path):
    """On the chord by default; at the given node positions otherwise (the writer solves
    nothing)."""
    model = load_config("xiong2016-D")
    mesh = discretise(model)
    chord = tmp_path / "chord.dat"
    write_moordyn(model, chord)
    share = mesh.arc_length[10] / mesh.arc_length[-1]
    row = next(line for line in chord.read_text().splitlines() if " Free " in line).split()
    np.testing.assert_allclose([float(v) for v in row[2:5]],
                               model.anchor + share * (model.fairlead - model.anchor), atol=1e-9)
    with pytest.raises(ConfigError, match="node positions"):
        write_moordyn(model, tmp_path / "bad.dat", positions=np.zeros((3, 3)))


def test_catenary_test_deck_reads():
    """The three-chain catenary of tests/test_moordyn.py: 55 segments (its statics against the
    elastic catenary: tests/test_references.py)."""
    model = read_moordyn(DATA / "catenary-3chain.dat")
    assert discretise(model).n_segments == 55


def test_nonlinear_ea_is_an_error(tmp_path):
    path = deck(tmp_path, TWO_LINES_POINTS, TWO_LINES)
    path.write_text(path.read_text().replace(" 1.0e9 ", " ea_curve.txt "))
    with pytest.raises(ConfigError, match="EA must be a number .tables") as info:
        read_moordyn(path)
    assert info.value.field == "deck.dat:6"
