"""The import graph of smfc_fmi: data flows one way (describe -> plan -> codegen ->
build/target -> sim -> cli), with no cycle between modules or between sub-packages, and no
import inside a function except the heavy third-party modules that are loaded on first use.

Every ``import`` / ``from ... import`` of every module is read with ast (also those inside
functions and under ``if TYPE_CHECKING``), plus the names the facade imports lazily
(``smfc_fmi._LAZY``).
"""

from __future__ import annotations

import ast
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

from conftest import ROOT

PACKAGE = "smfc_fmi"
SOURCE = ROOT / PACKAGE
#: third-party modules a function may import on first use (they are heavy or optional)
LAZY_THIRD_PARTY = frozenset({"cffi", "fmpy", "matplotlib", "unicorn", "scipy", "pymoo",
                              "distributed", "pyarrow"})
#: edges (importer, imported) allowed to break the rules (none: the IR change removed the last)
KNOWN_VIOLATIONS: frozenset[tuple[str, str]] = frozenset()


@dataclass(frozen=True)
class Edge:
    importer: str
    imported: str  # a module of smfc_fmi, or the top-level name of another module
    line: int
    in_function: bool

    @property
    def internal(self) -> bool:
        return self.imported == PACKAGE or self.imported.startswith(PACKAGE + ".")

    def __str__(self) -> str:
        where = "inside a function" if self.in_function else "at module level"
        return f"{self.importer} -> {self.imported} (line {self.line}, {where})"


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(SOURCE.rglob("*.py")):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def _is_package(module: str) -> bool:
    return MODULES[module].name == "__init__.py"


def _resolve(importer: str, node: ast.ImportFrom) -> list[str]:
    """The modules a ``from X import a, b`` names: X.a where that is a module, else X."""
    if node.level:
        base = importer.split(".")
        if not _is_package(importer):
            base.pop()
        base = base[:len(base) - (node.level - 1)]
        target = ".".join(base + ([node.module] if node.module else []))
    else:
        target = node.module or ""
    out = []
    for alias in node.names:
        sub = f"{target}.{alias.name}"
        out.append(sub if sub in MODULES else target)
    return out


class _Collector(ast.NodeVisitor):
    def __init__(self, module: str) -> None:
        self.module = module
        self.depth = 0
        self.edges: list[Edge] = []

    def _add(self, name: str, line: int) -> None:
        if not (name == PACKAGE or name.startswith(PACKAGE + ".")):
            name = name.split(".")[0]  # another distribution: its top-level name
        elif name not in MODULES:  # `import smfc_fmi.a.b` names the module smfc_fmi.a.b
            raise AssertionError(f"{self.module}: imports {name}, which is no module")
        self.edges.append(Edge(self.module, name, line, self.depth > 0))

    def visit_FunctionDef(self, node: ast.AST) -> None:
        self.depth += 1
        self.generic_visit(node)
        self.depth -= 1

    visit_AsyncFunctionDef = visit_Lambda = visit_FunctionDef

    def visit_Import(self, node: ast.Import) -> None:
        for alias in node.names:
            self._add(alias.name, node.lineno)

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        if node.module == "__future__":
            return
        for name in _resolve(self.module, node):
            self._add(name, node.lineno)


def _lazy_edges() -> list[Edge]:
    """The facade's ``_LAZY`` table: name -> (module, attribute), imported on first use."""
    tree = ast.parse(MODULES[PACKAGE].read_text())
    for node in tree.body:
        if isinstance(node, ast.AnnAssign) and getattr(node.target, "id", "") == "_LAZY":
            table = ast.literal_eval(node.value)
            return [Edge(PACKAGE, f"{PACKAGE}.{mod}", node.lineno, False)
                    for mod, _ in table.values()]
    raise AssertionError("smfc_fmi/__init__.py has no _LAZY table")


def _edges() -> list[Edge]:
    edges = _lazy_edges()
    for module, path in MODULES.items():
        c = _Collector(module)
        c.visit(ast.parse(path.read_text(), filename=str(path)))
        edges += c.edges
    return edges


EDGES = _edges()


def _graph(key) -> dict[str, set[str]]:  # noqa: ANN001
    graph: dict[str, set[str]] = defaultdict(set)
    for e in EDGES:
        if e.internal and (e.importer, e.imported) not in KNOWN_VIOLATIONS:
            a, b = key(e.importer), key(e.imported)
            if a != b:
                graph[a].add(b)
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one node (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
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

    for v in sorted(set(graph) | {w for ws in graph.values() for w in ws}):
        if v not in index:
            visit(v)
    return out


def subpackage(module: str) -> str:
    """describe, plan, codegen, build, target, sim, ... (a top-level module is its own)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else PACKAGE


def test_the_graph_is_read() -> None:
    assert {"smfc_fmi.cli", "smfc_fmi.sim.run", "smfc_fmi.target.emulate"} <= set(MODULES)
    internal = [e for e in EDGES if e.internal]
    assert len(internal) > 100
    assert any(e.importer == "smfc_fmi.sim.target" and e.imported == "smfc_fmi.target.build"
               and not e.in_function for e in EDGES)
    assert any(e.importer == PACKAGE and e.imported == "smfc_fmi.sim.run" for e in EDGES)


def test_no_cycles_between_modules() -> None:
    assert _cycles(_graph(lambda m: m)) == []


def test_no_cycles_between_subpackages() -> None:
    assert _cycles(_graph(subpackage)) == []


def test_no_imports_inside_functions() -> None:
    """A function may import only the heavy or optional LAZY_THIRD_PARTY modules (on first use)."""
    bad = [str(e) for e in EDGES if e.in_function and (e.internal or e.imported not in
                                                       LAZY_THIRD_PARTY)
           and (e.importer, e.imported) not in KNOWN_VIOLATIONS]
    assert bad == []


def test_known_violations_still_exist() -> None:
    """Keep KNOWN_VIOLATIONS minimal: an edge that is gone must leave the set."""
    present = {(e.importer, e.imported) for e in EDGES}
    assert KNOWN_VIOLATIONS <= present, sorted(KNOWN_VIOLATIONS - present)


def test_data_flows_one_way() -> None:
    """Nothing of build/ or target/ imports sim/; describe, plan and codegen import none of
    build, target, sim; only the CLI imports the CLI."""
    later = {"describe": {"codegen", "build", "target", "sim", "cli"},
             "plan": {"codegen", "build", "target", "sim", "cli"},
             "codegen": {"build", "target", "sim", "cli"},
             "reference": {"codegen", "build", "target", "sim", "cli"},
             "build": {"target", "sim", "cli"}, "target": {"sim", "cli"}, "sim": {"cli"}}
    bad = [str(e) for e in EDGES if e.internal
           and subpackage(e.imported) in later.get(subpackage(e.importer), set())]
    assert bad == []
