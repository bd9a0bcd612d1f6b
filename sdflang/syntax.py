"""The untyped syntax tree: small frozen node classes, one per construct of the grammar.

The parser (parse.py) builds these straight from lark's parse tree; nothing downstream
ever sees a lark object. The checker (check.py) turns them into the typed scene IR.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Optional, Union

from .fast_init import fast_frozen_init
from .source import SourceFile, Span


@fast_frozen_init
@dataclass(frozen=True)
class Number:
    value: float
    text: str
    span: Span


@fast_frozen_init
@dataclass(frozen=True)
class Name:
    name: str
    span: Span


@fast_frozen_init
@dataclass(frozen=True)
class VectorLiteral:
    items: tuple["Expression", ...]
    span: Span


@fast_frozen_init
@dataclass(frozen=True)
class Unary:
    op: str  # "-" or "+"
    operand: "Expression"
    span: Span


@fast_frozen_init
@dataclass(frozen=True)
class Binary:
    op: str  # one of + - * /
    left: "Expression"
    right: "Expression"
    span: Span


@fast_frozen_init
@dataclass(frozen=True)
class Argument:
    name: Optional[str]  # None for a positional argument
    value: "Expression"
    span: Span


@fast_frozen_init
@dataclass(frozen=True)
class Call:
    callee: str
    callee_span: Span
    arguments: tuple[Argument, ...]
    span: Span


@fast_frozen_init
@dataclass(frozen=True)
class Member:
    """``TARGET.NAME``: a vector's component or swizzle (``v.x``, ``p.xz``), or a name an
    import binds (``s.radius`` after ``import "..." as s``)."""

    target: "Expression"
    name: str
    name_span: Span
    span: Span


@dataclass(frozen=True)
class MemberCall:
    """``TARGET.NAME(ARGS)``: a call of a function an import binds (``s.ball(0.2)``)."""

    target: "Expression"
    callee: str
    callee_span: Span
    arguments: tuple[Argument, ...]
    span: Span


@dataclass(frozen=True)
class TagId:
    """``SHAPE @ id N``: every part of SHAPE gets material id N."""

    shape: "Expression"
    material_id: "Expression"
    span: Span


@fast_frozen_init
@dataclass(frozen=True)
class TagMaterial:
    """``SHAPE @ NAME``: SHAPE gets the material bound to NAME."""

    shape: "Expression"
    material: str
    material_span: Span
    span: Span


@dataclass(frozen=True)
class Broken:
    """The value of a statement the parser could not read (its syntax error is reported).

    Only in the module the parser recovers around syntax errors: the checker takes it as a
    value with an error, so nothing that depends on the statement is reported again.
    """

    span: Span


Expression = Union[Number, Name, VectorLiteral, Unary, Binary, Call, Member, MemberCall, TagId, TagMaterial, Broken]


@dataclass(frozen=True)
class Let:
    name: str
    name_span: Span
    value: Expression
    span: Span


@dataclass(frozen=True)
class ParamStatement:
    """``param NAME = VALUE in [LOW, HIGH]`` with an optional ``step STEP``: a named number
    that the scene uses like a let, and a live preview as a slider over the range."""

    name: str
    name_span: Span
    value: Expression
    low: Expression
    high: Expression
    step: Optional[Expression]
    span: Span


@dataclass(frozen=True)
class Parameter:
    """One parameter of a ``def``: ``NAME``, ``NAME: TYPE``, ``NAME = DEFAULT`` or both."""

    name: str
    name_span: Span
    type_name: Optional[str]
    type_span: Optional[Span]
    default: Optional["Expression"]
    span: Span


@dataclass(frozen=True)
class Def:
    """``def NAME(PARAMETERS) = BODY``: a function, inlined at each call."""

    name: str
    name_span: Span
    parameters: tuple[Parameter, ...]
    body: "Expression"
    span: Span
    close_span: Span  # the ')' that ends the parameters


@dataclass(frozen=True)
class Import:
    """``import "PATH"`` or ``import "PATH" as ALIAS``."""

    path: str  # without the quotes
    path_span: Span
    alias: Optional[str]
    alias_span: Optional[Span]
    span: Span


@dataclass(frozen=True)
class SceneStatement:
    expression: Expression
    span: Span


@dataclass(frozen=True)
class MaterialStatement:
    """``material NAME = material(...)`` or ``material ID = material(...)``."""

    label: Union[Name, Number]
    value: Expression
    span: Span


@dataclass(frozen=True)
class LightStatement:
    """``light point(...)`` or ``light directional(...)``."""

    value: Expression
    span: Span


@dataclass(frozen=True)
class SettingStatement:
    """``camera(...)``, ``marcher(...)`` or ``look(...)``: one of the scene's global settings."""

    keyword: str
    keyword_span: Span
    arguments: tuple[Argument, ...]
    span: Span


Statement = Union[Let, ParamStatement, Def, Import, SceneStatement, MaterialStatement, LightStatement, SettingStatement]


@dataclass(frozen=True)
class Module:
    """A whole parsed file."""

    statements: tuple[Statement, ...]
    source: SourceFile


def is_node(value) -> bool:
    """Whether ``value`` is a syntax node (spans and source files are dataclasses too, not nodes)."""
    return dataclasses.is_dataclass(value) and not isinstance(value, (Span, SourceFile))


def children(node) -> list:
    """The syntax nodes directly below ``node``, in source order: every field that holds a node,
    or a tuple of them (arguments, items, statements)."""
    out = []
    for f in dataclasses.fields(node):
        value = getattr(node, f.name)
        if isinstance(value, tuple):
            out.extend(v for v in value if is_node(v))
        elif is_node(value):
            out.append(value)
    return out
