"""Regression snapshots: values copied from the program's own output, with no independent
source. They guard against unintended change only; a deliberate change of the model may
update them, saying why in the commit. Independent checks live in the validation tests.
"""
from pathlib import Path

import pytest

from moorline import solve_static
from moorline.io.moordyn import read_moordyn

DATA = Path(__file__).parent / "data"


def test_snapshot_catenary_deck_touchdown():
    """The three-chain catenary deck's static TDP x, -149.91 m when taken (the elastic
    catenary gives -152.57 m; the lumped chain's crossing sits within the TDP's segment:
    tests/test_references.py::test_catenary_deck_against_the_elastic_catenary)."""
    res = solve_static(read_moordyn(DATA / "catenary-3chain.dat"))
    assert res.tdp_position[0] == pytest.approx(-149.9, abs=0.1)
