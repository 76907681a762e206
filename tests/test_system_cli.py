"""``moorline system static | stiffness | offset | simulate``: JSON keys, tables, errors."""
from __future__ import annotations

import json

import numpy as np
import pytest

from moorline.cli import main

pytestmark = pytest.mark.integration


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_static_json_keys(capsys):
    data = _json(capsys, ["system", "static", "oc4-semi", "--pose", "5", "0", "0", "0", "0",
                          "0.02", "--json"])
    assert len(data["force"]) == 3 and len(data["moment"]) == 3
    assert len(data["lines"]) == 3
    for line in data["lines"]:
        assert {"fairlead_tension", "anchor_tension", "uplift_angle", "tdp"} <= set(line)
    assert data["force"][0] < 0 and data["moment"][2] < 0      # restoring surge and yaw


def test_stiffness_json_and_table(capsys):
    data = _json(capsys, ["system", "stiffness", "oc4-semi", "--json"])
    k = np.array(data["stiffness"])
    assert k.shape == (6, 6) and np.all(np.diag(k) > 0)
    assert main(["system", "stiffness", "xiong2016-3line"]) == 0
    assert "pitch" in capsys.readouterr().out


def test_offset_json(capsys):
    data = _json(capsys, ["system", "offset", "oc4-semi", "--force", "5e5", "0", "0",
                          "--json"])
    assert data["pose"][0] > 0
    assert data["force"][0] == pytest.approx(-5e5, rel=1e-5)


@pytest.mark.slow
def test_simulate_json(capsys, tmp_path):
    csv = tmp_path / "run.csv"
    data = _json(capsys, ["system", "simulate", "oc4-semi", "--dof", "surge", "--amplitude",
                          "2", "--period", "10", "--periods", "1", "--dt", "0.5", "--csv",
                          str(csv), "--plot", str(tmp_path / "run.png"), "--json"])
    assert (tmp_path / "run.png").stat().st_size > 1000
    assert set(data["lines"]) >= {"line[1].fairlead_tension", "line[3].anchor_tension"}
    header = csv.read_text().splitlines()[0].split(",")
    assert header[:7] == ["time", "x", "y", "z", "roll", "pitch", "yaw"]
    assert "line[2].fairlead_tension" in header


@pytest.mark.parametrize("argv, field", [
    (["system", "static", "no-such-system"], "config"),
    (["system", "static", "oc4-semi", "--pose", "900", "0", "0", "0", "0", "0"], "pose"),
    (["system", "offset", "oc4-semi", "--force", "1", "0", "0", "--dofs", "x,warp"], "dofs"),
    (["system", "simulate", "oc4-semi", "--dof", "surge"], "--dof"),
    (["system", "simulate", "oc4-semi", "--motion", "missing.csv"], "motion"),
])
def test_bad_input_is_one_line_exit_2(capsys, argv, field):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith(f"moorline: error: {field}")
