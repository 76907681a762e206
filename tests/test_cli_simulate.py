"""`moorline simulate`: statistics, CSV, plot, JSON, and a failure mid-run."""
import csv
import json

import pytest

from moorline import cli
from moorline.dynamics import LineSimulator
from moorline.errors import ConvergenceError
from moorline.runs import COLUMNS

ARGS = ["simulate", "xiong2016-D", "--amplitude", "2", "--period", "10", "--periods", "1",
        "--dt", "0.1"]


@pytest.mark.slow
def test_simulate_json_csv_plot(tmp_path, capsys):
    out_csv, out_png = tmp_path / "run.csv", tmp_path / "run.png"
    assert cli.main(ARGS + ["--json", "--csv", str(out_csv), "--plot", str(out_png)]) == 0
    stats = json.loads(capsys.readouterr().out)
    for key in ("fairlead_tension", "anchor_tension"):
        assert set(stats[key]) == {"max", "min", "mean"}
        assert stats[key]["min"] <= stats[key]["mean"] <= stats[key]["max"]
    assert set(stats["tdp_x"]) == {"max", "min"} and stats["real_time_factor"] > 0
    assert stats["solver"]["steps"] == 100                 # 10 s at dt_max 0.1 s
    assert stats["solver"]["evaluations"] > stats["solver"]["steps"]
    rows = list(csv.reader(out_csv.open()))
    assert tuple(rows[0]) == COLUMNS and len(rows) == 1 + 101
    assert float(rows[-1][0]) == pytest.approx(10.0)
    assert out_png.stat().st_size > 10_000


def test_simulate_failure_keeps_csv_and_exits_nonzero(tmp_path, capsys, monkeypatch):
    original = LineSimulator._newton_step

    def failing(self, state, t1, path, *damping):
        if t1 > 0.55:
            raise ConvergenceError("forced", iterations=3, residual=1.0, time=t1)
        return original(self, state, t1, path, *damping)

    monkeypatch.setattr(LineSimulator, "_newton_step", failing)
    out_csv = tmp_path / "run.csv"
    assert cli.main(ARGS + ["--csv", str(out_csv)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "t = 0.6 s" in err[0]
    rows = list(csv.reader(out_csv.open()))
    assert float(rows[-1][0]) == pytest.approx(0.5)


def test_simulate_out_of_reach_stops_with_the_reason(tmp_path, capsys):
    out_csv = tmp_path / "run.csv"
    args = ARGS[:2] + ["--amplitude", "300", "--period", "10", "--periods", "1", "--dt", "0.1"]
    assert cli.main(args + ["--csv", str(out_csv)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "the line reaches" in err[0] and "run stopped at t =" in err[0]
    rows = list(csv.reader(out_csv.open()))
    assert 1 < len(rows) < 102
