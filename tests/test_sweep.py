"""Load-case sweeps (issue 13): a spec, worker processes, failures as rows, resume.

The cases are Case D of the paper (no soil: the fastest) under short surges, so that the
tests time the machinery, not the solver.
"""
from __future__ import annotations

import csv
import json
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import pytest

from optional_deps import require

from moorline import cli
from moorline.errors import ConfigError
from moorline.sweep import STAT_COLUMNS, cases_from_spec, load_spec, run, run_one

pytestmark = pytest.mark.integration

SPEC = """
[base]
line = "xiong2016-D"
duration = {duration}
output_dt = 0.1
solver = {{dt_max = 0.1}}
motion = {{kind = "surge", amplitude = 2.0, period = 10.0}}

[vary]
"motion.amplitude" = {amplitudes}
"motion.heading" = [0.0, 30.0]
"seabed.stiffness" = [3.0e6]
"""


def spec_file(tmp_path, duration=3.0, amplitudes="[1.0, 2.0, 3.0]", extra=""):
    path = tmp_path / "spec.toml"
    path.write_text(SPEC.format(duration=duration, amplitudes=amplitudes) + extra)
    return path


def test_the_spec_builds_validated_cases(tmp_path):
    cases = load_spec(spec_file(tmp_path, amplitudes="{from = 1.0, to = 3.0, count = 3}"))
    assert len(cases) == 6 and len({c.case_id for c in cases}) == 6
    assert [dict(c.varied)["motion.amplitude"] for c in cases[::2]] == [1.0, 2.0, 3.0]
    turned = cases[1].case.motion.direction
    assert turned == pytest.approx((3**0.5 / 2, 0.5, 0.0))


@pytest.mark.parametrize("vary, field", [
    ('"soil.su_gradnt" = [1.0]', "soil.su_gradnt"),
    ('"motion.amplitude" = []', "vary.motion.amplitude"),
    ('"motion.period" = {from = 1.0, to = 2.0, count = 0}', "vary.motion.period.count"),
    ('"sections[1].length" = ["long"]', "sections[1].length"),
    ('"sections[7].length" = [1.0]', "sections[7].length"),
    ('"colour" = [1]', "colour"),
])
def test_spec_errors_name_the_field(tmp_path, vary, field):
    data = {"base": {"line": "xiong2016-A", "duration": 10.0,
                     "motion": {"kind": "surge", "amplitude": 1.0, "period": 10.0}}}
    import tomllib

    data["vary"] = tomllib.loads(vary)
    with pytest.raises(ConfigError) as info:
        cases_from_spec(data, tmp_path)
    assert info.value.field == field


def test_spec_errors_exit_2_with_one_line(tmp_path, capsys):
    path = spec_file(tmp_path, extra='"mesh.fine_lenght" = [1.0]\n')
    assert cli.main(["sweep", str(path), "--out", str(tmp_path / "out"), "--workers", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "mesh.fine_lenght" in err[0]


@pytest.mark.slow
def test_failed_cases_are_rows_and_the_exit_code_says_so(tmp_path, capsys):
    """An amplitude that carries the fairlead out of the line's reach fails its case; the
    others run; exit 3."""
    path = spec_file(tmp_path, duration=6.0, amplitudes="[1.0, 400.0]")
    out = tmp_path / "out"
    assert cli.main(["sweep", str(path), "--out", str(out), "--workers", "0"]) == 3
    rows = list(csv.DictReader((out / "results.csv").open()))
    assert len(rows) == 4
    bad = [r for r in rows if r["status"] == "failed"]
    assert {r["motion.amplitude"] for r in bad} == {"400.0"}
    assert all(r["error"] == "ConfigError" and "reaches" in r["message"] for r in bad)
    assert all(r["fairlead_tension_max"] for r in rows if r["status"] == "ok")


def test_without_dask_the_sweep_says_how_to_install_it(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "distributed", None)
    path = spec_file(tmp_path)
    assert cli.main(["sweep", str(path), "--out", str(tmp_path / "o"), "--workers", "2"]) == 2
    assert "pip install 'moorline[sweep]'" in capsys.readouterr().err


@pytest.mark.slow
def test_a_2_worker_local_cluster_gives_the_in_process_table(tmp_path):
    """12 cases on a real 2-worker LocalCluster through the Python API with an explicitly
    created Client: every statistic equal to running the case in this process (bit for bit:
    the same code on the same inputs; the tolerance 1e-12 allows nothing physical)."""
    distributed = require("distributed")
    cases = load_spec(spec_file(tmp_path, amplitudes="[0.5, 1.0, 1.5, 2.0, 2.5, 3.0]"))
    assert len(cases) == 12
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster, \
            distributed.Client(cluster) as client:
        rows = run(cases, tmp_path / "out", client=client)
    assert [r["case_id"] for r in rows] == [c.case_id for c in cases]
    for case, row in zip(cases, rows):
        here = run_one(case.case)
        assert row["status"] == here["status"] == "ok"
        for column, _, _ in STAT_COLUMNS:
            if column == "utilisation_max":          # Case D has no breaking load
                assert row[column] is here[column] is None
            else:
                assert row[column] == pytest.approx(here[column], rel=1e-12, abs=0.0)
        assert row["evaluations"] == here["evaluations"]
    table = list(csv.DictReader((tmp_path / "out" / "results.csv").open()))
    assert [float(r["fairlead_tension_max"]) for r in table] == [
        r["fairlead_tension_max"] for r in rows]


@pytest.mark.slow
def test_a_killed_sweep_resumes_without_running_a_case_twice(tmp_path):
    """SIGTERM to the CLI after some cases, then --resume: the table is complete and equal
    to the cases run in this process, and the cases finished before the kill were not run
    again (their files are unchanged, wall time included)."""
    require("distributed")
    # 200 s cases (~0.1-0.2 s of wall time each with the compiled kernels): long enough
    # that the 12 cases cannot all finish between two polls of the folder below (with 8 s
    # cases, ~10 ms each, a fresh-clone CI run once saw all 12 done before the kill)
    path = spec_file(tmp_path, duration=200.0, amplitudes="[0.5, 1.0, 1.5, 2.0, 2.5, 3.0]")
    out = tmp_path / "out"
    command = [sys.executable, "-m", "moorline", "sweep", str(path), "--out", str(out),
               "--workers", "2"]
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while len(list((out / "cases").glob("*.json"))) < 3 and time.monotonic() < deadline:
        if proc.poll() is not None:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=60)
    before = {p.name: p.read_text() for p in (out / "cases").glob("*.json")}
    assert 3 <= len(before) < 12, "the sweep should have been stopped part way"
    assert not (out / "results.csv").exists()
    done = subprocess.run(command + ["--resume"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    after = {p.name: p.read_text() for p in (out / "cases").glob("*.json")}
    assert len(after) == 12
    assert all(after[name] == text for name, text in before.items())
    rows = {r["case_id"]: r for r in csv.DictReader((out / "results.csv").open())}
    for case in load_spec(path):
        here = run_one(case.case)
        assert float(rows[case.case_id]["fairlead_tension_max"]) == pytest.approx(
            here["fairlead_tension_max"], rel=1e-12)
        assert json.loads(after[f"{case.case_id}.json"])["status"] == "ok"


def test_resume_with_an_in_process_executor_skips_what_is_done(tmp_path):
    cases = load_spec(spec_file(tmp_path, duration=1.0, amplitudes="[1.0]"))
    first = run(cases[:1], tmp_path / "o", executor=ThreadPoolExecutor(1))
    stamp = (tmp_path / "o" / "cases" / f"{cases[0].case_id}.json").stat().st_mtime_ns
    rows = run(cases, tmp_path / "o", executor=ThreadPoolExecutor(1), resume=True)
    assert rows[0] == first[0] and len(rows) == 2
    assert (tmp_path / "o" / "cases" / f"{cases[0].case_id}.json").stat().st_mtime_ns == stamp


def test_the_table_has_embedded_length_and_utilisation(tmp_path):
    """Case A (soil) under a 1 cm surge for 1 s: the embedded length stays the static one
    (to 1e-4 relative: a centimetre of fairlead motion moves the embedment by micrometres;
    a wrong quantity, e.g. the unstretched length or zero, is off by far more); the
    utilisation of the fairlead chain scales with 1/breaking_load exactly and is the top
    segment's tension, within 3 % of the fairlead reaction (which adds the lumped weight and
    drag of the fairlead node's half segments); without any breaking load the column is
    empty; results.parquet (with pyarrow) holds the same table as results.csv."""
    from moorline.io.config import load_config
    from moorline.statics import solve_static

    spec = {"base": {"line": "xiong2016-A", "duration": 1.0, "output_dt": 0.1,
                     "motion": {"kind": "surge", "amplitude": 0.01, "period": 10.0}},
            "vary": {"sections[2].breaking_load": [5.0e6, 1.0e7]}}
    rows = run(cases_from_spec(spec), tmp_path / "o", executor=ThreadPoolExecutor(1))
    static = solve_static(load_config("xiong2016-A")).embedded_length
    assert static > 1.0
    for row in rows:
        assert row["status"] == "ok"
        assert row["case_time"] > row["wall_time"] > 0.0      # the statics are outside the loop
        for stat in ("max", "min", "mean"):
            assert row[f"embedded_length_{stat}"] == pytest.approx(static, rel=1e-4)
    assert rows[0]["utilisation_max"] == pytest.approx(2 * rows[1]["utilisation_max"],
                                                       rel=1e-12)
    assert rows[0]["utilisation_max"] * 5.0e6 == pytest.approx(
        rows[0]["fairlead_tension_max"], rel=3e-2)
    table = list(csv.DictReader((tmp_path / "o" / "results.csv").open()))
    assert float(table[0]["utilisation_max"]) == rows[0]["utilisation_max"]
    unrated = run(cases_from_spec({**spec, "vary": {"motion.amplitude": [0.01]}}),
                  tmp_path / "u", executor=ThreadPoolExecutor(1))
    assert unrated[0]["utilisation_max"] is None
    assert list(csv.DictReader((tmp_path / "u" / "results.csv").open()))[0][
        "utilisation_max"] == ""
    try:
        import pyarrow.parquet
    except ImportError:
        return
    parquet = pyarrow.parquet.read_table(tmp_path / "o" / "results.parquet").to_pylist()
    assert [r["utilisation_max"] for r in parquet] == [r["utilisation_max"] for r in rows]
    assert list(parquet[0]) == list(table[0])


def test_a_case_table_motion_files_dof_and_section_fields(tmp_path):
    """An explicit CSV of cases times the grid, a folder of motion files, a sway/heave dof
    and ``sections[1].length``: each reaches the case it names."""
    (tmp_path / "motions").mkdir()
    for k, amplitude in enumerate((1.0, 2.0)):
        (tmp_path / "motions" / f"m{k}.csv").write_text(
            "time,x,y,z\n0,0,0,0\n2.5,%g,0,0\n5,0,0,0\n7.5,0,0,0\n10,0,0,0\n" % amplitude)
    (tmp_path / "cases.csv").write_text("sections[1].length,motion.interpolation\n"
                                        "216.0,linear\n218.5,cubic\n")
    spec = {"table": "cases.csv",
            "base": {"line": "xiong2016-A", "duration": 10.0,
                     "motion": {"kind": "table", "relative": True, "file": "motions/m0.csv"}},
            "vary": {"motion.file": {"folder": "motions"}}}
    cases = cases_from_spec(spec, tmp_path)
    assert [dict(c.varied) for c in cases] == [
        {"sections[1].length": length, "motion.interpolation": way, "motion.file": file}
        for length, way in ((216.0, "linear"), (218.5, "cubic"))
        for file in ("motions/m0.csv", "motions/m1.csv")]
    assert [c.case.model().sections[1].length for c in cases] == [216.0, 216.0, 218.5, 218.5]
    assert cases[3].case.motion.interpolation == "cubic"
    assert cases[3].case.motion.positions[1][0] == 2.0 and cases[3].case.motion.relative
    assert len({c.case_id for c in cases}) == 4
    surge = {"kind": "surge", "amplitude": 1.0, "period": 10.0}
    base = {"line": "xiong2016-A", "duration": 10.0, "motion": surge}
    turned = cases_from_spec({"base": base, "vary": {"motion.dof": ["sway"],
                                                     "motion.heading": [90.0]}}, tmp_path)
    assert turned[0].case.motion.direction == pytest.approx((-1.0, 0.0, 0.0), abs=1e-15)
    heave = cases_from_spec({"base": base, "vary": {"motion.dof": ["heave"]}}, tmp_path)
    assert heave[0].case.motion.direction == (0.0, 0.0, 1.0)


@pytest.mark.parametrize("spec, field, value", [
    ({"table": "nope.csv"}, "table", "nope.csv"),
    ({"table": "bad.csv"}, "soil.su_gradnt", 2.0),
    ({"vary": {"motion.file": {"folder": "nowhere"}}}, "vary.motion.file.folder", "nowhere"),
    ({"vary": {"motion.dof": ["roll"]}}, "base.motion.dof", "roll"),
    ({"vary": {"motion.dof": ["heave"], "motion.heading": [10.0]}}, "base.motion.heading",
     10.0),
    ({"vary": {"soil.su_gradient": {"folder": "."}}}, "vary.soil.su_gradient",
     {"folder": "."}),
])
def test_table_and_motion_errors_name_the_field_and_value(tmp_path, spec, field, value):
    (tmp_path / "bad.csv").write_text("motion.amplitude,soil.su_gradnt\n1.0,2.0\n2.0,3.0\n")
    data = {"base": {"line": "xiong2016-A", "duration": 10.0,
                     "motion": {"kind": "surge", "amplitude": 1.0, "period": 10.0}}, **spec}
    with pytest.raises(ConfigError) as info:
        cases_from_spec(data, tmp_path)
    assert (info.value.field, info.value.value) == (field, value)
    if spec.get("table") == "bad.csv":
        assert "(case bad.csv:2)" in str(info.value)


def test_sweep_report_draws_the_extremes_and_lists_the_worst_cases(tmp_path, capsys):
    """``moorline sweep report DIR`` on a finished 6-case sweep (one failed): the worst case
    printed first is the one of the largest max fairlead tension in results.csv, the failure
    is listed, and a PNG is drawn."""
    pytest.importorskip("matplotlib")
    path = spec_file(tmp_path, duration=6.0, amplitudes="[0.5, 1.0, 400.0]")
    out = tmp_path / "out"
    assert cli.main(["sweep", str(path), "--out", str(out), "--workers", "0"]) == 3
    capsys.readouterr()
    assert cli.main(["sweep", "report", str(out)]) == 0
    printed = capsys.readouterr().out.splitlines()
    table = [r for r in csv.DictReader((out / "results.csv").open()) if r["status"] == "ok"]
    worst = max(table, key=lambda r: float(r["fairlead_tension_max"]))
    assert printed[0].startswith("6 cases, 2 failed")
    assert printed[1].split()[0] == worst["case_id"]
    assert f"{float(worst['fairlead_tension_max']) / 1e3:.1f} kN" in printed[1]
    assert sum(line.strip().startswith("failed ") for line in printed) == 2
    png = (out / "report.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000


def test_sweep_report_of_a_folder_without_a_table_exits_2(tmp_path, capsys):
    assert cli.main(["sweep", "report", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "results.csv" in err[0]
    assert cli.main(["sweep", str(tmp_path / "spec.toml")]) == 2
    assert "--out" in capsys.readouterr().err
