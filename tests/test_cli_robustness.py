"""Bad input and failures on the command line (issue 11 items 6-7): one line on stderr,
exit 2 for bad input and 1 for a solver failure, never a traceback; Ctrl-C keeps the CSV
and exits 130; --output-dt does not change the integration when --dt-max is given."""
from __future__ import annotations

import csv
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
CASE_A = (ROOT / "moorline" / "cases" / "xiong2016-A.toml").read_text()
RUN = ["simulate", "xiong2016-D", "--amplitude", "2", "--period", "10", "--periods", "1.5"]


def config(tmp_path: Path, name: str, old: str, new: str) -> str:
    assert old in CASE_A
    path = tmp_path / f"{name}.toml"
    path.write_text(CASE_A.replace(old, new))
    return str(path)


def kn_stiffness(tmp_path):
    path = tmp_path / "kn.toml"
    path.write_text(CASE_A.replace("axial_stiffness = 1.22e9", "axial_stiffness = 1.22e6")
                    .replace("axial_stiffness = 3.48e8", "axial_stiffness = 3.48e5"))
    return str(path)


#: id -> (arguments, or a function of tmp_path giving them; exit status; stderr fragment)
CASES = {
    "dt 0": (RUN + ["--dt", "0"], 2, "--output-dt = 0.0"),
    "dt nan": (RUN + ["--dt", "nan"], 2, "--output-dt = nan"),
    "periods nan": (RUN[:-1] + ["nan"], 2, "--periods = nan"),
    "periods inf": (RUN[:-1] + ["inf"], 2, "--periods = inf"),
    "length 1e30": (lambda p: ["static", config(p, "long", "length = 100.0",
                                                "length = 1e30")], 2,
                    "sections[0].length = 1e+30"),
    "plot xyz": (RUN + ["--plot", "x.xyz"], 2, "--plot = 'x.xyz'"),
    "dt-max 0": (RUN + ["--dt-max", "0"], 2, "--dt-max = 0.0"),
    "dt 20": (RUN + ["--dt", "20"], 2, "samples per period"),
    "period 0.001": (["simulate", "xiong2016-D", "--amplitude", "2", "--period", "0.001",
                      "--periods", "2"], 2, "samples per period"),
    "shorter than a period": (RUN[:-1] + ["0.5"], 2, "--periods = 0.5"),
    "csv folder missing": (lambda p: RUN + ["--csv", str(p / "no" / "x.csv")], 2,
                           "--csv ="),
    "csv is a folder": (lambda p: RUN + ["--csv", str(p)], 2, "--csv ="),
    "output-dt not a multiple of dt-max": (RUN + ["--dt-max", "0.1", "--output-dt", "0.05"],
                                           2, "whole multiple of --dt-max"),
    "anchor above the water": (lambda p: ["static", config(
        p, "above", "position = [0.0, 0.0, -310.0]", "position = [0.0, 0.0, 10.0]")], 2,
        "below the still water level"),
    "anchor in mid-water": (lambda p: ["static", config(
        p, "mid", "position = [0.0, 0.0, -310.0]", "position = [0.0, 0.0, -100.0]")], 2,
        "mid_water = true"),
    "declared mid-water anchor that has no solution": (lambda p: ["static", config(
        p, "mid_declared", "position = [0.0, 0.0, -310.0]",
        "position = [0.0, 0.0, -100.0]\nmid_water = true")], 1, "the solver failed"),
    "stiffness in kN": (lambda p: ["static", kn_stiffness(p)], 1, "typed in kN?"),
}


def moorline(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "moorline", *args], capture_output=True,
                          text=True, timeout=timeout)


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_bad_input_and_failures_give_one_line_and_the_exit_status(name, tmp_path):
    args, status, fragment = CASES[name]
    done = moorline(*(args(tmp_path) if callable(args) else args))
    assert "Traceback" not in done.stderr, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("moorline: error: "), done.stderr
    assert fragment in lines[0]
    assert done.returncode == status


@pytest.mark.slow
def test_build_fmu_with_a_bad_config_is_one_line_exit_2(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[environment]\nwater_depth = -1\n")
    done = subprocess.run([sys.executable, str(ROOT / "build_fmu.py"), "--config", str(bad),
                           "--out", str(tmp_path)], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("build_fmu: error: ")


@pytest.mark.slow
def test_ctrl_c_keeps_the_csv_and_exits_130(tmp_path):
    out = tmp_path / "run.csv"
    process = subprocess.Popen([sys.executable, "-m", "moorline", "simulate", "xiong2016-D",
                                "--amplitude", "2", "--period", "10", "--periods", "10000",
                                "--csv", str(out)], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    time.sleep(15.0)                 # past the imports and the statics, into the run
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 130 and "Traceback" not in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "interrupted" in lines[0]
    assert "CSV written" in lines[0], "the run had not started after 15 s"
    rows = list(csv.reader(out.open()))
    assert rows[0][0] == "time" and len(rows) > 10


@pytest.mark.slow
def test_the_output_step_does_not_change_the_integration(tmp_path):
    """--dt-max 0.05 with --output-dt 0.05 and 0.1: the same internal steps, so the same
    states at the common times up to the Newton tolerance (measured 4e-8 of each column's
    scale; the bound 1e-6 is the FMU tests' 1e-9 loosened by the step times being summed
    differently). Before, the output step also set the internal step: the minimum fairlead
    tension moved from 188.5 to 221.6 kN between 0.01 and 0.1 s."""
    tables = []
    for output_dt in ("0.05", "0.1"):
        path = tmp_path / f"run_{output_dt}.csv"
        done = moorline("simulate", "xiong2016-A", "--amplitude", "6", "--period", "10",
                        "--periods", "1", "--dt-max", "0.05", "--output-dt", output_dt,
                        "--csv", str(path))
        assert done.returncode == 0, done.stderr
        tables.append(np.loadtxt(path, delimiter=",", skiprows=1))
    fine, coarse = tables
    scale = np.maximum(np.max(np.abs(coarse), axis=0), 1.0)
    assert np.max(np.abs(fine[::2] - coarse) / scale) < 1e-6
