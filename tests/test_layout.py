"""The package layout: no import cycles, ``__init__`` files that only re-export, and
function-level imports between project modules only where docs/architecture.md lists them
with a reason a test can check (a heavy dependency the importer does not already load).

The import graph is read from the sources with :mod:`ast` (nothing is imported), so the
test sees every module, including ones no test imports.
"""

from __future__ import annotations

import ast
import re
from collections import defaultdict
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("synth", "topologies")
#: Third-party packages whose import is slow enough to justify a deferred import of a
#: project module that pulls them in (start-up of the command line and of workers).
HEAVY = ("cvxpy", "matplotlib", "schemdraw", "dask", "distributed", "sympy")
ARCHITECTURE = ROOT / "docs" / "architecture.md"


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for path in (ROOT / pkg).rglob("*.py"):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = path
    return out


MODULES = _modules()


def _targets(module: str, node: ast.Import | ast.ImportFrom) -> list[str]:
    """The modules an import statement loads (a project module when it is one)."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    base = node.module or ""
    if node.level:
        package = module.split(".")
        if MODULES[module].name != "__init__.py":
            package = package[:-1]
        package = package[:len(package) - node.level + 1]
        base = ".".join(package + ([base] if base else []))
    return [f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base for a in node.names]


def _imports() -> tuple[dict[str, set[str]], list[tuple[str, str, int]]]:
    """(module-level imports of each module, [(module, target, line)] of imports inside
    functions).  ``if TYPE_CHECKING:`` blocks are skipped; ``if __name__ == "__main__":``
    blocks count as module level."""
    top: dict[str, set[str]] = defaultdict(set)
    inner: list[tuple[str, str, int]] = []
    for module, path in MODULES.items():
        def walk(body, in_function: bool) -> None:
            for node in body:
                if isinstance(node, (ast.Import, ast.ImportFrom)):
                    for target in _targets(module, node):
                        if in_function:
                            inner.append((module, target, node.lineno))
                        else:
                            top[module].add(target)
                elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    walk(node.body, True)
                elif isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
                    continue
                else:
                    for name in ("body", "orelse", "finalbody", "handlers"):
                        walk(getattr(node, name, []) or [], in_function)
        walk(ast.parse(path.read_text(encoding="utf-8")).body, False)
    return top, inner


TOP, INNER = _imports()


def _project(name: str) -> bool:
    return name.split(".")[0] in PACKAGES


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    counter = 0
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            for child in children:
                if child not in graph:
                    continue
                if child not in index:
                    index[child] = low[child] = counter
                    counter += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph[child]))))
                    break
                if child in on_stack:
                    low[node] = min(low[node], index[child])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == node:
                            break
                    if len(component) > 1 or node in graph[node]:
                        found.append(sorted(component))
    return found


def _heavy(module: str) -> set[str]:
    """The HEAVY packages importing ``module`` loads (module-level imports, transitively,
    with the parent packages every import runs first)."""
    seen, todo, heavy = set(), [module], set()
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        if name not in MODULES:
            if name.split(".")[0] in HEAVY:
                heavy.add(name.split(".")[0])
            continue
        parts = name.split(".")
        todo.extend(TOP[name])
        todo.extend(".".join(parts[:i]) for i in range(1, len(parts)))
    return heavy


def _documented() -> dict[tuple[str, str], str]:
    """The table of function-level imports in docs/architecture.md: (module, target) → reason."""
    rows = {}
    text = ARCHITECTURE.read_text(encoding="utf-8").split("## Function-level imports", 1)[1]
    for line in text.split("\n## ", 1)[0].splitlines():
        m = re.match(r"\|\s*`([\w.]+)`\s*\|\s*`([\w.]+)`\s*\|\s*(.+?)\s*\|\s*$", line)
        if m:
            rows[(m.group(1), m.group(2))] = m.group(3)
    return rows


def test_the_graph_reader_sees_the_packages():
    assert {"synth.lti", "synth.design.criteria", "topologies.api", "synth.cli"} <= set(MODULES)
    assert "synth.lti" in TOP["synth.design.criteria"]
    # a deliberately cyclic graph is found (the reader and the cycle finder can fail)
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_cycle_between_project_modules():
    graph = {m: {t for t in TOP[m] if t in MODULES} for m in MODULES}
    assert _cycles(graph) == [], "import cycles between project modules"


@pytest.mark.parametrize("module", sorted(m for m, p in MODULES.items() if p.name == "__init__.py"))
def test_init_files_only_re_export(module):
    """A package's ``__init__`` holds its docstring, imports, ``__all__`` (and the
    version): the code lives in modules named for what they do."""
    tree = ast.parse(MODULES[module].read_text(encoding="utf-8"))
    for node in tree.body:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            continue
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant):
            continue                                   # the docstring
        if isinstance(node, ast.Assign) and all(
                isinstance(t, ast.Name) and t.id in ("__all__", "__version__")
                for t in node.targets):
            continue
        pytest.fail(f"{module}/__init__.py line {node.lineno}: {type(node).__name__} "
                    "(move it to a module and re-export it)")


def test_function_level_imports_are_the_documented_ones():
    """Every import of a project module inside a function is listed in
    docs/architecture.md, and every listed one still exists."""
    actual = {(m, t) for m, t, _ in INNER if _project(t)}
    documented = set(_documented())
    assert sorted(actual - documented) == [], "undocumented function-level imports"
    assert sorted(documented - actual) == [], "listed in docs/architecture.md but gone"


def test_each_documented_reason_holds():
    """A reason naming heavy packages holds if the target loads them and the importer
    does not; any other reason must say the import is deferred (a known remainder)."""
    for (module, target), reason in sorted(_documented().items()):
        named = {h for h in HEAVY if re.search(rf"\b{h}\b", reason)}
        if reason.startswith("deferred"):
            continue
        assert named, f"{module} → {target}: the reason names no heavy dependency: {reason}"
        extra = _heavy(target) - _heavy(module)
        assert named <= extra, (f"{module} → {target}: the importer already loads "
                                f"{sorted(named - extra)}, or the target does not")


#: The layers and what each may import (besides itself).  Foundations first; the plant
#: side and the design side meet only in :mod:`synth.lti`; the command line and paper/
#: sit on top.  Drawn in docs/architecture.md.
LAYERS = {
    "synth.errors": set(),
    "synth.poly": {"synth.errors"},
    "synth.pr": {"synth.errors", "synth.poly"},
    "synth.networks": {"synth.errors", "synth.poly"},
    "synth.netlist": {"synth.errors", "synth.networks"},
    "synth.draw": {"synth.errors", "synth.networks"},
    "topologies": {"synth.errors", "synth.networks"},
    "synth.enumeration": {"synth.errors", "topologies"},
    "synth.lti": {"synth.errors"},
    "synth.plant": {"synth.errors", "synth.lti"},
    "synth.calibration": {"synth.errors", "synth.lti", "synth.plant"},
    "synth.design": {"synth.errors", "synth.lti", "synth.poly", "synth.pr", "synth.networks"},
    "synth.realize": {"synth.errors", "synth.poly", "synth.pr", "synth.networks", "synth.netlist",
                      "topologies"},
    "synth.search": {"synth", "synth.errors", "synth.lti", "synth.networks", "synth.netlist",
                     "synth.draw", "synth.design", "synth.enumeration", "topologies"},
    # machine families: parameter sets → variants' grids → one design problem on their union
    "synth.family": {"synth.errors", "synth.lti", "synth.poly", "synth.pr", "synth.networks",
                     "synth.plant", "synth.calibration", "synth.design", "synth.search"},
    "synth.paper": {"synth.errors", "synth.lti", "synth.poly", "synth.pr", "synth.networks",
                    "synth.netlist", "synth.draw", "synth.plant", "synth.calibration",
                    "synth.design", "synth.realize", "synth.search", "synth.family",
                    "topologies"},
    "synth.cli": None,                                  # the top: may import every layer
    "synth": {"synth.cli"},                             # synth/__main__.py
}
#: Imports across layers that the table above does not allow, each with its reason.
LAYER_EXCEPTIONS = {
    # the calibration fits the damper band judged by the one stability rule
    ("synth.calibration.damper", "synth.design.stability_rule"),
    # ``python -m synth.calibration`` runs the calibration's commands
    ("synth.calibration.__main__", "synth.cli.plant_calibration"),
    # ``--plant synthetic``: the design's plant loader builds the synthetic test plant
    ("synth.design.plant_source", "synth.plant.synthetic"),
    # ``--plant NAME``/``--plant FILE.json``: the loader builds a parameter set's grid
    ("synth.design.plant_source", "synth.plant"),
}


def _layer(module: str) -> str:
    parts = module.split(".")
    if parts[0] == "topologies":
        return "topologies"
    if len(parts) == 1 or parts[1] == "__main__":
        return "synth"
    return f"synth.{parts[1]}"


def test_imports_flow_down_the_layers():
    edges = {(m, t) for m, targets in TOP.items() for t in targets if _project(t)}
    edges |= {(m, t) for m, t, _ in INNER if _project(t)}
    bad = []
    for module, target in sorted(edges):
        src, dst = _layer(module), _layer(target)
        allowed = LAYERS[src]
        if src == dst or allowed is None or dst in allowed:
            continue
        if (module, target) not in LAYER_EXCEPTIONS:
            bad.append(f"{module} → {target}")
    assert bad == [], "imports against the layers"
    used = {(m, t) for m, t in edges if (m, t) in LAYER_EXCEPTIONS}
    assert used == LAYER_EXCEPTIONS, "a layer exception no longer exists: remove it"
