"""Axis-aligned boxes and the interval reading of a node's parameters, for the analysis rules.

A :class:`Box` bounds where a shape (or the region an operator reads) can be; its ends may be
infinite. The helpers read a node's prepared parameters as intervals (``time`` ranging over all
values) and map boxes through reflections and rotations by interval arithmetic.
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Optional, Sequence

import numpy as np

from . import interval as iv
from .expr import Const, Expr, Vec, apply
from .fast_init import fast_frozen_init

if TYPE_CHECKING:
    from .scene import ShapeNode

INF = math.inf


@fast_frozen_init
@dataclass(frozen=True)
class Box:
    """An axis-aligned box [lo, hi] (ends may be infinite; empty when some lo > hi)."""

    lo: tuple[float, ...]
    hi: tuple[float, ...]

    @property
    def dim(self) -> int:
        return len(self.lo)

    @staticmethod
    def everything(dim: int) -> "Box":
        return Box((-INF,) * dim, (INF,) * dim)

    @staticmethod
    def empty(dim: int) -> "Box":
        return Box((INF,) * dim, (-INF,) * dim)

    @staticmethod
    def from_intervals(items: Sequence[iv.Interval]) -> "Box":
        return Box(tuple(float(i.lo) for i in items), tuple(float(i.hi) for i in items))

    @property
    def is_empty(self) -> bool:
        return any(map(operator.gt, self.lo, self.hi))

    @property
    def is_bounded(self) -> bool:
        return all(map(math.isfinite, self.lo)) and all(map(math.isfinite, self.hi)) or self.is_empty

    def intervals(self) -> list[iv.Interval]:
        assert not self.is_empty
        of = iv.Interval.of
        return [of(a, b) for a, b in zip(self.lo, self.hi)]

    def shifted(self, offsets: Sequence[float]) -> "Box":
        """The box moved by constant ``offsets``: the ends of interval arithmetic's
        ``[lo, hi] + [v, v]`` on each axis (rounded outwards as :mod:`sdflang.interval` rounds),
        on plain floats. (Moving by -v gives ``[lo, hi] - [v, v]``: IEEE subtraction is the
        addition of the negated number.)"""
        ulp = iv.ULP_FLOAT  # iv.outward, written out: a box moved per node of a big scene
        lo = []
        hi = []
        for a, b, v in zip(self.lo, self.hi, offsets):
            x = a + v
            lo.append(-INF if x != x else (x - abs(x) * ulp - 1e-300 if -INF < x < INF else x))
            x = b + v
            hi.append(INF if x != x else (x + abs(x) * ulp + 1e-300 if -INF < x < INF else x))
        return Box(tuple(lo), tuple(hi))

    def union(self, other: "Box") -> "Box":
        if self.is_empty:
            return other
        if other.is_empty:
            return self
        return Box(tuple(map(min, self.lo, other.lo)), tuple(map(max, self.hi, other.hi)))

    def intersect(self, other: "Box") -> "Box":
        box = Box(tuple(map(max, self.lo, other.lo)), tuple(map(min, self.hi, other.hi)))
        return Box.empty(self.dim) if box.is_empty else box

    def expand(self, margin: float) -> "Box":
        if self.is_empty:
            return self
        return Box(tuple(v - margin for v in self.lo), tuple(v + margin for v in self.hi))

    def magnitude(self, axis: int) -> float:
        return max(abs(self.lo[axis]), abs(self.hi[axis]))

    def largest_magnitude(self) -> float:
        """The largest |coordinate| of a point of the box (0 when empty)."""
        if self.is_empty:
            return 0.0
        return max(map(abs, self.lo + self.hi))

    def radius_y(self) -> float:
        """The largest distance from the Y axis of a point of the (3D) box."""
        if self.is_empty:
            return 0.0
        return math.hypot(self.magnitude(0), self.magnitude(2))

    def to_json(self):
        if self.is_empty:
            return None
        finite = lambda v: v if math.isfinite(v) else None  # noqa: E731
        return [[finite(v) for v in self.lo], [finite(v) for v in self.hi]]

    def __str__(self) -> str:
        return " x ".join(f"[{a:.3g}, {b:.3g}]" for a, b in zip(self.lo, self.hi))


def union_all(boxes: Sequence[Box], dim: int) -> Box:
    """The smallest box holding every box (what folding :meth:`Box.union` gives, in one pass:
    a union of thousands of shapes)."""
    present = [box for box in boxes if not box.is_empty]
    if len(present) <= 1:
        return present[0] if present else Box.empty(dim)
    return Box(tuple(map(min, *(box.lo for box in present))), tuple(map(max, *(box.hi for box in present))))


def intersect_all(boxes: Sequence[Box], dim: int) -> Box:
    out = Box.everything(dim)
    for box in boxes:
        out = out.intersect(box)
    return out


def widen(box: Box) -> Box:
    """Outward rounding of a computed box (relative 1e-9): float64 errors never make it unsound."""
    lo, hi = box.lo, box.hi
    if len(lo) == 3:  # written out for the common case (a box per node of a 3D scene)
        a, b, c = lo
        d, e, f = hi
        if a > d or b > e or c > f:
            return box
        return Box((a - 1e-9 * (1.0 + abs(a)), b - 1e-9 * (1.0 + abs(b)), c - 1e-9 * (1.0 + abs(c))),
                   (d + 1e-9 * (1.0 + abs(d)), e + 1e-9 * (1.0 + abs(e)), f + 1e-9 * (1.0 + abs(f))))
    if box.is_empty:
        return box
    return Box(tuple([v - 1e-9 * (1.0 + abs(v)) for v in lo]), tuple([v + 1e-9 * (1.0 + abs(v)) for v in hi]))


# --- a node's parameters as intervals ----------------------------------------------------------


def number(node: ShapeNode, name: str) -> iv.Interval:
    return iv.evaluate(node.prepared_argument(name))


def number_hi(node: ShapeNode, name: str) -> float:
    """``hi(number(node, name))``: the largest value of a number parameter (a constant's own)."""
    value = node.prepared_argument(name)
    return float(value.value) if type(value) is Const else float(iv.evaluate(value).hi)


def vector(node: ShapeNode, name: str) -> list[iv.Interval]:
    value = node.prepared_argument(name)
    evaluate, interval = iv.evaluate, iv.Interval
    # A constant component is the point interval [v, v] (what evaluate gives it), without the call.
    return [interval(item.value, item.value) if type(item) is Const else evaluate(item) for item in value.items]


def constant(node: ShapeNode, name: str) -> Optional[float]:
    value = node.prepared_argument(name)
    return value.value if isinstance(value, Const) else None


def constant_vector(node: ShapeNode, name: str) -> Optional[tuple[float, ...]]:
    value = node.prepared_argument(name)
    if type(value) is not Vec:
        return None
    items = value.items
    for item in items:
        if type(item) is not Const:
            return None
    return tuple([item.value for item in items])


def hi(i: iv.Interval) -> float:
    return float(i.hi)


def mag(i: iv.Interval) -> float:
    return float(i.magnitude)


def sup(expr: Optional[Expr]) -> float:
    """An expression's upper bound over all time; inf for None (no bound)."""
    if expr is None:
        return INF
    if isinstance(expr, Const):
        return expr.value
    return hi(iv.evaluate(expr))


# --- boxes mapped by isometries ------------------------------------------------------------------


def reflect(x: list, n: list, a: Optional[list]) -> list:
    """p - 2 ((p - a) . n) n over boxes (n of unit length)."""
    q = x if a is None else [xi - ai for xi, ai in zip(x, a)]
    dot = q[0] * n[0]
    for qi, ni in zip(q[1:], n[1:]):
        dot = dot + qi * ni
    two = iv.point(2.0)
    return [xi - two * dot * ni for xi, ni in zip(x, n)]


def rotate(x: list, i: int, j: int, angle: Expr, direction: int) -> list:
    """The box turned by +angle (direction +1: from the operand to the node) or -angle."""
    c = iv.evaluate(apply("cos", angle))
    s = iv.evaluate(apply("sin", angle))
    u, v = x[i], x[j]
    if direction > 0:
        new_u, new_v = c * u - s * v, s * u + c * v
    else:
        new_u, new_v = c * u + s * v, c * v - s * u
    # Any rotation keeps the distance from the centre of the plane.
    radius = math.hypot(float(u.magnitude), float(v.magnitude))
    disc = iv.Interval.of(-radius, radius)
    new_u = iv.Interval(np.maximum(new_u.lo, disc.lo), np.minimum(new_u.hi, disc.hi))
    new_v = iv.Interval(np.maximum(new_v.lo, disc.lo), np.minimum(new_v.hi, disc.hi))
    out = list(x)
    out[i], out[j] = new_u, new_v
    return out
