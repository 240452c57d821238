"""The module graph: no import cycle, lazy imports included; results sit above records."""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "hydftc"


def _graph() -> dict[str, set[str]]:
    """Module -> hydftc modules it imports anywhere in its source (functions included)."""
    modules = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    graph = {}
    for name, path in modules.items():
        found = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("hydftc"):
                found.add(node.module)
                found |= {f"{node.module}.{a.name}" for a in node.names}
            elif isinstance(node, ast.Import):
                found |= {a.name for a in node.names if a.name.startswith("hydftc")}
        graph[name] = {m for m in found if m in modules and m != name}
    return graph


def _reaches(graph: dict[str, set[str]], start: str) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        for nxt in graph[todo.pop()] - seen:
            seen.add(nxt)
            todo.append(nxt)
    return seen


def test_no_import_cycle():
    graph = _graph()
    cycles = sorted(m for m in graph if m in _reaches(graph, m))
    assert cycles == [], f"modules on an import cycle: {cycles}"


def test_records_and_figures_do_not_import_the_result_type():
    graph = _graph()
    for lower in ("hydftc.record", "hydftc.plots", "hydftc.metrics", "hydftc.simulation.runner"):
        assert "hydftc.result" not in _reaches(graph, lower), lower
    assert "hydftc.record" not in _reaches(graph, "hydftc.simulation.runner")


def test_the_compiler_layer_sits_below_everything():
    """hydftc.compiler is infrastructure: it imports only errors and atomic (and what they do)."""
    graph = _graph()
    allowed = {"hydftc.errors", "hydftc.atomic", "hydftc.workers"}
    for module in (m for m in graph if m.startswith("hydftc.compiler")):
        outside = {m for m in _reaches(graph, module) if not m.startswith("hydftc.compiler")}
        assert outside <= allowed, (module, sorted(outside - allowed))


def test_only_the_compiler_layer_imports_numba_internals():
    """The rest of the package uses the compiler's decorators, not numba's plumbing."""
    internals = ("numba.core", "numba.extending", "llvmlite")
    offenders = []
    for path in PACKAGE.rglob("*.py"):
        if "compiler" in path.relative_to(PACKAGE).parts:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            names = ([node.module or ""] if isinstance(node, ast.ImportFrom)
                     else [a.name for a in node.names] if isinstance(node, ast.Import) else [])
            offenders += [f"{path.name}: {n}" for n in names if n.startswith(internals)]
    assert offenders == ["kernel.py: numba.core.ccallback"]  # a user's cfunc law is checked
