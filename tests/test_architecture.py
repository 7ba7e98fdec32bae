"""The import rules of docs/architecture.md, read from the source (no module is imported).

Every import statement counts, those inside functions too: a lazy import still makes a circle
and still ties a layer to the one above it.
"""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# repository folder -> the package it installs as (setup.py's mapping)
FOLDERS = {
    "crowdnav_bench": "crowdnav_bench",
    "planners": "crowdnav_bench.planners",
    "baselines": "crowdnav_bench.baselines",
    "worlds": "crowdnav_bench.worlds",
}
PLUGINS = ("crowdnav_bench.planners", "crowdnav_bench.baselines")


def _lib(names: str) -> set[str]:
    return {f"crowdnav_bench.{n}" for n in names.split()}


# What each part of the library may import of the library (besides itself and the top-level
# package's __init__, which every import runs anyway). Leaves import nothing of it.
ALLOWED = {
    "crowdnav_bench.fpmath": set(),
    "crowdnav_bench.repository": set(),
    "crowdnav_bench.artifacts": _lib("repository"),
    "crowdnav_bench.deps": _lib("repository"),
    "crowdnav_bench.planning": _lib("deps"),
    "crowdnav_bench.world": _lib("fpmath"),
    "crowdnav_bench.sim": _lib("world fpmath"),
    "crowdnav_bench.envs": _lib("world sim fpmath"),
    "crowdnav_bench.recorder": _lib("world sim envs planning deps"),
    "crowdnav_bench.eval": _lib(
        "world sim envs recorder planning deps artifacts fpmath repository"
    ),
    "crowdnav_bench.demo": _lib("world sim envs"),
}


def _modules() -> dict[str, Path]:
    modules = {}
    for folder, package in FOLDERS.items():
        for path in (ROOT / folder).rglob("*.py"):
            parts = [package, *path.relative_to(ROOT / folder).with_suffix("").parts]
            if parts[-1] == "__init__":
                parts.pop()
            modules[".".join(parts)] = path
    return modules


MODULES = _modules()


def _imports(name: str, path: Path) -> set[str]:
    """Every name an import statement of the module reaches (absolute and relative)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(parts + ([node.module] if node.module else []))
            found |= {base, *(f"{base}.{a.name}" for a in node.names)}
    return found


IMPORTS = {name: _imports(name, path) for name, path in MODULES.items()}


def _part(module: str) -> str:
    """The layer a module belongs to: ``crowdnav_bench.sim`` for ``crowdnav_bench.sim.robot``,
    ``crowdnav_bench.planners.priest`` for a module of PRIEST."""
    parts = module.split(".")
    return ".".join(parts[:3] if parts[1:2] and f"{parts[0]}.{parts[1]}" in PLUGINS else parts[:2])


def test_no_import_circles():
    """A module importing its own package's __init__ (which Python runs first anyway) is no
    circle; any other path back to a module is."""
    edges = defaultdict(set)
    for name, targets in IMPORTS.items():
        for t in targets:
            if t in MODULES and t != name and not name.startswith(t + "."):
                edges[name].add(t)
    circles, state = [], {}

    def visit(node, stack):
        state[node] = "open"
        for nxt in sorted(edges[node]):
            if state.get(nxt) == "open":
                circles.append(stack[stack.index(nxt) :] + [nxt])
            elif nxt not in state:
                visit(nxt, [*stack, nxt])
        state[node] = "done"

    for name in sorted(MODULES):
        if name not in state:
            visit(name, [name])
    assert not circles, "import circles: " + "; ".join(" -> ".join(c) for c in circles)


def test_the_library_imports_only_layers_below_it():
    wrong = []
    for name, targets in IMPORTS.items():
        part = _part(name)
        if part.startswith(PLUGINS) or part in ("crowdnav_bench", "crowdnav_bench.worlds"):
            continue
        assert part in ALLOWED, f"{part} is not in the layer table of docs/architecture.md"
        for t in targets:
            if not t.startswith("crowdnav_bench.") or t not in MODULES:
                continue
            if _part(t) not in {part, *ALLOWED[part]}:
                wrong.append(f"{name} imports {t}")
    assert not wrong, wrong


def test_no_library_module_imports_a_planner_or_the_repository_tools():
    """Planners and baselines plug in through the registry (planning.discover imports them by
    name at run time); experiments, scripts, benchmarks and tests use the library, never the
    reverse."""
    outside = ("experiments", "scripts", "benchmarks", "tests", "planners", "baselines")
    wrong = [
        f"{name} imports {t}"
        for name, targets in IMPORTS.items()
        if not _part(name).startswith(PLUGINS)
        for t in targets
        if t.startswith(PLUGINS) or t.split(".")[0] in outside
    ]
    assert not wrong, wrong
