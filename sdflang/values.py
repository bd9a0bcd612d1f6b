"""The checker's values: what an expression checks to, and how a message names its type.

Shared by the scene checker (:mod:`sdflang.check`) and the settings checker
(:mod:`sdflang.check_settings`), so that neither imports the other's internals.
"""

from __future__ import annotations

from typing import Union

from .expr import Const, Coord, Expr, Op, RangeParam, Time, Vec
from .scene import Material, ShapeNode


class _Invalid:
    """The value of an expression that had an error (already reported)."""

    def __repr__(self) -> str:
        return "INVALID"


INVALID = _Invalid()

Value = Union[Expr, Vec, ShapeNode, Material, _Invalid]


def type_name(value) -> str:
    if isinstance(value, (Const, Time, Coord, RangeParam, Op)):
        return "number"
    if isinstance(value, Vec):
        return f"vec{value.dim}"
    if isinstance(value, (ShapeNode, Material)):
        return f"{value.dim}D shape"
    return "invalid"


def is_number(value) -> bool:
    return isinstance(value, (Const, Time, Coord, RangeParam, Op))
