"""The checked scene IR: what the analysis, the reference evaluator and the GLSL generator read.

After checking, every name is resolved, every argument has its type and its
catalogue parameter, every constant is folded, and let bindings are inlined: a
scene is a tree of :class:`ShapeNode` (one catalogue entry applied to arguments and
operand shapes) and :class:`Material` tags.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterator, Optional, Union

from .catalogue import Entry
from .diagnostics import Diagnostic
from .expr import Expr, Vec
from .fast_init import fast_frozen_init
from .settings import Settings
from .source import SourceFile, Span

Value = Union[Expr, Vec]


@fast_frozen_init
@dataclass(frozen=True)
class ShapeNode:
    entry: Entry
    # The user's arguments after checking, by parameter name (shapes excluded).
    arguments: tuple[tuple[str, Value], ...]
    # The same after the entry's ``prepare``: what the GLSL helpers and references take.
    prepared: tuple[tuple[str, Value], ...]
    children: tuple["SceneNode", ...]
    span: Span

    @property
    def dim(self) -> int:
        return self.entry.dim

    def argument(self, name: str) -> Value:
        return _lookup(self.arguments, name)

    def prepared_argument(self, name: str) -> Value:
        return _lookup(self.prepared, name)


def _lookup(pairs: tuple[tuple[str, Value], ...], name: str) -> Value:
    """The value of ``name`` in (name, value) pairs of distinct names (the analysis reads a few
    of each node's parameters: a loop over them, not a dictionary built per read)."""
    for key, value in pairs:
        if key == name:
            return value
    raise KeyError(name)


@fast_frozen_init
@dataclass(frozen=True)
class Material:
    """``shape @ id N`` or ``shape @ NAME``: every part of ``shape`` gets material ``material_id``."""

    shape: "SceneNode"
    material_id: int
    name: Optional[str]
    span: Span

    @property
    def dim(self) -> int:
        return self.shape.dim


SceneNode = Union[ShapeNode, Material]


@dataclass(frozen=True)
class Scene:
    root: SceneNode
    source: SourceFile
    diagnostics: tuple[Diagnostic, ...] = ()
    uses_time: bool = False
    # Materials, lights, camera and marcher (the thesis's defaults where the file states none).
    settings: Settings = field(default_factory=Settings)
    # The file's params (sdflang.params.ParamDeclaration), and whether they vary over their
    # ranges in this scene (RangeParam leaves, GLSL uniforms) or are constants at their values.
    params: tuple = ()
    params_vary: bool = False
    # The files the scene imports (real paths, in the order first read; its own file not included).
    dependencies: tuple[str, ...] = ()

    @property
    def dim(self) -> int:
        return self.root.dim


def walk(node: SceneNode) -> Iterator[SceneNode]:
    """Every node of the tree, parents before children (iteratively: trees can be deep)."""
    stack = [node]
    while stack:
        current = stack.pop()
        yield current
        children = (current.shape,) if isinstance(current, Material) else current.children
        stack.extend(reversed(children))
