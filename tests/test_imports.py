"""The package's modules import each other without cycles.

Every ``import`` and ``from ... import`` in ``sdflang/*.py`` counts, at module level and
inside functions alike (a function-level import only hides a cycle until the function
runs). Imports under ``if TYPE_CHECKING:`` do not count: they never run. ``from . import
name`` where ``name`` is not a module imports the package's ``__init__``; importing a module
of the package does not count as importing its ``__init__`` (Python runs it first, once,
for any of them).
"""

from __future__ import annotations

import ast
from pathlib import Path
from typing import Optional

import sdflang

PACKAGE = Path(sdflang.__file__).resolve().parent


def _is_type_checking(node: ast.AST) -> bool:
    test = node.test if isinstance(node, ast.If) else None
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _run_time_nodes(tree: ast.AST):
    """Every node of the tree except those under ``if TYPE_CHECKING:``."""
    stack = [tree]
    while stack:
        node = stack.pop()
        yield node
        for child in ast.iter_child_nodes(node):
            if _is_type_checking(node) and child in node.body:
                continue
            stack.append(child)


def _node(dotted: str, package: str, nodes: set[str]) -> Optional[str]:
    """The graph node of a module of the package: its top-level module or subpackage."""
    parts = dotted.split(".")
    if parts[0] != package:
        return None
    if len(parts) == 1:
        return "__init__"
    return parts[1] if parts[1] in nodes else None


def _imported_modules(path: Path, folder: Path, nodes: set[str]) -> set[str]:
    """The package's modules and subpackages that the file imports when it runs (anywhere in it)."""
    package = folder.name
    relative = path.relative_to(folder.parent).with_suffix("").parts
    # The package a relative import starts from: the file's own for __init__.py, else its folder's.
    home = list(relative[:-1])
    found: set[str] = set()
    for node in _run_time_nodes(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            found.update(_node(alias.name, package, nodes) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                if node.level > len(home):
                    raise AssertionError(f"{path}:{node.lineno}: imports from above the package")
                base = ".".join(home[:len(home) - node.level + 1] + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            if base == package:
                found.update(_node(f"{package}.{alias.name}", package, nodes) or "__init__" for alias in node.names)
            else:
                found.add(_node(base, package, nodes))
    return found - {None}


def import_graph(folder: Path) -> dict[str, set[str]]:
    """Node -> the nodes it imports. A node is a module of the package (``__init__`` for the
    package itself) or a subpackage, whose files' imports are its own."""
    subpackages = {path.parent.name for path in folder.glob("*/__init__.py")}
    nodes = {path.stem for path in folder.glob("*.py")} | subpackages
    graph: dict[str, set[str]] = {}
    for path in sorted(folder.rglob("*.py")):
        inside = path.relative_to(folder).parts
        if len(inside) > 1 and inside[0] not in subpackages:
            continue
        name = inside[0] if len(inside) > 1 else path.stem
        graph.setdefault(name, set()).update(_imported_modules(path, folder, nodes))
    return {name: imported - {name} for name, imported in graph.items()}


def find_cycle(graph: dict[str, set[str]]) -> Optional[list[str]]:
    """One import cycle as a path [a, b, ..., a], or None (depth-first search)."""
    state: dict[str, str] = {}
    path: list[str] = []

    def visit(module: str) -> Optional[list[str]]:
        state[module] = "open"
        path.append(module)
        for imported in sorted(graph.get(module, ())):
            if state.get(imported) == "open":
                return path[path.index(imported):] + [imported]
            if imported not in state:
                cycle = visit(imported)
                if cycle:
                    return cycle
        path.pop()
        state[module] = "done"
        return None

    for module in sorted(graph):
        if module not in state:
            cycle = visit(module)
            if cycle:
                return cycle
    return None


def test_the_package_has_no_import_cycle():
    cycle = find_cycle(import_graph(PACKAGE))
    assert cycle is None, "import cycle: " + " -> ".join(f"sdflang/{name}" for name in cycle)


def test_every_module_is_seen():
    graph = import_graph(PACKAGE)
    assert {"cli", "compiler", "check", "check_settings", "bench", "__init__", "effects"} <= set(graph)
    assert "check" in graph["compiler"] and "compiler" in graph["cli"] and "effects" in graph["emit_shader"]
    assert "expr" in graph["effects"]  # from ..expr import ... in its modules


def test_a_cycle_through_a_function_level_import_is_found(tmp_path):
    package = tmp_path / "toy"
    package.mkdir()
    (package / "__init__.py").write_text("from .front import run\n")
    (package / "front.py").write_text("from .util import helper\n\ndef run():\n    return helper()\n")
    (package / "util.py").write_text("def helper():\n    from .front import run\n    return run\n")
    (package / "version.py").write_text("VERSION = 1\n")
    (package / "banner.py").write_text("from . import version\nfrom toy.front import run\n")
    graph = import_graph(package)
    assert graph["banner"] == {"version", "front"}
    assert find_cycle(graph) == ["front", "util", "front"]


def test_a_cycle_through_a_subpackage_is_found(tmp_path):
    package = tmp_path / "toy"
    (package / "effects").mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "emit.py").write_text("from . import effects\n")
    (package / "effects" / "__init__.py").write_text("from .fog import FOG\n")
    (package / "effects" / "fog.py").write_text("def fog():\n    from ..emit import emit\n")
    assert find_cycle(import_graph(package)) == ["effects", "emit", "effects"]


def test_imports_for_type_checkers_only_do_not_count(tmp_path):
    package = tmp_path / "toy"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "boxes.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .scene import Node\n"
                                      "else:\n    from .util import helper\n")
    (package / "scene.py").write_text("from .boxes import Box\n")
    (package / "util.py").write_text("")
    assert import_graph(package)["boxes"] == {"util"}
    assert find_cycle(import_graph(package)) is None


def test_importing_a_name_of_the_package_imports_its_init(tmp_path):
    package = tmp_path / "toy"
    package.mkdir()
    (package / "__init__.py").write_text("VERSION = 1\nfrom .emit import emit\n")
    (package / "emit.py").write_text("from . import VERSION\n\ndef emit():\n    return VERSION\n")
    assert find_cycle(import_graph(package)) == ["__init__", "emit", "__init__"]
