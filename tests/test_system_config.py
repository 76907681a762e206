"""System configurations: listed lines with their own definitions or a case, MoorDyn system
decks and their errors (one ConfigError naming the file's line or the field)."""
from __future__ import annotations

from importlib.resources import files

import numpy as np
import pytest

from moorline import ConfigError, solve_static
from moorline.io.config import load_config
from moorline.system import SystemStatics, load_system

pytestmark = pytest.mark.unit

DECK = (files("moorline") / "cases" / "systems" / "oc4-semi-moordyn.dat").read_text()


def test_listed_lines_with_a_case_and_own_tables(tmp_path):
    """Two listed lines: one from the bundled Case A line moved to its padeye and fairlead,
    one with its own tables; each solves as the single line it is."""
    path = tmp_path / "two.toml"
    path.write_text("""
name = "two"
[[lines]]
name = "embedded"
case = "xiong2016-A"
fairlead = [30.0, 0.0, 0.0]
anchor = [230.0, 0.0, -310.0]
[[lines]]
fairlead = [-30.0, 0.0, -14.0]
anchor = [-826.7, 0.0, -200.0]
[lines.environment]
water_depth = 200.0
[[lines.sections]]
length = 835.35
diameter = 0.0766
axial_stiffness = 7.536e8
dry_mass = 113.35
""")
    system = load_system(path)
    assert system.line_names == ("embedded", "line2")
    result = SystemStatics(system).solve()
    case_a = solve_static(load_config("xiong2016-A"))
    assert result.lines[0].fairlead_tension == pytest.approx(case_a.fairlead_tension, rel=1e-6)
    alone = solve_static(system.lines[1])
    assert result.lines[1].fairlead_tension == pytest.approx(alone.fairlead_tension, rel=1e-9)
    np.testing.assert_allclose(system.lines[0].anchor, [230.0, 0.0, -310.0])


@pytest.mark.parametrize("old, new, message", [
    ("1 Coupled 0 0 0 0 0 0 0 0 0 0 0 0", "1 Free 0 0 0 0 0 0 0 0 0 0 0 0", "Coupled"),
    ("6 Body1 20.434 -35.3927 -14.0 0 0 0 0", "6 Body2 20.434 -35.3927 -14.0 0 0 0 0",
     "Body1"),
    ("3 main 3 6 835.35 20 -", "3 main 3 5 835.35 20 -", "2 lines meet here"),
    ("---------------------- OPTIONS", "---------------------- RODS ---\nID RodType\n(#) (-)\n"
     "1 stub\n---------------------- OPTIONS", "rods are not supported"),
])
def test_system_deck_errors_name_the_line(tmp_path, old, new, message):
    assert old in DECK
    path = tmp_path / "deck.dat"
    path.write_text(DECK.replace(old, new, 1))
    with pytest.raises(ConfigError, match=message) as info:
        load_system(path)
    assert info.value.field.startswith("deck.dat")


def test_deck_neutral_pose_from_the_body_row(tmp_path):
    """The body's X0 .. y0 (degrees) is the neutral pose; the Body1 points stay body
    coordinates, so the lines' fairleads move with it."""
    path = tmp_path / "moved.dat"
    path.write_text(DECK.replace("1 Coupled 0 0 0 0 0 0 0 0 0 0 0 0",
                                 "1 Coupled 5 0 0 0 0 10 0 0 0 0 0 0", 1))
    system = load_system(path)
    np.testing.assert_allclose(system.neutral_pose, [5, 0, 0, 0, 0, np.radians(10)])
    np.testing.assert_allclose(system.fairleads[1], [-40.868, 0.0, -14.0])
    c, s = np.cos(np.radians(10)), np.sin(np.radians(10))
    np.testing.assert_allclose(system.lines[1].fairlead, [5 - 40.868 * c, -40.868 * s, -14.0])
