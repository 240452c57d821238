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
    for lower in ("hydftc.results.record", "hydftc.visualisation.plots", "hydftc.analysis.metrics",
                  "hydftc.simulation.runner"):
        assert "hydftc.results.run_result" not in _reaches(graph, lower), lower
    assert "hydftc.results.record" not in _reaches(graph, "hydftc.simulation.runner")


def test_the_compiler_layer_sits_below_everything():
    """hydftc.compiler is infrastructure: it imports only errors, atomic, workers, deprecation."""
    graph = _graph()
    allowed = {"hydftc.core.errors", "hydftc.core.atomic", "hydftc.core.workers",
               "hydftc.core.deprecation"}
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


#: The layers in the order the data flows (docs/developer-notes.md gives the reason for each
#: boundary). A module may import its own layer and the layers before it, never one after it.
#: Scenario and faults share a level: a fault's time profile is a scenario profile, and the
#: scenario's disturbances carry the fault table. Controllers and diagnosers share a level: both
#: see measurements and the declared model, neither the plant state.
LEVELS = (("core",), ("compiler",), ("model",), ("actuators",), ("scenario", "faults"), ("plant",),
          ("estimators",), ("controllers", "diagnosers"), ("simulation",), ("analysis",),
          ("visualisation",), ("results",), ("envs",), ("studies",), ("cli",))
LAYERS = tuple(layer for level in LEVELS for layer in level)


def _layer(module: str) -> int | None:
    parts = module.split(".")
    found = [k for k, level in enumerate(LEVELS) if len(parts) > 1 and parts[1] in level]
    return found[0] if found else None


def test_the_package_root_holds_only_the_api_and_the_version():
    loose = sorted(p.name for p in PACKAGE.glob("*.py"))
    folders = sorted(p.name for p in PACKAGE.iterdir()
                     if p.is_dir() and (p / "__init__.py").exists())
    assert loose == ["__init__.py", "version.py"]
    assert set(folders) == set(LAYERS)


def test_nothing_lower_imports_anything_higher():
    """Every import, lazy ones inside functions included, goes down the flow or stays level."""
    upward = []
    for module, imported in _graph().items():
        here = _layer(module)
        upward += [f"{module} -> {m}" for m in sorted(imported)
                   if here is not None and (_layer(m) or 0) > here]
    assert upward == [], "imports against the data flow:\n" + "\n".join(upward)


def test_every_layer_says_what_it_owns_and_may_import():
    for layer in LAYERS:
        doc = ast.get_docstring(ast.parse((PACKAGE / layer / "__init__.py").read_text()))
        assert doc and "import" in doc, f"hydftc.{layer} has no docstring on its imports"
