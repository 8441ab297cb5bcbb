"""The import graph between folders has no cycle, and no library module imports the apps.

Every ``import`` and ``from ... import`` of a ``formation_gym`` module,
wherever it stands in a file (also inside functions), is an edge from the
importing file's folder to the imported module's folder. Data flows one way
(vehicle params -> world -> firmware -> energy -> envs; planners alone;
baselines; leaderboards; the apps on top), so the folder graph must be a DAG.
"""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx

import formation_gym

PACKAGE = "formation_gym"


def _package_modules() -> dict[str, Path]:
    """Every module of the installed package: dotted name -> file."""
    modules: dict[str, Path] = {}
    for root in [Path(formation_gym.__file__).parent, *_subpackage_roots()]:
        prefix = PACKAGE if root.name == PACKAGE else f"{PACKAGE}.{root.name}"
        for path in root.rglob("*.py"):
            parts = path.relative_to(root).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            if any(part in ("tests", "__pycache__") for part in parts):
                continue
            modules[".".join([prefix, *parts])] = path
    return modules


def _subpackage_roots() -> list[Path]:
    import formation_gym.baselines
    import formation_gym.envs
    import formation_gym.firmware
    import formation_gym.leaderboards
    import formation_gym.planners

    packages = (formation_gym.envs, formation_gym.firmware, formation_gym.planners, formation_gym.baselines, formation_gym.leaderboards)
    return [Path(package.__file__).parent for package in packages]


def _folder(module: str, modules: dict[str, Path]) -> str:
    """The folder (package) a module lives in: a package is its own folder."""
    path = modules[module]
    return module if path.name == "__init__.py" else module.rsplit(".", 1)[0]


def _imported(tree: ast.AST, modules: dict[str, Path]) -> set[str]:
    """The package modules a file imports (a ``from package import name`` names the submodule if there is one)."""
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [f"{node.module}.{alias.name}" if f"{node.module}.{alias.name}" in modules else node.module for alias in node.names]
        else:
            continue
        found.update(name for name in names if name in modules)
    return found


def _folder_graph() -> nx.DiGraph:
    modules = _package_modules()
    graph = nx.DiGraph()
    for module, path in modules.items():
        source = _folder(module, modules)
        graph.add_node(source)
        for target in _imported(ast.parse(path.read_text()), modules):
            folder = _folder(target, modules)
            if folder != source:
                graph.add_edge(source, folder, via=f"{module} -> {target}")
    return graph


def test_the_folder_import_graph_has_no_cycle():
    graph = _folder_graph()
    assert {f"{PACKAGE}.envs.world", f"{PACKAGE}.planners.optimal", f"{PACKAGE}.apps.bench"} <= set(graph)  # the walk found them
    cycles = list(nx.simple_cycles(graph))
    described = [" -> ".join(f"{a} ({graph.edges[a, b]['via']})" for a, b in zip(cycle, cycle[1:] + cycle[:1])) for cycle in cycles[:5]]
    assert not cycles, "folder-level import cycles:\n" + "\n".join(described)


def test_no_library_module_imports_the_apps():
    graph = _folder_graph()
    apps = f"{PACKAGE}.apps"
    importers = [(a, graph.edges[a, b]["via"]) for a, b in graph.edges if b.startswith(apps) and not a.startswith(apps)]
    assert not importers
