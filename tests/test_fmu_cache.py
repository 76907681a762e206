"""The kernel cache an FMU ships (issue 10, item 3) where its locations are read-only or
unwritable: the FMU runs, the kernels load from the shipped cache wherever numba can keep
it, compile (at initialisation, never in a doStep) only where no location is writable, and
a fallback says so in one log message, never an exception.

Each case runs a fresh process (``CHILD``) on a freshly extracted FMU, with numba's cache
debugging on (``NUMBA_DEBUG_CACHE``: numba prints "data loaded from" for a kernel it loads and
"data saved to" for one it compiled and stored). A read-only folder is made read-only with
``chmod``; as root (who writes anyway) the child runs as ``nobody`` (``setpriv``).
"""
from __future__ import annotations

import importlib.util
import json
import os
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest

from optional_deps import require

require("pythonfmu")
require("fmpy")

from moorline.fmu.host import path_reference  # noqa: E402
from moorline.fmu.line import LINE_CHANNELS  # noqa: E402

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[1]
CASE = "xiong2016-A"
TENSION = LINE_CHANNELS.output_names.index("fairlead_tension")
NOBODY = 65534
#: glibc's message of the known abort at a child's exit (see run_child).
EXIT_ABORT = "corrupted double-linked list"

CHILD = r"""
import json, sys, time
import numpy as np
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.fmi2 import fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
from fmpy import calloc, free

folder, positions, names = sys.argv[1], json.loads(sys.argv[2]), json.loads(sys.argv[3])
md = read_model_description(folder + "/modelDescription.xml")
vr = {v.name: v.valueReference for v in md.modelVariables}
messages = []
callbacks = fmi2CallbackFunctions()
callbacks.logger = fmi2CallbackLoggerTYPE(
    lambda env, name, status, category, text: messages.append(text.decode()))
callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
slave = FMU2Slave(guid=md.guid, unzipDirectory=folder, instanceName="cache",
                  modelIdentifier=md.coSimulation.modelIdentifier)
t0 = time.perf_counter()
slave.instantiate(callbacks=callbacks, loggingOn=True)
slave.setupExperiment(startTime=0.0)
slave.enterInitializationMode()
slave.exitInitializationMode()
t1 = time.perf_counter()
inputs = [vr[n] for n in names["inputs"]]
tension, steps = [], []
for k, p in enumerate(positions[:-1]):
    slave.setReal(inputs, p)
    t = time.perf_counter()
    slave.doStep(0.1 * k, 0.1)
    steps.append(time.perf_counter() - t)
    tension.append(slave.getReal([vr[names["output"]]])[0])
slave.terminate()
slave.freeInstance()
print(json.dumps({"setup": t1 - t0, "first_step": steps[0], "tension": tension,
                  "messages": messages}))
# not a plain exit: pythonfmu's exit-time bug (moorline.fmu.process_exit, README Known issue);
# written out here, not imported: this child must not import the installed moorline
import atexit, os
atexit._run_exitfuncs()
sys.stdout.flush()
os._exit(0)
"""


@pytest.fixture(scope="module")
def fmu_path(tmp_path_factory) -> Path:
    spec = importlib.util.spec_from_file_location("build_fmu", ROOT / "build_fmu.py")
    build_fmu = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(build_fmu)
    return build_fmu.build(CASE, tmp_path_factory.mktemp("fmu_cache"))


@pytest.fixture()
def place():
    """Folders the child (possibly ``nobody``) can reach: under /tmp, not under pytest's
    own 0700 temporary folders; removed afterwards."""
    made = []

    def make(name: str) -> Path:
        folder = Path(tempfile.mkdtemp(prefix=f"moorline_{name}_"))
        folder.chmod(0o755)
        made.append(folder)
        return folder

    yield make
    for folder in made:
        for path in [folder, *folder.rglob("*")]:
            if not path.is_symlink():
                path.chmod(path.stat().st_mode | stat.S_IWUSR)
        shutil.rmtree(folder, ignore_errors=True)


def positions() -> np.ndarray:
    from moorline.io.config import load_config
    from moorline.motions import Surge
    path = Surge(6.0, 10.0).path(load_config(CASE).fairlead)
    return np.array([path(0.1 * k)[0] for k in range(21)])


def extract(fmu: Path, folder: Path, read_only: bool) -> Path:
    """Unzip ``fmu`` into ``folder``; without write permission for anyone if asked."""
    import zipfile
    with zipfile.ZipFile(fmu) as zf:
        zf.extractall(folder)
    if read_only:
        for path in sorted([folder, *folder.rglob("*")], reverse=True):
            path.chmod(path.stat().st_mode & ~(stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH))
    else:
        give(folder)
    return folder


def give(folder: Path) -> Path:
    """Make ``folder`` (and what it holds) the child's: ``nobody``'s when the tests run as
    root, else already the user's."""
    if os.geteuid() == 0:
        for path in [folder, *folder.rglob("*")]:
            os.chown(path, NOBODY, NOBODY)
    return folder


LINE = {"inputs": ["fairlead_x", "fairlead_y", "fairlead_z"], "output": "fairlead_tension"}


def run_child(folder: Path, home: Path | None, inputs=None, names=LINE,
              **env) -> tuple[dict, str]:
    """The child's report and its output (numba's cache log included); ``inputs`` the
    position inputs at the communication points (default the line's surge)."""
    environment = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    environment.update(NUMBA_DEBUG_CACHE="1", HOME=str(home or "/nonexistent"),
                       XDG_CACHE_HOME=str(home / ".cache") if home else "/nonexistent", **env)
    inputs = positions() if inputs is None else inputs
    command = [sys.executable, "-c", CHILD, str(folder), json.dumps(inputs.tolist()),
               json.dumps(names)]
    if os.geteuid() == 0:
        command = ["setpriv", f"--reuid={NOBODY}", f"--regid={NOBODY}", "--clear-groups",
                   *command]
    if home is not None:
        give(home)
    done = subprocess.run(command, capture_output=True, text=True, timeout=900,
                          env=environment, cwd=folder)
    if done.returncode == -signal.SIGABRT and done.stderr.strip() == EXIT_ABORT \
            and done.stdout.rstrip().endswith("}"):
        # Tolerated, and said as a warning in the test report, because this test is about
        # the kernel cache and the abort is pythonfmu 0.7.0's, not moorline's (README, Known
        # issue): at exit its wrapper library's destructor function resets a static
        # std::shared_ptr<PyState> that exit() has already destroyed, releasing a freed
        # block twice; whether glibc notices depends on the heap at exit (4 of 10 runs of
        # this test). Any other failure, or this one before the report is complete, still
        # fails the test.
        warnings.warn(f"the FMU child aborted at exit after its report: {EXIT_ABORT}")
    else:
        assert done.returncode == 0, done.stderr[-3000:]
    assert "Traceback" not in done.stderr, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1]), done.stdout + done.stderr


def kernel_messages(report: dict, log: str) -> list[str]:
    """The messages about the kernels, whether they reached the FMU's logger or the
    process's output (numba's own cache log left out)."""
    lines = report["messages"] + [line for line in log.splitlines()
                                  if not line.startswith(("[cache]", "{"))]
    return [line for line in lines if "kernel" in line]


def assert_runs_right(report: dict) -> None:
    reference = path_reference(CASE, 0.1 * np.arange(21), positions())[1:, TENSION]
    np.testing.assert_allclose(report["tension"], reference, rtol=1e-12)
    assert report["first_step"] < 1.0


def loaded_not_compiled(log: str) -> bool:
    return "data loaded from" in log and "data saved to" not in log


@pytest.fixture(autouse=True)
def _needs_a_way_to_drop_privileges():
    if os.geteuid() == 0 and shutil.which("setpriv") is None:
        pytest.skip("running as root without setpriv: a read-only folder would be written")


def test_a_writable_fmu_folder_loads_the_shipped_kernels_beside_them(fmu_path, place):
    """The usual case (fmpy extracts into a fresh temporary folder): the kernels load from
    the shipped cache, put into ``__pycache__`` beside them, without a word."""
    folder = extract(fmu_path, place("fmu"), read_only=False)
    report, log = run_child(folder, place("home"))
    assert_runs_right(report)
    assert loaded_not_compiled(log), log[-2000:]
    assert any((folder / "resources" / "moorline" / "kernels" / "__pycache__").glob("*.nbc"))
    assert kernel_messages(report, log) == []


def test_a_fresh_system_fmu_loads_its_kernels_too(tmp_path, place):
    """MooringSystem.fmu ships the kernels of the vessel's kinematics with the lines'."""
    spec = importlib.util.spec_from_file_location("build_fmu", ROOT / "build_fmu.py")
    build_fmu = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(build_fmu)
    fmu = build_fmu.build_system("oc4-semi", tmp_path)
    folder = extract(fmu, place("system"), read_only=False)
    poses = np.zeros((21, 6))
    poses[:, 0] = np.linspace(0.0, 2.0, 21)
    report, log = run_child(folder, place("home"), poses,
                            {"inputs": ["x", "y", "z", "roll", "pitch", "yaw"],
                             "output": "force_x"})
    assert np.all(np.isfinite(report["tension"])) and report["first_step"] < 1.0
    assert loaded_not_compiled(log), log[-2000:]
    assert "kinematics.body_point_motion" in log and kernel_messages(report, log) == []


def test_a_read_only_fmu_folder_loads_the_shipped_kernels_from_numbas_user_cache(
        fmu_path, place):
    """fmpy extracts into a folder the master may make read-only (or a shared install);
    numba then keeps the kernels' cache in its user-wide folder: the shipped cache is put
    there and loaded, nothing compiles; one message says where."""
    folder = extract(fmu_path, place("ro"), read_only=True)
    home = place("home")
    report, log = run_child(folder, home)
    assert_runs_right(report)
    assert loaded_not_compiled(log), log[-2000:]
    assert any((home / ".cache").rglob("*.nbc")), "numba's user-wide cache holds the kernels"
    messages = kernel_messages(report, log)
    assert len(messages) == 1 and "folder" in messages[0] and ".cache" in messages[0], messages


def test_numba_cache_dir_is_where_the_shipped_kernels_go(fmu_path, place):
    """A user's NUMBA_CACHE_DIR takes precedence in numba: the shipped cache goes there
    (it used to be unpacked beside the kernels only, and every fresh FMU compiled)."""
    folder = extract(fmu_path, place("fmu"), read_only=False)
    cache = give(place("numba_cache"))
    report, log = run_child(folder, place("home"), NUMBA_CACHE_DIR=str(cache))
    assert_runs_right(report)
    assert loaded_not_compiled(log), log[-2000:]
    assert any(cache.rglob("*.nbc"))
    assert kernel_messages(report, log) == []


def test_an_unwritable_numba_cache_dir_falls_back_with_one_message(fmu_path, place):
    """NUMBA_CACHE_DIR under a regular file (unwritable for anyone, root included): numba
    falls back to the folder beside the kernels, where the shipped cache is; one message
    says the setting was not used."""
    folder = extract(fmu_path, place("fmu"), read_only=False)
    blocker = place("blocker") / "a_file"
    blocker.write_text("not a folder")
    blocker.chmod(0o644)
    report, log = run_child(folder, place("home"), NUMBA_CACHE_DIR=str(blocker / "cache"))
    assert_runs_right(report)
    assert loaded_not_compiled(log), log[-2000:]
    messages = kernel_messages(report, log)
    assert len(messages) == 1 and "NUMBA_CACHE_DIR" in messages[0], messages
    assert messages == report["messages"]           # to the master's logger, not stderr


def test_no_writable_cache_anywhere_compiles_at_initialisation_with_one_message(
        fmu_path, place):
    """Read-only FMU folder, unwritable NUMBA_CACHE_DIR and no home: the kernels compile
    without a cache, in initialisation mode (the first doStep stays fast), the run is
    right, one message says so and nothing raises."""
    folder = extract(fmu_path, place("ro"), read_only=True)
    blocker = place("blocker") / "a_file"
    blocker.write_text("not a folder")
    blocker.chmod(0o644)
    report, log = run_child(folder, None, NUMBA_CACHE_DIR=str(blocker / "cache"))
    assert_runs_right(report)
    messages = kernel_messages(report, log)
    assert len(messages) == 1 and "without a disk cache" in messages[0], messages
    assert messages == report["messages"]
