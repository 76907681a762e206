"""The package's import graph has no circle (issue 9, item 5): no module of moorline/ imports
another that imports it back, directly or through others. Imports inside functions count
too (a lazy import hides a circle from Python, not from a reader). An ``import`` of a
submodule is an edge to that submodule; ``from package import name`` where name is not a
submodule is an edge to the package's ``__init__``; the implicit import of a submodule's
parent packages is not an edge (it exists for every module and is no design choice).
"""
from __future__ import annotations

import ast
from pathlib import Path

import moorline

PACKAGE = Path(moorline.__file__).parent


def modules() -> dict[str, tuple[Path, bool]]:
    """``{dotted name: (file, is a package __init__)}`` of every module of moorline/."""
    found = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        found[".".join(parts[:-1] if is_package else parts)] = (path, is_package)
    return found


def import_graph() -> dict[str, set[str]]:
    """``{module: modules of moorline it imports}``."""
    mods = modules()
    graph = {}
    for name, (path, is_package) in mods.items():
        here = name.split(".") if is_package else name.split(".")[:-1]
        edges = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                edges |= {a.name for a in node.names}
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = here[:len(here) - node.level + 1]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                for alias in node.names:
                    sub = f"{target}.{alias.name}"
                    edges.add(sub if sub in mods else target)
        graph[name] = {e for e in edges if e in mods and e != name}
    return graph


def cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One circle of the graph as a list of modules (first = last), None if there is none."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return None


def test_no_import_circle_in_moorline():
    graph = import_graph()
    assert "moorline.io.config" in graph and "moorline.runs" in graph   # the walk saw them
    assert cycle(graph) is None, " -> ".join(cycle(graph))


def test_the_finder_finds_circles():
    assert cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}) == ["a", "b", "c", "a"]
    assert cycle({"a": {"b"}, "b": set()}) is None


def test_io_is_a_leaf_and_the_crosscheck_left_the_package():
    """The readers and writers use the model and the mesh only (no solver), and nothing of
    the package runs MoorDyn."""
    graph = import_graph()
    solvers = {"moorline.statics", "moorline.dynamics", "moorline.runs", "moorline.cli"}
    for name in ("moorline.io", "moorline.io.config", "moorline.io.moordyn"):
        assert not graph[name] & solvers, (name, graph[name] & solvers)
    assert not (PACKAGE / "crosscheck.py").exists()
