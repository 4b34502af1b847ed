"""The layers of the package: no import cycle, and the configuration at the bottom.

The import graph is read from the source with ``ast``, so it holds every import a module can
make, whether at its top, inside a function or under ``TYPE_CHECKING``: an import that runs
only later (inside a function) still ties the two modules together. Importing a module also
runs the ``__init__`` of each package above it, so an import stands for those too.
"""

from __future__ import annotations

import ast
import graphlib
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT

PACKAGE = ROOT / "src" / "safeshed"

# The layers above the configuration: safeshed.config reaches none of them.
UPPER_LAYERS = ("safeshed.case", "safeshed.sim", "safeshed.rl", "safeshed.eval",
                "safeshed.studies", "safeshed.figures", "safeshed.export", "safeshed.cli")

Graph = dict[str, dict[str, int]]  # module -> {module it imports: line of the first import}


def module_files(package: Path) -> dict[str, Path]:
    """Dotted name -> file of every module of ``package`` (a package is its __init__.py)."""
    files = {}
    for path in sorted(package.rglob("*.py")):
        parts = path.relative_to(package.parent).with_suffix("").parts
        files[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return files


def import_graph(package: Path) -> Graph:
    files = module_files(package)
    root = package.name

    def targets(name: str) -> list[str]:
        """The modules an import of ``name`` runs: the deepest one of the package that
        ``name`` names (an attribute of a module names that module), and the packages above."""
        while name not in files:
            name = name.rpartition(".")[0]
        parts = name.split(".")
        return [".".join(parts[:k]) for k in range(1, len(parts) + 1)]

    graph: Graph = {}
    for module, path in files.items():
        here = module if path.name == "__init__.py" else module.rpartition(".")[0]
        edges: dict[str, int] = {}
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:  # relative: from the package ``level - 1`` above ``here``
                    up = here.split(".")[:len(here.split(".")) - node.level + 1]
                    base = ".".join(up + ([base] if base else []))
                names = [f"{base}.{alias.name}" for alias in node.names]
            else:
                continue
            for name in names:
                if name == root or name.startswith(root + "."):
                    for target in targets(name):
                        if target != module:
                            edges.setdefault(target, node.lineno)
        graph[module] = edges
    return graph


def find_cycle(graph: Graph) -> list[str] | None:
    """A cycle of imports (its first module repeated at the end), or None."""
    try:
        graphlib.TopologicalSorter({m: set(edges) for m, edges in graph.items()}).prepare()
    except graphlib.CycleError as exc:
        return list(reversed(exc.args[1]))  # graphlib lists it against the imports
    return None


def describe(graph: Graph, files: dict[str, Path], path: list[str]) -> str:
    """'a imports b (a.py line 3) -> ...' along ``path``."""
    steps = []
    for a, b in zip(path, path[1:], strict=False):
        where = files[a].relative_to(ROOT) if files[a].is_relative_to(ROOT) else files[a]
        steps.append(f"{a} imports {b} ({where} line {graph[a][b]})")
    return "; ".join(steps)


def write_files(folder: Path, files: dict[str, str]) -> None:
    for name, source in files.items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / name).write_text(source, encoding="utf-8")


def test_the_graph_holds_every_kind_of_import(tmp_path):
    write_files(tmp_path, {
        "pkg/__init__.py": "",
        "pkg/low.py": "from pkg.sub import thing\n",
        "pkg/sub/__init__.py": "",
        "pkg/sub/thing.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                            "    import pkg.top\n",
        "pkg/sub/other.py": "def f():\n    from .thing import x\n    from .. import low\n",
        "pkg/top.py": "import os\nimport pkg.low as low\n",
    })
    graph = import_graph(tmp_path / "pkg")
    assert graph["pkg.low"] == {"pkg": 1, "pkg.sub": 1, "pkg.sub.thing": 1}
    assert graph["pkg.sub.thing"] == {"pkg": 3, "pkg.top": 3}
    assert graph["pkg.sub.other"] == {"pkg": 2, "pkg.sub": 2, "pkg.sub.thing": 2,
                                      "pkg.low": 3}
    assert graph["pkg.top"] == {"pkg": 2, "pkg.low": 2}
    cycle = find_cycle(graph)
    assert cycle is not None and cycle[0] == cycle[-1]
    assert set(cycle) == {"pkg.low", "pkg.sub.thing", "pkg.top"}
    for a, b in zip(cycle, cycle[1:], strict=False):
        assert b in graph[a], f"{a} does not import {b}: {cycle}"
    del graph["pkg.sub.thing"]["pkg.top"]
    assert find_cycle(graph) is None


def test_the_graph_covers_the_package():
    files = module_files(PACKAGE)
    graph = import_graph(PACKAGE)
    assert set(graph) == set(files) and len(files) > 60
    assert "safeshed.config" in graph["safeshed.cli.arguments"]  # at the top
    assert "safeshed.config" in graph["safeshed.rl.env"]  # in make_env, and TYPE_CHECKING


def test_no_import_cycle():
    graph = import_graph(PACKAGE)
    cycle = find_cycle(graph)
    assert cycle is None, (f"import cycle {' -> '.join(cycle)}: "
                           f"{describe(graph, module_files(PACKAGE), cycle)}")


def _reached(graph: Graph, start: str) -> dict[str, str | None]:
    """Every module ``start`` imports, directly or through others -> the module importing it
    on a shortest path from ``start``."""
    parent: dict[str, str | None] = {start: None}
    queue = [start]
    for module in queue:
        for target in sorted(graph[module]):
            if target not in parent:
                parent[target] = module
                queue.append(target)
    return parent


def _upper(module: str) -> bool:
    return any(module == layer or module.startswith(layer + ".") for layer in UPPER_LAYERS)


def test_the_configuration_imports_no_upper_layer():
    graph = import_graph(PACKAGE)
    parent = _reached(graph, "safeshed.config")
    upper = sorted(m for m in parent if _upper(m))
    if upper:
        path = [upper[0]]
        while parent[path[-1]] is not None:
            path.append(parent[path[-1]])
        path.reverse()
        pytest.fail(f"safeshed.config reaches {upper}: "
                    f"{describe(graph, module_files(PACKAGE), path)}")
    assert {"safeshed.settings.simulation", "safeshed.envelope"} <= set(parent)


def test_importing_the_configuration_loads_no_upper_layer():
    """What the source does not show (an import by name at run time) shows here."""
    done = subprocess.run(
        [sys.executable, "-c", "import sys, safeshed.config\n"
         "print('\\n'.join(m for m in sys.modules if m.startswith('safeshed')))"],
        capture_output=True, text=True, cwd=ROOT, timeout=120, check=True)
    loaded = done.stdout.split()
    assert "safeshed.config" in loaded
    assert [m for m in loaded if _upper(m)] == []


def test_the_settings_import_only_errors_and_each_other():
    """The layer below the configuration (safeshed.settings, safeshed.envelope) holds data
    and the rules within a section, nothing more."""
    graph = import_graph(PACKAGE)
    below = [m for m in graph if m.startswith("safeshed.settings") or m == "safeshed.envelope"]
    assert "safeshed.settings.simulation" in below
    for module in below:
        others = {t for t in graph[module] if t not in ("safeshed", "safeshed.errors")
                  and not t.startswith("safeshed.settings")}
        assert others == set(), f"{module} imports {sorted(others)}"
