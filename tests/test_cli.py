"""The command line, run as ``python -m moorline`` in a subprocess."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from moorline import ConvergenceError, cli, statics

CASES = ("xiong2016-A", "xiong2016-B", "xiong2016-C", "xiong2016-D")
STATIC_KEYS = {"case", "fairlead", "anchor", "tdp", "embedded_length", "nodes",
               "segment_tension", "iterations", "residual"}


def moorline(*args: str) -> subprocess.CompletedProcess:
    """Run the CLI in a fresh process (0.5-0.8 s here: the tests that do are marked slow)."""
    return subprocess.run([sys.executable, "-m", "moorline", *args], capture_output=True,
                          text=True, timeout=120)


@pytest.mark.slow
def test_cases_lists_the_four():
    run = moorline("cases")
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert [line.split()[0] for line in lines] == list(CASES)
    assert all(len(line.split()) > 1 for line in lines)


@pytest.mark.slow
def test_static_json_case_a():
    run = moorline("static", "xiong2016-A", "--json")
    assert run.returncode == 0, run.stderr
    out = json.loads(run.stdout)
    assert STATIC_KEYS <= out.keys()
    assert out["case"] == "xiong2016-A"
    assert {"force", "tension"} <= out["fairlead"].keys() & out["anchor"].keys()
    assert {"position", "tension"} <= out["tdp"].keys()
    assert out["fairlead"]["tension"] == pytest.approx(1763.4e3, rel=0.005)
    assert len(out["nodes"]) == len(out["segment_tension"]) + 1 == 37


@pytest.mark.slow
def test_static_table_and_fairlead_option():
    run = moorline("static", "xiong2016-B", "--fairlead", "195", "0", "0")
    assert run.returncode == 0, run.stderr
    assert "fairlead at (195, 0, 0) m" in run.stdout
    for label in ("fairlead", "anchor", "TDP", "TDP position", "embedded length", "iterations"):
        assert any(line.startswith(label) for line in run.stdout.splitlines()), label


@pytest.mark.slow
@pytest.mark.parametrize("args", [
    ("static", "BAD_CONFIG"),
    ("static", "xiong2016-A", "--fairlead", "1000", "0", "0"),
    ("static", "no-such-case"),
    ("stiffness", "BAD_CONFIG", "--x", "190:210:3"),
])
def test_config_error_exit_2_one_line(args, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[environment]\nwater_depth = -1\n")
    run = moorline(*(str(bad) if a == "BAD_CONFIG" else a for a in args))
    assert run.returncode == 2
    assert "Traceback" not in run.stderr
    lines = run.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("moorline: error: ")
    assert run.stdout == ""


@pytest.mark.slow
def test_stiffness_json_monotonic():
    run = moorline("stiffness", "xiong2016-A", "--x", "190:210:5", "--json")
    assert run.returncode == 0, run.stderr
    out = json.loads(run.stdout)
    assert out["x"] == [190.0, 195.0, 200.0, 205.0, 210.0]
    tensions = out["fairlead_tension"]
    assert len(tensions) == len(out["anchor_tension"]) == len(out["tdp_x"]) == 5
    assert all(a < b for a, b in zip(tensions, tensions[1:]))


@pytest.mark.slow
def test_stiffness_bad_range_is_a_usage_error():
    run = moorline("stiffness", "xiong2016-A", "--x", "190:210")
    assert run.returncode == 2
    assert "FROM:TO:N" in run.stderr and "Traceback" not in run.stderr


@pytest.mark.parametrize("args", [("static", "xiong2016-A"),
                                  ("stiffness", "xiong2016-C", "--x", "195:205:3")])
@pytest.mark.slow
def test_plot_writes_png(args, tmp_path):
    png = tmp_path / "figure.png"
    run = moorline(*args, "--plot", str(png))
    assert run.returncode == 0, run.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert png.stat().st_size > 1000


def test_convergence_error_exit_1(monkeypatch, capsys):
    def fail(*args, **kwargs):
        raise ConvergenceError("did not converge\nin 200 iterations", iterations=200,
                               residual=1.0)

    monkeypatch.setattr(statics, "solve_static", fail)
    assert cli.main(["static", "xiong2016-A"]) == 1
    assert capsys.readouterr().err == "moorline: error: did not converge in 200 iterations\n"


def test_missing_matplotlib_names_the_extra(monkeypatch, capsys, tmp_path):
    monkeypatch.setitem(sys.modules, "matplotlib.backends.backend_agg", None)
    assert cli.main(["static", "xiong2016-A", "--plot", str(tmp_path / "a.png")]) == 1
    assert "pip install moorline[plots]" in capsys.readouterr().err
