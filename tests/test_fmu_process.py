"""Process-safe bundling (issue 11): every FMU instance runs the moorline copy in its own
resources folder, whatever the process imported before it.

Masters and motion: ``tests/fmu_masters.py`` (fmpy's ``simulate_fmu`` and libcosim along the
paper's 6 m / 10 s surge, 2 s at 0.1 s steps, standard input timing).
"""
from __future__ import annotations

import importlib.util
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from optional_deps import require

require("pythonfmu")
require("fmpy")

import fmu_masters  # noqa: E402
from moorline.fmu.host import FmuFile, FmuInstance, path_reference  # noqa: E402
from moorline.fmu.line import LINE_CHANNELS  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CASE = "xiong2016-D"
TENSION = LINE_CHANNELS.output_names.index("fairlead_tension")

_spec = importlib.util.spec_from_file_location("build_fmu", ROOT / "build_fmu.py")
build_fmu = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(build_fmu)


@pytest.fixture(scope="module")
def fmu_path(tmp_path_factory):
    return build_fmu.build("xiong2016-A", tmp_path_factory.mktemp("fmu_process"))


def masters_in_a_fresh_process(fmu, case, *masters) -> list[list[float]]:
    done = subprocess.run([sys.executable, str(Path(__file__).parent / "fmu_masters.py"),
                           str(fmu), case, *masters], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def on_time_reference(case) -> np.ndarray:
    return path_reference(case, fmu_masters.times(), fmu_masters.positions(case))[1:, TENSION]


@pytest.mark.slow
def test_two_simulate_fmu_calls_in_one_process_are_bit_identical(fmu_path):
    """fmpy extracts the FMU into a new folder per call and deletes it afterwards; the
    second call used to return NaN (its instance looked for its cases in the first, deleted
    folder)."""
    first = fmu_masters.run_fmpy(fmu_path, CASE)
    second = fmu_masters.run_fmpy(fmu_path, CASE)
    assert first == second
    np.testing.assert_allclose(first, on_time_reference(CASE), rtol=1e-9)


@pytest.mark.slow
def test_fmpy_then_libcosim_in_one_process_agree_with_separate_processes(fmu_path):
    require("libcosimpy.CosimExecution")
    together = masters_in_a_fresh_process(fmu_path, CASE, "fmpy", "libcosim", "fmpy")
    fmpy_alone, = masters_in_a_fresh_process(fmu_path, CASE, "fmpy")
    libcosim_alone, = masters_in_a_fresh_process(fmu_path, CASE, "libcosim")
    assert together[0] == fmpy_alone and together[2] == fmpy_alone
    assert together[1] == libcosim_alone
    # and the two masters agree with each other (libcosim counts time in ns: not bit-equal)
    np.testing.assert_allclose(libcosim_alone, fmpy_alone, rtol=1e-9)


@pytest.mark.slow
def test_fmus_of_other_configs_and_of_a_modified_copy_each_run_their_own(fmu_path, tmp_path):
    """In this process, which imported the checkout's moorline: the default FMU, one built
    with another config file as its default and one built from a modified copy of moorline
    (its fairlead tension channel reads twice the tension) are stepped side by side. Each
    gives what its own code and config give."""
    other_config = tmp_path / "longer_line.toml"
    text = (ROOT / "moorline" / "cases" / f"{CASE}.toml").read_text()
    assert "position = [200.0, 0.0, 0.0]" in text
    other_config.write_text(text.replace("position = [200.0, 0.0, 0.0]",
                                         "position = [197.0, 0.0, 0.0]"))
    copy = tmp_path / "modified" / "moorline"
    shutil.copytree(ROOT / "moorline", copy, ignore=shutil.ignore_patterns("__pycache__"))
    line_module = copy / "fmu" / "line.py"
    source = line_module.read_text()
    original = 'read=attrgetter("fairlead_tension")'
    assert original in source
    line_module.write_text(source.replace(original,
                                          'read=lambda r: 2.0 * r.fairlead_tension'))
    fmus = {
        "default": FmuFile.open(fmu_path),
        "other config": FmuFile.open(build_fmu.build(other_config, tmp_path / "b")),
        "modified copy": FmuFile.open(build_fmu.build(CASE, tmp_path / "c", package=copy)),
    }
    params = {"default": {"config": CASE}, "other config": {}, "modified copy": {}}
    configs = {"default": CASE, "other config": str(other_config), "modified copy": CASE}
    times = fmu_masters.times()
    paths = {k: path_reference(c, times, _positions(c))
             for k, c in configs.items()}
    lines = {k: FmuInstance(f, k.replace(" ", "_"), **params[k]) for k, f in fmus.items()}
    rows = {k: [line.outputs()] for k, line in lines.items()}
    for k in range(1, len(times)):
        for key, line in lines.items():
            rows[key].append(line.step(times[k - 1], times[k] - times[k - 1],
                                       _positions(configs[key])[k - 1]))
    for line in lines.values():
        line.close()
    got = {k: np.array(v) for k, v in rows.items()}
    np.testing.assert_allclose(got["default"], paths["default"], rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(got["other config"], paths["other config"], rtol=1e-9,
                               atol=1e-6)
    assert not np.allclose(got["other config"], got["default"], rtol=1e-3)
    doubled = got["modified copy"].copy()
    doubled[:, TENSION] /= 2.0
    np.testing.assert_allclose(doubled, paths["modified copy"], rtol=1e-9, atol=1e-6)


def _positions(config) -> np.ndarray:
    """The surge from the rest position of ``config`` at the masters' times."""
    from moorline.io.config import load_config
    from moorline.motions import Surge

    path = Surge(6.0, 10.0).path(load_config(config).fairlead)
    return np.array([path(float(t))[0] for t in fmu_masters.times()])


# ---------------------------------------------------------------- exit and memory
def cycles_script(fmu, *args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(Path(__file__).parent / "fmu_cycles.py"),
                           str(fmu), *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          text=True, timeout=300)


@pytest.mark.slow
def test_seven_instances_six_failing_exit_cleanly_with_stdout_piped(fmu_path):
    """The host used to abort at exit (``corrupted double-linked list``, rc 134) in 11 of 11
    such runs with stdout on a pipe: 20 runs, rc 0 each."""
    codes = []
    for _ in range(20):
        done = cycles_script(fmu_path, "seven")
        codes.append(done.returncode)
        assert "done" in done.stdout, done.stderr[-2000:]
    assert codes == [0] * 20


@pytest.mark.slow
def test_memory_per_instantiate_free_cycle_is_small(fmu_path):
    """500 cycles: the resident memory grows by at most 20 KiB per cycle from cycle 100 on
    (it grew 74 KiB per cycle before each instance took its folder off sys.path; measured
    now about 13 KiB, of which a trivial pythonfmu FMU shows 7 KiB); sys.path does not grow
    with the instances."""
    done = cycles_script(fmu_path, "memory", "500")
    assert done.returncode == 0, done.stderr[-2000:]
    report = json.loads(done.stdout.strip().splitlines()[-1])
    per_cycle = (report["after_all"] - report["after_100"]) / (report["cycles"] - 100)
    assert per_cycle <= 20.0, report
    assert report["sys_path"] < 20, report


@pytest.mark.slow
def test_a_process_that_ran_an_fmu_exits_with_its_own_code_after_its_exit_work(fmu_path,
                                                                               tmp_path):
    """moorline.fmu.process_exit: with an FMU's library loaded, exit_process(code) runs the
    atexit functions and ends with ``code`` (not pythonfmu's exit-time abort, README Known
    issue); before any FMU it reports no library loaded."""
    script = f"""
import atexit, sys
from moorline.fmu.process_exit import exit_process, fmu_libraries_loaded
from moorline.fmu.host import FmuFile, FmuInstance
before = fmu_libraries_loaded()
atexit.register(print, "atexit ran")
from moorline.io.config import load_config
line = FmuInstance(FmuFile.open({str(fmu_path)!r}), config="xiong2016-A")
line.step(0.0, 0.1, list(map(float, load_config("xiong2016-A").fairlead)))
line.close()
print("loaded", before, fmu_libraries_loaded())
exit_process(3)
"""
    codes = [subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                            timeout=300, cwd=tmp_path) for _ in range(3)]
    for done in codes:
        assert done.returncode == 3, done.stderr[-2000:]
        assert "loaded False True" in done.stdout and done.stdout.rstrip().endswith(
            "atexit ran"), done.stdout
