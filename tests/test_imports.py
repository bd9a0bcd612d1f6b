"""The package's modules import each other without cycles.

Every ``import`` and ``from ... import`` in ``sdflang/**/*.py`` counts, at module level and
inside functions alike (a function-level import only hides a cycle until the function
runs). Imports under ``if TYPE_CHECKING:`` do not count: they never run. ``from . import
name`` where ``name`` is not a module imports the package's ``__init__``; importing a module
of the package does not count as importing its ``__init__`` (Python runs it first, once,
for any of them), but a module of a subpackage imported from outside it imports the
subpackage's ``__init__`` too. Each module of a subpackage is its own node, so that a module
importing its own package's ``__init__`` (which imports it) is a cycle.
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


def _module_names(folder: Path) -> dict[tuple[str, ...], str]:
    """The package's modules by their dotted parts below the package -> their graph node:
    ``cli`` for ``cli.py``, ``effects.march`` for ``effects/march.py``, ``effects`` for the
    subpackage's ``__init__.py`` and ``__init__`` for the package's own."""
    names: dict[tuple[str, ...], str] = {(): "__init__"}
    for path in folder.rglob("*.py"):
        parts = path.relative_to(folder).with_suffix("").parts
        if any(not (folder.joinpath(*parts[:depth]) / "__init__.py").exists() for depth in range(1, len(parts))):
            continue  # not inside a package (a folder of data or templates)
        if parts[-1] == "__init__":
            parts = parts[:-1]
            if not parts:
                continue
        names[parts] = ".".join(parts)
    return names


def _targets(parts: tuple[str, ...], home: tuple[str, ...], names: dict) -> set[str]:
    """The nodes that importing the module ``parts`` runs, from a file in the package ``home``:
    the module, and the ``__init__`` of each subpackage on the way that the file is not already
    inside (Python runs a package's ``__init__`` before any module of it)."""
    found = {names[parts]} if parts in names else set()
    for depth in range(1, len(parts)):
        if parts[:depth] != home[:depth] and parts[:depth] in names:
            found.add(names[parts[:depth]])
    return found


def _imported_modules(path: Path, folder: Path, names: dict) -> set[str]:
    """The package's modules that the file imports when it runs (anywhere in it)."""
    package = folder.name
    # The package a relative import starts from: the file's own for __init__.py, else its folder's.
    home = path.relative_to(folder).parts[:-1]
    found: set[str] = set()

    def below_package(dotted: str):
        parts = tuple(dotted.split("."))
        return parts[1:] if parts[0] == package else None

    for node in _run_time_nodes(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                parts = below_package(alias.name)
                if parts is not None:
                    found |= _targets(parts, home, names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                if node.level > len(home) + 1:
                    raise AssertionError(f"{path}:{node.lineno}: imports from above the package")
                base = home[:len(home) - node.level + 1] + (tuple(node.module.split(".")) if node.module else ())
            else:
                base = below_package(node.module or "")
                if base is None:
                    continue
            for alias in node.names:
                # ``from X import y``: the module X.y when there is one, else a name of X.
                found |= _targets(base + (alias.name,) if base + (alias.name,) in names else base, home, names)
    return found


def import_graph(folder: Path) -> dict[str, set[str]]:
    """Node -> the nodes it imports. A node is a module of the package or of one of its
    subpackages (``effects.march``), a subpackage's ``__init__`` (``effects``) or the package's
    own (``__init__``)."""
    names = _module_names(folder)
    graph: dict[str, set[str]] = {}
    for path in sorted(folder.rglob("*.py")):
        parts = path.relative_to(folder).with_suffix("").parts
        key = parts[:-1] if parts[-1] == "__init__" else parts
        if key not in names:
            continue
        name = names[key]
        graph.setdefault(name, set()).update(_imported_modules(path, folder, names))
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
    assert cycle is None, "import cycle: " + " -> ".join(f"sdflang.{name}" for name in cycle)


def test_every_module_is_seen():
    graph = import_graph(PACKAGE)
    assert {"cli", "compiler", "check", "check_settings", "bench", "__init__", "effects"} <= set(graph)
    assert "check" in graph["compiler"] and "compiler" in graph["cli"] and "effects" in graph["emit_shader"]
    assert "expr" in graph["effects.shadow_hard"]  # from ..expr import ...
    assert {"effects.march", "effects.base"} <= graph["effects"] and "effects.base" in graph["effects.march"]
    # A module of a subpackage imported from outside it runs the subpackage's __init__ first.
    assert {"effects", "effects.texture"} <= graph["emit_shader"]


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
    assert find_cycle(import_graph(package)) == ["effects", "effects.fog", "emit", "effects"]


def test_a_module_of_a_subpackage_importing_its_own_init_is_a_cycle(tmp_path):
    package = tmp_path / "toy"
    (package / "effects").mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "effects" / "__init__.py").write_text("from . import fog\nfrom .base import Effect\n")
    (package / "effects" / "base.py").write_text("class Effect:\n    pass\n")
    (package / "effects" / "fog.py").write_text("from . import Effect\n")
    assert find_cycle(import_graph(package)) == ["effects", "effects.fog", "effects"]
    (package / "effects" / "fog.py").write_text("from .base import Effect\n")
    graph = import_graph(package)
    assert graph["effects.fog"] == {"effects.base"} and find_cycle(graph) is None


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
