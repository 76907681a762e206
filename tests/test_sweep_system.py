"""Sweeps of mooring systems (issue 13 with issue 12's systems): a system as the base case,
6-DOF motions, dotted paths into the system configuration, the system row, failures as
rows, resume, and a real 2-worker LocalCluster against the cases run in this process.

The cases are short (3-6 s of the OC4 semi's three 20-segment chains), so that the tests
time the machinery, not the solver.
"""
from __future__ import annotations

import csv
import math
import pickle
from concurrent.futures import ThreadPoolExecutor
from importlib.resources import files

import numpy as np
import pytest

from optional_deps import require

from moorline import cli
from moorline.errors import ConfigError
from moorline.sweep import (PoseHarmonic, PoseTable, SystemCase, cases_from_spec, load_spec,
                            run, run_one, system_columns)
from moorline.system import load_system
from moorline.system.motions import harmonic, motion_from_csv
from moorline.system.series import run_motion
from moorline.system.simulator import SystemSimulator

pytestmark = pytest.mark.integration

SURGE = {"dof": "surge", "amplitude": 2.0, "period": 6.0}


def spec(vary: dict, system: str = "oc4-semi", duration: float = 3.0, **base) -> dict:
    return {"base": {"system": system, "duration": duration, "output_dt": 0.1,
                     "motion": dict(SURGE), **base}, "vary": vary}   # base may replace motion


def test_dotted_paths_reach_the_system_and_every_case_has_its_own_stable_id(tmp_path):
    """``lines[2].sections[0].length`` changes that line only, ``line.<field>`` every line,
    ``pattern.anchor_radius`` rebuilds the pattern (anchors moved, fairleads not); the ids
    are distinct, the same when the spec is read again, and survive a pickle."""
    vary = {"motion.heading": [0.0, 60.0], "lines[2].sections[0].length": [830.0, 835.35],
            "line.sections[0].breaking_load": [2.0e7],
            "pattern.anchor_radius": [820.0, 837.6]}
    cases = cases_from_spec(spec(vary), tmp_path)
    assert len(cases) == 8 and len({c.case_id for c in cases}) == 8
    assert [c.case_id for c in cases] == [c.case_id for c in cases_from_spec(spec(vary))]
    base = load_system("oc4-semi")
    first = cases[0].case
    assert isinstance(first, SystemCase)
    assert [line.sections[0].length for line in first.system.lines] == [835.35, 835.35, 830.0]
    assert all(line.sections[0].breaking_load == 2.0e7 for line in first.system.lines)
    assert math.hypot(*first.system.lines[0].anchor[:2]) == pytest.approx(820.0, rel=1e-12)
    assert math.hypot(*cases[1].case.system.lines[0].anchor[:2]) == pytest.approx(837.6)
    np.testing.assert_array_equal(first.system.fairleads, base.fairleads)
    assert cases[4].case.motion.heading == 60.0
    again = pickle.loads(pickle.dumps(cases[5]))
    assert again.case_id == cases[5].case_id and again.case == cases[5].case


@pytest.mark.parametrize("vary, field, value", [
    ({"lines[3].sections[0].length": [830.0]}, "lines[3].sections[0].length", 830.0),
    ({"lines[0].sections[0].lenth": [830.0]}, "lines[0].sections[0].lenth", 830.0),
    ({"line.colour": [1]}, "line.colour", 1),
    ({"line.sections[0].length": [-5.0]}, "line.sections[0].length", -5.0),
    ({"lines[1].sections[0].length": [100.0]}, "lines[1].sections[0].length", 100.0),
    ({"pattern.anchr": [1.0]}, "pattern.anchr", 1.0),
    ({"pattern.anchor_radius": ["far"]}, "pattern.anchor_radius", "far"),
    ({"colour": [1]}, "colour", 1),
    ({"motion.dof": ["twist"]}, "base.motion.dof", "twist"),
    ({"motion.dof": ["yaw"], "motion.heading": [30.0]}, "base.motion.heading", 30.0),
    ({"motion.amplitude": []}, "vary.motion.amplitude", []),
    ({"duration": [-1.0]}, "base.duration", -1.0),
    ({"motion.file": ["poses.csv"]}, "base.motion.file", "poses.csv"),     # not a harmonic's
])
def test_system_spec_errors_name_the_field_and_value(tmp_path, vary, field, value):
    with pytest.raises(ConfigError) as info:
        cases_from_spec(spec(vary), tmp_path)
    assert (info.value.field, info.value.value) == (field, value)


def test_pattern_fields_need_a_pattern_and_the_system_must_exist(tmp_path):
    with pytest.raises(ConfigError) as info:
        cases_from_spec(spec({"pattern.anchor_radius": [800.0]}, system="oc4-semi-moordyn"))
    assert info.value.field == "pattern.anchor_radius" and "no [pattern]" in str(info.value)
    with pytest.raises(ConfigError) as info:
        cases_from_spec(spec({}, system="oc5-spar"), tmp_path)
    assert (info.value.field, info.value.value) == ("base.system", "oc5-spar")
    with pytest.raises(ConfigError) as info:
        cases_from_spec({"base": {**spec({})["base"], "line": "xiong2016-A"}}, tmp_path)
    assert info.value.field == "base.line"
    with pytest.raises(ConfigError) as info:
        cases_from_spec(spec({}, motion={"kind": "table", "file": "nope.csv"}), tmp_path)
    assert (info.value.field, info.value.value) == ("base.motion.file", "nope.csv")
    (tmp_path / "bad.csv").write_text("time,x,y,z\n0,0,0,0\n1,1,0,0\n")
    with pytest.raises(ConfigError) as info:
        cases_from_spec(spec({}, motion={"kind": "table", "file": "bad.csv"}), tmp_path)
    assert (info.value.field, info.value.value) == ("base.motion.file", "bad.csv")
    assert "time,x,y,z,roll,pitch,yaw" in str(info.value)


def test_system_spec_errors_exit_2_with_one_line(tmp_path, capsys):
    path = tmp_path / "spec.toml"
    path.write_text('[base]\nsystem = "oc4-semi"\nduration = 3.0\n'
                    'motion = {dof = "surge", amplitude = 2.0, period = 6.0}\n'
                    '[vary]\n"lines[7].sections[0].length" = [830.0]\n')
    assert cli.main(["sweep", str(path), "--out", str(tmp_path / "o"), "--workers", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "lines[7].sections[0].length = 830.0" in err[0]
    assert not (tmp_path / "o").exists()


def test_pose_motions_are_the_cli_motions(tmp_path):
    """A harmonic DOF is ``moorline system simulate --dof``'s motion bit for bit; a heading
    of 90 deg turns a surge into a sway and a roll into a pitch; a pose table is
    ``--motion FILE``'s spline bit for bit."""
    neutral = np.array([1.0, 2.0, 0.0, 0.0, 0.0, 0.1])
    for dof, axis in (("surge", "x"), ("pitch", "pitch"), ("yaw", "yaw")):
        ours, cli_path = PoseHarmonic(dof, 0.3, 7.0).path(neutral), harmonic(axis, 0.3, 7.0,
                                                                              neutral=neutral)
        for t in (0.0, 1.3, 5.0, 12.2):
            for a, b in zip(ours(t), cli_path(t)):
                np.testing.assert_array_equal(a, b)
    for dof, turned in (("surge", "sway"), ("roll", "pitch")):
        a = PoseHarmonic(dof, 0.3, 7.0, heading=90.0).path(neutral)(5.0)
        b = PoseHarmonic(turned, 0.3, 7.0).path(neutral)(5.0)
        for x, y in zip(a, b):
            np.testing.assert_allclose(x, y, rtol=0, atol=1e-15)
    file = tmp_path / "poses.csv"
    file.write_text("time,x,y,z,roll,pitch,yaw\n0,0,0,0,0,0,0\n2,1.5,0.2,0.1,0.01,0.02,0\n"
                    "4,0.5,-0.3,0,0,0.01,0.03\n6,0,0,0,0,0,0\n")
    table, reference = PoseTable.from_csv(file).path(), motion_from_csv(file)
    for t in (0.0, 0.7, 3.9, 6.0):
        for a, b in zip(table(t), reference(t)):
            np.testing.assert_array_equal(a, b)
    assert pickle.loads(pickle.dumps(PoseTable.from_csv(file))) == PoseTable.from_csv(file)


def test_the_system_row_holds_the_run_s_extremes(tmp_path):
    """The row of a case against the same run made directly (``SystemSimulator`` and
    ``run_motion``, as ``moorline system simulate``) and reduced here: the force and moment
    extremes and each line's tension extremes over the last period, the TDP's distance from
    the padeye from the series' TDP columns, the utilisation of the chain within 3 % of
    the fairlead tension over its breaking load (the top segment's tension less the
    fairlead node's lumped weight and drag), the embedded length zero (no soil); the
    whole-system extremes are those of the lines."""
    cases = cases_from_spec(spec({"line.sections[0].breaking_load": [2.0e7]}, duration=6.0,
                                 window=3.0), tmp_path)
    row = run_one(cases[0].case)
    assert row["status"] == "ok" and row["wall_time"] > 0 and row["steps"] > 0
    case = cases[0].case
    sim = SystemSimulator(case.system)
    path = harmonic("x", 2.0, 6.0, neutral=case.system.neutral_pose)
    sim.initialise(path(0.0)[0])
    series = run_motion(sim, path, 6.0, 0.1)
    t = series.column("time")
    last = t >= 3.0 - 1e-9
    for axis in "xyz":
        for load in ("force", "moment"):
            v = series.column(f"{load}_{axis}")[last]
            assert (row[f"{load}_{axis}_max"], row[f"{load}_{axis}_min"]) == (v.max(), v.min())
    for i, line in enumerate(case.system.lines, start=1):
        for end in ("fairlead", "anchor"):
            v = series.column(f"line[{i}].{end}_tension")[last]
            assert row[f"line[{i}].{end}_tension_max"] == v.max()
            assert row[f"line[{i}].{end}_tension_min"] == v.min()
        d = np.hypot(series.column(f"line[{i}].tdp_x")[last] - line.anchor[0],
                     series.column(f"line[{i}].tdp_y")[last] - line.anchor[1])
        assert row[f"line[{i}].tdp_distance_max"] == pytest.approx(d.max(), rel=1e-14)
        assert row[f"line[{i}].tdp_distance_min"] == pytest.approx(d.min(), rel=1e-14)
        assert 100.0 < d.min() < d.max() < 837.6
        assert row[f"line[{i}].embedded_length_max"] == 0.0
        assert row[f"line[{i}].utilisation_max"] * 2.0e7 == pytest.approx(
            row[f"line[{i}].fairlead_tension_max"], rel=3e-2)
    for end in ("fairlead", "anchor"):
        assert row[f"{end}_tension_max"] == max(row[f"line[{i}].{end}_tension_max"]
                                                for i in (1, 2, 3))
        assert row[f"{end}_tension_min"] == min(row[f"line[{i}].{end}_tension_min"]
                                                for i in (1, 2, 3))
    assert row["utilisation_max"] == max(row[f"line[{i}].utilisation_max"] for i in (1, 2, 3))
    assert set(system_columns(3)) <= set(row)


def test_failures_are_rows_and_resume_skips_what_is_done(tmp_path, capsys):
    """A surge that carries the fairleads out of reach fails its cases mid-run (rows with
    the error and the time); the others run; exit 3. Then a sweep over a 3- and a 4-line
    pattern resumed after its first case: the finished case's file is not written again,
    the table is complete, equal to a fresh run, and has the fourth line's columns (empty
    for the 3-line case)."""
    path = tmp_path / "spec.toml"
    path.write_text('[base]\nsystem = "oc4-semi"\nduration = 3.0\n'
                    'motion = {dof = "surge", amplitude = 2.0, period = 6.0}\n'
                    '[vary]\n"motion.amplitude" = [1.0, 2000.0]\n"motion.heading" = [0.0]\n')
    out = tmp_path / "out"
    assert cli.main(["sweep", str(path), "--out", str(out), "--workers", "0"]) == 3
    rows = list(csv.DictReader((out / "results.csv").open()))
    assert [r["status"] for r in rows] == ["ok", "failed"]
    assert rows[1]["error"] == "ConfigError" and "reaches" in rows[1]["message"]
    assert rows[1]["message"].startswith("at t = ") and rows[1]["force_x_max"] == ""
    assert float(rows[0]["force_x_max"]) > 0
    vary = {"pattern.headings_deg": [[60.0, 180.0, 300.0], [45.0, 135.0, 225.0, 315.0]]}
    cases = cases_from_spec(spec(vary, duration=2.0))
    first = run(cases[:1], tmp_path / "r", executor=ThreadPoolExecutor(1))
    stamp = (tmp_path / "r" / "cases" / f"{cases[0].case_id}.json").stat().st_mtime_ns
    rows = run(cases, tmp_path / "r", executor=ThreadPoolExecutor(1), resume=True)
    assert rows[0] == first[0] and len(rows) == 2
    assert (tmp_path / "r" / "cases" / f"{cases[0].case_id}.json").stat().st_mtime_ns == stamp
    fresh = run(cases, tmp_path / "f", executor=ThreadPoolExecutor(1))
    for resumed, again in zip(rows, fresh):
        assert {k: v for k, v in resumed.items() if not k.endswith("_time")} == \
            {k: v for k, v in again.items() if not k.endswith("_time")}
    table = list(csv.DictReader((tmp_path / "r" / "results.csv").open()))
    assert table[0]["line[4].fairlead_tension_max"] == ""
    assert float(table[1]["line[4].fairlead_tension_max"]) > 0


@pytest.mark.slow
def test_a_2_worker_local_cluster_gives_the_in_process_system_table(tmp_path):
    """8 system cases (headings x a line's length x a pattern's anchor radius) on a real
    2-worker LocalCluster through the Python API: every column equal to the case run in
    this process (bit for bit: the same code on the same inputs; the tolerance 1e-12 allows
    nothing physical), and both fresh workers warmed before the first case."""
    distributed = require("distributed")
    vary = {"motion.heading": [0.0, 60.0], "lines[2].sections[0].length": [830.0, 835.35],
            "pattern.anchor_radius": [820.0, 837.6]}
    cases = cases_from_spec(spec(vary), tmp_path)

    def warmed():
        import sys
        cache = sys.modules.get("moorline.kernels.cache")
        return bool(cache and cache._warmed)

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster, \
            distributed.Client(cluster) as client:
        assert list(client.run(warmed).values()) == [False, False]
        rows = run(cases, tmp_path / "out", client=client)
        assert list(client.run(warmed).values()) == [True, True]
    assert [r["case_id"] for r in rows] == [c.case_id for c in cases]
    for case, row in zip(cases, rows):
        here = run_one(case.case)
        assert row["status"] == here["status"] == "ok"
        for column in system_columns(3):
            if here[column] is None:                 # no breaking load: no utilisation
                assert row[column] is None and column.endswith("utilisation_max")
            else:
                assert row[column] == pytest.approx(here[column], rel=1e-12, abs=0.0), column
        assert (row["steps"], row["evaluations"]) == (here["steps"], here["evaluations"])
    table = list(csv.DictReader((tmp_path / "out" / "results.csv").open()))
    assert [float(r["moment_z_max"]) for r in table] == [r["moment_z_max"] for r in rows]


def test_a_folder_of_pose_files_is_varied_and_runs(tmp_path):
    """``"motion.file" = {folder = ...}`` over recorded poses (a surge and a pitch): each
    case carries its table, runs, and its statistics window is the whole run; a duration
    past a table's end is an error naming it."""
    (tmp_path / "poses").mkdir()
    for name, column in (("surge", 1), ("pitch", 5)):
        rows = ["time,x,y,z,roll,pitch,yaw"]
        for k in range(31):
            pose = [0.0] * 6
            pose[column - 1] = (1.0 if column == 1 else 0.01) * math.sin(k / 30 * math.pi)
            rows.append(",".join(map(str, [k * 0.1, *pose])))
        (tmp_path / "poses" / f"{name}.csv").write_text("\n".join(rows) + "\n")
    motion = {"kind": "table", "file": "poses/surge.csv"}
    cases = cases_from_spec(spec({"motion.file": {"folder": "poses"}}, motion=motion),
                            tmp_path)
    assert [c.case.motion.source for c in cases] == ["poses/pitch.csv", "poses/surge.csv"]
    assert cases[0].case.statistics_window == 3.0
    rows = run(cases, tmp_path / "o", executor=ThreadPoolExecutor(1))
    assert [r["status"] for r in rows] == ["ok", "ok"]
    assert abs(rows[0]["moment_y_min"]) > 0 and rows[1]["force_x_max"] > rows[1]["force_x_min"]
    with pytest.raises(ConfigError) as info:
        cases_from_spec(spec({}, motion=motion, duration=4.0), tmp_path)
    assert (info.value.field, info.value.value) == ("base.duration", 4.0)


def test_a_heading_turns_the_motion_with_the_pattern(tmp_path):
    """The OC4 pattern is unchanged by a turn of 120 deg, so a surge at heading 120 is the
    surge at heading 0 turned with it: each line's extremes are those of the line 120 deg
    behind it (to 1e-9 relative: the turned geometry rounds differently; measured
    <= 8e-13), with the same solver work. A heading that did not turn the motion, or
    turned it the wrong way, would load other lines."""
    cases = cases_from_spec(spec({"motion.heading": [0.0, 120.0]}), tmp_path)
    at_0, at_120 = (run_one(c.case) for c in cases)
    for line, behind in ((1, 2), (2, 3), (3, 1)):
        for name in ("fairlead_tension_max", "fairlead_tension_min", "anchor_tension_max",
                     "anchor_tension_min", "tdp_distance_max", "tdp_distance_min"):
            assert at_120[f"line[{behind}].{name}"] == pytest.approx(
                at_0[f"line[{line}].{name}"], rel=1e-9)
    assert at_0["line[1].fairlead_tension_max"] != pytest.approx(
        at_0["line[2].fairlead_tension_max"], rel=1e-3)
    assert (at_0["steps"], at_0["evaluations"]) == (at_120["steps"], at_120["evaluations"])


def test_a_case_carries_its_system_and_poses_so_workers_need_no_files(tmp_path):
    """A system TOML and a pose file next to the spec: the cases are built, then both files
    are deleted, and the cases still run (what a worker on another machine sees)."""
    text = (files("moorline") / "cases" / "systems" / "oc4-semi.toml").read_text()
    (tmp_path / "mine.toml").write_text(text.replace('name = "oc4-semi"', 'name = "mine"'))
    (tmp_path / "p.csv").write_text("time,x,y,z,roll,pitch,yaw\n0,0,0,0,0,0,0\n"
                                    "1,0.5,0,0,0,0,0\n2,1,0,0,0,0,0\n")
    cases = cases_from_spec(spec({"pattern.fairlead_radius": [40.0, 40.868]}, system="mine.toml",
                                 duration=2.0, motion={"kind": "table", "file": "p.csv"}),
                            tmp_path)
    (tmp_path / "mine.toml").unlink()
    (tmp_path / "p.csv").unlink()
    rows = run(cases, tmp_path / "o", executor=ThreadPoolExecutor(1))
    assert [r["status"] for r in rows] == ["ok", "ok"]
    assert cases[0].case.parameters()["system"] == "mine"


@pytest.mark.slow
def test_the_cli_runs_a_system_sweep_on_an_existing_scheduler(tmp_path, capsys):
    """``moorline sweep SPEC --out DIR --scheduler ADDRESS`` against a running cluster (a
    LocalCluster's scheduler standing in for ``dask scheduler`` on another machine): the
    table is complete and each row equals the case run here."""
    distributed = require("distributed")
    path = tmp_path / "spec.toml"
    path.write_text('[base]\nsystem = "oc4-semi"\nduration = 2.0\n'
                    'motion = {dof = "pitch", amplitude = 0.02, period = 6.0}\n'
                    '[vary]\n"motion.heading" = [0.0, 45.0]\n')
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster:
        assert cli.main(["sweep", str(path), "--out", str(tmp_path / "o"), "--scheduler",
                         cluster.scheduler_address]) == 0
    table = list(csv.DictReader((tmp_path / "o" / "results.csv").open()))
    cases = load_spec(path)
    assert [r["case_id"] for r in table] == [c.case_id for c in cases]
    for row, case in zip(table, cases):
        here = run_one(case.case)
        assert row["status"] == here["status"] == "ok"
        for column in ("moment_y_max", "force_x_min", "line[2].fairlead_tension_max"):
            assert float(row[column]) == here[column]     # repr in the CSV: exact
