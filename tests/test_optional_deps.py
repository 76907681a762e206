"""The optional test dependencies skip on a developer's machine and fail the run under CI."""
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from optional_deps import require


def test_missing_dependency_skips_outside_ci(monkeypatch):
    monkeypatch.delenv("CI", raising=False)
    with pytest.raises(pytest.skip.Exception, match="no_such_module_for_moorline"):
        require("no_such_module_for_moorline")


@pytest.mark.parametrize("value", ["true", "1", "TRUE"])
def test_missing_dependency_fails_under_ci(monkeypatch, value):
    monkeypatch.setenv("CI", value)
    with pytest.raises(pytest.fail.Exception, match="CI=true"):
        require("no_such_module_for_moorline")


def test_installed_dependency_is_returned(monkeypatch):
    monkeypatch.setenv("CI", "true")
    assert require("json").dumps([1]) == "[1]"


@pytest.mark.slow      # two fresh pytest processes
def test_a_module_level_require_fails_a_ci_run(tmp_path):
    """A test module that needs a missing dependency makes ``pytest`` exit non-zero under CI
    (a collection error) and zero outside it (skipped, the other tests run)."""
    test_file = tmp_path / "test_needs_it.py"
    test_file.write_text(textwrap.dedent("""
        from optional_deps import require
        require("no_such_module_for_moorline")

        def test_it():
            pass
    """))
    (tmp_path / "test_other.py").write_text("def test_other():\n    pass\n")
    runs = {}
    for ci in ("", "true"):
        env = dict(os.environ, CI=ci, PYTHONPATH=str(Path(__file__).parent))
        runs[ci] = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                                   str(tmp_path)], cwd=tmp_path, env=env, capture_output=True,
                                  text=True, timeout=60)
    assert runs[""].returncode == 0, runs[""].stdout
    assert "1 passed, 1 skipped" in runs[""].stdout
    assert runs["true"].returncode != 0
    assert "no_such_module_for_moorline" in runs["true"].stdout

