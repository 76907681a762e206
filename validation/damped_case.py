"""The paper's Case A with structural damping: each of its sections given the axial damping
[N s] of the matching section of tests/data/xiong2016-D-zeta05.dat (Case A's line in MoorDyn
with BA = -0.5, a damping ratio of 0.5 on the 2 m embedded-chain segments, 0.1 on the 10 m
ones). The paper gives no damping; this line shows what damping does to the snaps (tests/
test_accuracy.py, benchmarks/snap_sensitivity.py)."""
from __future__ import annotations

import dataclasses
from pathlib import Path

from moorline.io.config import load_config
from moorline.io.moordyn import read_moordyn
from moorline.model import LineModel

D_DECK = Path(__file__).resolve().parent.parent / "tests" / "data" / "xiong2016-D-zeta05.dat"
#: Case A's sections (ground chain, polyester, fairlead chain) -> the D deck's sections.
MATCHING = (0, 2, 3)


def damped_case_a() -> LineModel:
    """xiong2016-A with the D deck's axial damping (see the module)."""
    model = load_config("xiong2016-A")
    deck = read_moordyn(D_DECK).sections
    sections = tuple(dataclasses.replace(s, axial_damping=deck[i].axial_damping)
                     for s, i in zip(model.sections, MATCHING))
    return dataclasses.replace(model, sections=sections, name="xiong2016-A damped")
