"""Shared fixtures (the paper's bundled cases) and the suite's categories.

Every test carries one category marker (pyproject.toml registers them):

- ``unit``: one function or class against its own contract, finite differences or a
  hand-computed value;
- ``validation``: the model against an independent reference (the paper, an analytic
  solution, a peer tool run in the test);
- ``integration``: the CLI, the FMU and its masters, files and processes end to end.

A module's category comes from :data:`CATEGORIES` (by module name, then by prefix); a test
or module marked with a category itself keeps it. ``slow`` marks the tests that take over
about 0.75 s on the development machine (every one over 2 s among them), so that
``pytest -m "not slow"`` is the fast inner loop (with the tests that load an FMU,
:data:`SLOW_FIXTURES`); the terminal summary names unmarked tests that took over
:data:`SLOW_SECONDS`.
"""
import pytest

from moorline.io.config import load_config

CATEGORY_MARKERS = ("unit", "validation", "integration")
#: Category of each test module (file name without .py).
CATEGORIES = {
    "test_config": "unit",
    "test_dynamics": "unit",
    "test_jacobians": "unit",
    "test_moordyn_io": "unit",
    "test_optional_deps": "unit",
    "test_regression_snapshots": "unit",
    "test_values": "unit",
    "test_statics_validation": "validation",
    "test_section52": "validation",
    "test_moordyn": "validation",
    "test_references": "validation",
    "test_cli": "integration",
    "test_cli_simulate": "integration",
    "test_fmu": "integration",
}
#: Category of modules not listed above, by the start of their name; "unit" otherwise.
PREFIXES = (("test_fmu", "integration"), ("test_cli", "integration"),
            ("test_system", "integration"), ("test_regression", "unit"))
#: Tests using these fixtures are slow: every session's first FMU instance compiles the numba
#: kernels of the moorline copy bundled in the FMU (8-12 s here), whichever test loads it.
SLOW_FIXTURES = {"fmu", "fmu_path"}
#: A test not marked slow that runs longer than this [s] is named in the summary.
SLOW_SECONDS = 2.0


@pytest.fixture(scope="session")
def case():
    """``case("A")`` -> the bundled LineModel xiong2016-A (fresh each call)."""
    return lambda letter: load_config(f"xiong2016-{letter}")


def category_of(module: str) -> str:
    if module in CATEGORIES:
        return CATEGORIES[module]
    return next((cat for prefix, cat in PREFIXES if module.startswith(prefix)), "unit")


def pytest_sessionstart(session):
    """Compile (or load) the numba kernels once, before any test: the tests that start a
    process (CLI, FMU) then load them from the disk cache instead of each compiling them
    under its own timeout (a cold compile takes a minute on a loaded 2-core machine)."""
    from moorline.kernels import numba_available
    if numba_available():
        from moorline.kernels.cache import warm
        warm()


def pytest_collection_modifyitems(config, items):
    for item in items:
        if not any(item.get_closest_marker(name) for name in CATEGORY_MARKERS):
            item.add_marker(getattr(pytest.mark, category_of(item.path.stem)))
        if SLOW_FIXTURES & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.slow)


_unmarked_slow: list[tuple[str, float]] = []


def pytest_runtest_logreport(report):
    if (report.when == "call" and report.duration > SLOW_SECONDS
            and "slow" not in report.keywords):
        _unmarked_slow.append((report.nodeid, report.duration))


def pytest_terminal_summary(terminalreporter):
    if _unmarked_slow:
        terminalreporter.section("tests over 2 s not marked slow (add @pytest.mark.slow)")
        for nodeid, seconds in _unmarked_slow:
            terminalreporter.write_line(f"{seconds:6.2f} s  {nodeid}")
