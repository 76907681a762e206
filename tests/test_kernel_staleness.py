"""The kernels' disk cache is cleared when any source they are compiled from changes
(:mod:`moorline.kernels.jit`): numba checks a cached kernel against its own file only, so
after an edit of a callee's file (``loads.py`` under ``step.py``) or of a module whose
constants are compiled in (``forces/tension.py``) its callers would load stale code."""
import shutil
from pathlib import Path

import pytest

import moorline
from moorline.kernels import jit

PACKAGE = Path(moorline.__file__).resolve().parent


@pytest.fixture
def package_copy(tmp_path):
    copy = tmp_path / "moorline"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__", "*.nb?"))
    return copy


@pytest.mark.parametrize("edited, changes", [
    ("kernels/loads.py", True),            # a callee of step.py's kernels
    ("forces/tension.py", True),           # its DAMPING_ONSET is compiled into loads.py
    ("newton.py", True),                   # MIN_DAMPING, in step.py and statics.py
    ("cli.py", False),                     # nothing compiled comes from it
    ("system/simulator.py", False),
])
def test_the_digest_follows_the_sources_compiled_in(package_copy, edited, changes):
    before = jit.sources_digest(package_copy / "kernels")
    assert before == jit.sources_digest(PACKAGE / "kernels")
    with open(package_copy / edited, "a", encoding="utf-8") as fh:
        fh.write("\n# edited\n")
    assert (jit.sources_digest(package_copy / "kernels") != before) is changes


@pytest.mark.parametrize("decorator", ["kernel", "unmanaged", "inlined"])
def test_a_module_compiled_by_any_decorator_brings_its_imports_in(package_copy, decorator):
    """A kernel module whose functions are all ``@unmanaged`` (or ``@inlined``, or
    ``@kernel``) compiles the constants it imports from the package in as well."""
    (package_copy / "kernels" / "extra.py").write_text(
        f"from ..cli import main\nfrom .jit import {decorator}\n\n\n@{decorator}\n"
        "def f(x):\n    return x\n", encoding="utf-8")
    before = jit.sources_digest(package_copy / "kernels")
    with open(package_copy / "cli.py", "a", encoding="utf-8") as fh:
        fh.write("\n# edited\n")
    assert jit.sources_digest(package_copy / "kernels") != before


def test_a_folder_of_other_sources_is_cleared_once(tmp_path):
    folder = tmp_path / "__pycache__"
    folder.mkdir()
    for name in ("step.advance_steps-170.py311.nbi", "step.advance_steps-170.py311.1.nbc",
                 "step.cpython-311.pyc"):
        (folder / name).write_text("x")
    assert jit.fresh_cache(folder, "one") is True
    assert sorted(p.name for p in folder.iterdir()) == [jit.DIGEST_FILE,
                                                       "step.cpython-311.pyc"]
    (folder / "loads.f-1.py311.nbi").write_text("x")        # compiled from these sources
    assert jit.fresh_cache(folder, "one") is False
    assert (folder / "loads.f-1.py311.nbi").exists()
    assert jit.fresh_cache(folder, "two") is True             # the sources changed
    assert not (folder / "loads.f-1.py311.nbi").exists()
    assert (folder / jit.DIGEST_FILE).read_text().strip() == "two"


def test_the_package_cache_names_its_sources():
    """After import (conftest warms the kernels), the kernels' cache folder holds the
    digest of today's sources."""
    from moorline.kernels import step
    folder = Path(step.advance_steps._cache._cache_path)
    assert (folder / jit.DIGEST_FILE).read_text().strip() == jit.sources_digest()
