"""Failures that masters see (issue 11): a failed initialisation, for each of its causes, is
reported by ``moorline.fmu.host.simulate`` and ``moorline fmu run`` with the FMU's reason;
plain ``simulate_fmu`` stops at the start time; libcosim's first step fails; the host
process exits 0 afterwards. A bad built-in config fails fmi2Instantiate cleanly.

Script: ``tests/fmu_init_failures.py`` (every master in one process).
"""
from __future__ import annotations

import importlib.util
import json
import shutil
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import pytest

from optional_deps import require

require("pythonfmu")
require("fmpy")

import fmu_init_failures  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
HERE = Path(__file__).resolve().parent
#: cause -> a fragment of the reason the FMU gives
EXPECTED = {
    "unknown case": "'no-such-case': a bundled case name",
    "bad scheme": "scheme = 'runge-kutta'",
    "bad dt_max": "dt_max = -1.0",
    "bad rho_inf": "rho_inf = 2.0",
    "no static solution": "did not converge",
    "fairlead out of reach": "the line reaches",
}


@pytest.fixture(scope="module")
def fmu_path(tmp_path_factory):
    spec = importlib.util.spec_from_file_location("build_fmu", ROOT / "build_fmu.py")
    build_fmu = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(build_fmu)
    return build_fmu.build("xiong2016-A", tmp_path_factory.mktemp("fmu_failures"))


@pytest.fixture(scope="module")
def kn_config(tmp_path_factory):
    """Case A with its axial stiffnesses typed in kN: no static equilibrium."""
    text = (ROOT / "moorline" / "cases" / "xiong2016-A.toml").read_text()
    for value in ("1.22e9", "3.48e8"):
        assert f"axial_stiffness = {value}" in text
        text = text.replace(f"axial_stiffness = {value}",
                            f"axial_stiffness = {float(value) / 1e3:g}")
    path = tmp_path_factory.mktemp("kn") / "kn_line.toml"
    path.write_text(text)
    return path


def test_every_cause_is_covered():
    assert set(EXPECTED) == set(fmu_init_failures.CAUSES)


@pytest.mark.slow
def test_failed_initialisation_is_seen_by_every_master_and_the_host_exits_0(fmu_path,
                                                                           kn_config):
    require("libcosimpy.CosimExecution")
    done = subprocess.run([sys.executable, str(HERE / "fmu_init_failures.py"), str(fmu_path),
                           str(kn_config)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    report = json.loads(done.stdout.strip().splitlines()[-1])
    for cause, fragment in EXPECTED.items():
        entry = report[cause]
        assert entry["reason"] is not None and fragment in entry["reason"], (cause, entry)
        assert "not initialised" in entry["reason"] and entry["time"] == 0.0
        assert entry["plain_times"] and set(entry["plain_times"]) == {0.0}, entry
        assert entry["libcosim_step"] is False, cause


@pytest.mark.slow
@pytest.mark.parametrize("cause", list(EXPECTED))
def test_fmu_run_exits_1_with_the_reason_on_one_line(fmu_path, kn_config, cause):
    values = fmu_init_failures.causes(str(kn_config))[cause]
    sets = [arg for name, value in values.items() for arg in ("--set", f"{name}={value}")]
    done = subprocess.run([sys.executable, "-m", "moorline", "fmu", "run", str(fmu_path),
                           "--stop-time", "1", *sets], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 1
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr
    assert lines[0].startswith("moorline: error: the FMU stopped the run at t = 0 s")
    assert EXPECTED[cause] in lines[0]


@pytest.mark.slow
def test_fmu_run_succeeds_and_writes_the_csv(fmu_path, tmp_path):
    csv = tmp_path / "out.csv"
    done = subprocess.run([sys.executable, "-m", "moorline", "fmu", "run", str(fmu_path),
                           "--stop-time", "0.5", "--set", "config=xiong2016-D",
                           "--csv", str(csv)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    rows = csv.read_text().splitlines()
    assert rows[0].startswith("time,") and len(rows) == 1 + 6


@pytest.mark.slow
def test_a_bad_built_in_config_fails_instantiation_cleanly(tmp_path):
    """An FMU whose bundled default config is broken: fmi2Instantiate returns NULL (fmpy
    raises), the process goes on and exits 0."""
    spec = importlib.util.spec_from_file_location("build_fmu", ROOT / "build_fmu.py")
    build_fmu = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(build_fmu)
    line_file = tmp_path / "my_line.toml"
    shutil.copy(ROOT / "moorline" / "cases" / "xiong2016-A.toml", line_file)
    good = build_fmu.build(line_file, tmp_path / "good")
    broken = tmp_path / "broken.fmu"
    with zipfile.ZipFile(good) as src, zipfile.ZipFile(broken, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "resources/configs/my_line.toml":
                data = b"[environment]\nwater_depth = -1\n"
            dst.writestr(item, data)
    script = textwrap.dedent(f"""
        from moorline.fmu.host import FmuFile, FmuInstance
        try:
            FmuInstance(FmuFile.open({str(broken)!r}))
        except Exception as exc:
            print("refused:", type(exc).__name__, exc)
        else:
            raise SystemExit("instantiated")
        from moorline.fmu.process_exit import exit_process
        exit_process(0)    # pythonfmu's exit-time bug: moorline.fmu.process_exit
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert "refused:" in done.stdout
