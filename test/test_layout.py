"""The package layout of docs/ARCHITECTURE.md, read from the sources' import statements (ast).

Every ``import`` and ``from … import`` of solver_core and flutter_ros counts, at module level
or inside a function: an import deferred into a function still ties the two modules
together (flutter_point and kmethod imported each other that way). A package's
``__init__`` importing its own submodules is the ordinary Python pattern and no edge back
is assumed from a submodule to its package.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ("solver_core", "flutter_ros")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(REPO).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for package in PACKAGES for p in (REPO / package).rglob("*.py")
            if "__pycache__" not in p.parts}


def _imports(path: Path, name: str, known: set[str]) -> set[str]:
    """The in-tree modules ``path`` (module ``name``) imports; ``from X import Y`` counts as
    X.Y when that is a module, else as X."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[:len(package.split(".")) - (node.level - 1)]
                base = ".".join(anchor + ([base] if base else []))
            targets = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in known else base
                       for alias in node.names]
        else:
            continue
        for target in targets:
            # ``import a.b.c`` reaches a.b.c; an unknown tail is a name in a module
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
    return found


@pytest.fixture(scope="module")
def graph() -> dict[str, set[str]]:
    modules = _modules()
    known = set(modules)
    return {name: _imports(path, name, known) for name, path in modules.items()}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on_stack, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_import_graph_is_read():
    """The reader finds the imports it must (else the tests below would pass on nothing):
    flutter_point's top-level import of kmethod, a function-level import in the CLI, and a
    relative import's target."""
    modules = _modules()
    known = set(modules)
    assert "solver_core.flutter.kmethod" in _imports(
        modules["solver_core.flutter.flutter_point"], "solver_core.flutter.flutter_point", known)
    assert "solver_core.coupling.table_builder" in _imports(
        modules["solver_core.cli.commands.flutter"], "solver_core.cli.commands.flutter", known)
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_no_import_cycle(graph):
    """No two modules of solver_core or flutter_ros import each other, directly or around a
    loop (packages' __init__ files re-exporting their own submodules aside)."""
    def inits_of(name):
        parts = name.split(".")
        return {".".join(parts[:i]) for i in range(1, len(parts))}

    # an __init__ importing its own submodules is no cycle, so drop those edges
    pruned = {v: {w for w in ws if v not in inits_of(w)} for v, ws in graph.items()}
    assert _cycles(pruned) == []


#: The chain of docs/ARCHITECTURE.md, in the order data flows.
CHAIN = ("solver_core.wing", "solver_core.structure", "solver_core.aero", "solver_core.coupling",
         "solver_core.tables", "solver_core.flutter", "flutter_ros")
#: Imports against the chain the architecture allows: the table builder fills a QTable.
AGAINST_THE_CHAIN = {("solver_core.coupling.table_builder", "solver_core.tables"),
                     ("solver_core.coupling.table_builder", "solver_core.tables.qtable_schema")}


def _stage(name: str):
    return next((i for i, s in enumerate(CHAIN) if name == s or name.startswith(s + ".")), None)


def test_imports_follow_the_chain(graph):
    """wing → structure → aero → coupling → tables → flutter → nodes: no module imports one
    further down the chain (the table builder's QTable aside)."""
    against = sorted((v, w) for v, ws in graph.items() for w in ws
                     if _stage(v) is not None and _stage(w) is not None and _stage(w) > _stage(v))
    assert [e for e in against if e not in AGAINST_THE_CHAIN] == []


def _is_reference(name: str) -> bool:
    return any("reference" in part for part in name.split("."))


def test_no_production_module_imports_a_reference_module(graph):
    """The adaptive reference integrators (solver_core/aero/bem/reference/) are for the tests
    and the validation studies: only solver_core.validation and the reference package itself
    may import a module named "reference"."""
    allowed = ("solver_core.validation",)
    offenders = {v: sorted(w for w in ws if _is_reference(w)) for v, ws in graph.items()
                 if not _is_reference(v) and not v.startswith(allowed)}
    assert {v: ws for v, ws in offenders.items() if ws} == {}
    # the study of Tables 1-3 is what the allowance is for
    assert any(_is_reference(w) for w in graph["solver_core.validation.error_study"])


@pytest.mark.parametrize("room", ["direct", "mean_plane", "reference"])
def test_bem_rooms_stand_on_common_only(graph, room):
    """direct (the product), mean_plane (the check) and reference (the integrators) import
    solver_core.aero.bem.common and never one another."""
    prefix = f"solver_core.aero.bem.{room}"
    others = [f"solver_core.aero.bem.{r}" for r in ("direct", "mean_plane", "reference")
              if r != room]
    mine = [v for v in graph if v == prefix or v.startswith(prefix + ".")]
    assert mine
    crossing = {v: sorted(w for w in graph[v] if any(w == o or w.startswith(o + ".")
                                                      for o in others)) for v in mine}
    assert {v: ws for v, ws in crossing.items() if ws} == {}
    common = "solver_core.aero.bem.common"
    assert any(w.startswith(common) for v in mine for w in graph[v])


def test_common_imports_no_formulation(graph):
    """common is what the formulations share: it imports none of them."""
    common = [v for v in graph if v.startswith("solver_core.aero.bem.common")]
    rooms = ("solver_core.aero.bem.direct", "solver_core.aero.bem.mean_plane",
             "solver_core.aero.bem.reference")
    assert common
    assert {v: sorted(w for w in graph[v] if w.startswith(rooms)) for v in common
            if any(w.startswith(rooms) for w in graph[v])} == {}
