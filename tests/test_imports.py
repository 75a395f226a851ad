"""The import graph of ``lfckit``: no cycle, and the stages import only upstream.

The graph is built from the source with :mod:`ast` (nothing is imported): one node per module
of ``src/lfckit``, one edge per ``import`` / ``from … import`` of an lfckit module, at module
level *and* inside functions (a function-level import that only dodges a cycle is still a
cycle). Imports under ``if TYPE_CHECKING:`` are left out: they never run. ``from pkg import
name`` is an edge to ``pkg.name`` when that is a module, else to ``pkg`` (its
``__init__``). Parent packages are not edges (every module would then depend on
``lfckit/__init__``).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
ROOT = "lfckit"


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in sorted((SRC / ROOT).rglob("*.py"))}


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(tree: ast.AST) -> list[ast.Import | ast.ImportFrom]:
    """Every import node, except those under ``if TYPE_CHECKING:``."""
    out: list[ast.Import | ast.ImportFrom] = []

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import | ast.ImportFrom):
            out.append(node)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return out


def import_graph() -> dict[str, set[str]]:
    """``{module: {lfckit modules it imports}}`` for every module of ``src/lfckit``."""
    mods = _modules()
    graph: dict[str, set[str]] = {m: set() for m in mods}
    for mod, path in mods.items():
        is_pkg = path.name == "__init__.py"
        for node in _imports(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                if node.level:
                    base = mod.split(".") if is_pkg else mod.split(".")[:-1]
                    base = base[: len(base) - (node.level - 1)]
                    pkg = ".".join([*base, node.module] if node.module else base)
                else:
                    pkg = node.module or ""
                targets = [
                    f"{pkg}.{a.name}" if f"{pkg}.{a.name}" in mods else pkg for a in node.names
                ]
            for t in targets:
                while t and t not in mods:  # ``import lfckit.x.y`` of a non-module tail
                    t = t.rpartition(".")[0]
                if t and (t == ROOT or t.startswith(ROOT + ".")) and t != mod:
                    graph[mod].add(t)
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def strong(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            strong(v)
    return out


def _path(graph: dict[str, set[str]], comp: list[str]) -> list[str]:
    """One cycle through the first module of a strongly connected component."""
    start, members = comp[0], set(comp)
    prev: dict[str, str] = {}
    todo, seen = [start], {start}
    while todo:
        v = todo.pop(0)
        for w in sorted(graph[v] & members):
            if w == start:
                path = [v]
                while path[-1] != start:
                    path.append(prev[path[-1]])
                return [start, *reversed(path[:-1]), start]
            if w not in seen:
                seen.add(w)
                prev[w] = v
                todo.append(w)
    return comp


def _closure(graph: dict[str, set[str]], roots: list[str]) -> set[str]:
    seen: set[str] = set()
    todo = list(roots)
    while todo:
        v = todo.pop()
        for w in graph[v]:
            if w not in seen:
                seen.add(w)
                todo.append(w)
    return seen


GRAPH = import_graph()


def test_the_graph_sees_the_package():
    assert len(GRAPH) > 50
    # a module-level and a function-level edge, both known to exist
    assert "lfckit.errors" in GRAPH["lfckit.cdm.design"]
    assert "lfckit.experiments.report" in GRAPH["lfckit.experiments.reproduce"]


def test_cycle_detection_finds_a_cycle():
    g = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert cycles(g) == [["a", "b", "c"]]
    assert _path(g, ["a", "b", "c"]) == ["a", "b", "c", "a"]


def test_no_import_cycle():
    found = [f"{' -> '.join(_path(GRAPH, c))}  (component: {', '.join(c)})" for c in cycles(GRAPH)]
    assert not found, "import cycles:\n" + "\n".join(found)


def _of(prefix: str) -> list[str]:
    return [m for m in GRAPH if m == prefix or m.startswith(prefix + ".")]


def test_optim_imports_only_errors_and_itself():
    optim = _of("lfckit.optim")
    assert optim
    bad = sorted(
        (m, t)
        for m in optim
        for t in GRAPH[m]
        if t != "lfckit.errors" and not (t == "lfckit.optim" or t.startswith("lfckit.optim."))
    )
    assert not bad, f"lfckit.optim imports outside lfckit.optim / lfckit.errors: {bad}"
    reach = _closure(GRAPH, optim)
    for stage in ("sim", "system", "config", "control", "tuning", "studies", "experiments"):
        hit = sorted(m for m in reach if m.startswith(f"lfckit.{stage}"))
        assert not hit, f"lfckit.optim reaches lfckit.{stage}: {hit}"


@pytest.mark.parametrize("upstream", ["lfckit.cdm", "lfckit._paper_data"])
def test_upstream_does_not_reach_the_experiments(upstream):
    reach = _closure(GRAPH, _of(upstream))
    hit = sorted(m for m in reach if m.startswith("lfckit.experiments"))
    assert not hit, f"{upstream} reaches {hit}"
