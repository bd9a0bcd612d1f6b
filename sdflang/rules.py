"""The analysis rules a catalogue entry declares, each an object that points at its implementation.

Every entry of :mod:`sdflang.catalogue` states five rules in a :class:`Rules`, each a
:class:`Rule`: a :class:`RuleKind` (the implementation, from the vocabulary below), the reason
in one line (printed in ``docs/analysis.md``) and its arguments:

* ``exactness``: the node's class inside and outside (exact, bound, overestimate);
* ``lipschitz``: its Lipschitz bound L (and the factor its own rule adds);
* ``bbox``: a box containing the node's solid (or a band around its surface) at a level c;
* ``anchor``: the region its operands are read in, in their coordinates, given the region the
  node is read in (the analysis of twist and deform depends on it);
* ``symmetry``: the axes i with f(p) = f(p with p_i negated) (repeat's rule reads it);
* ``local`` (optional): a Lipschitz bound that depends on the point, which a local correction
  divides by instead of the global L (twist's, :class:`sdflang.corrections.TwistBound`).

Nothing is inferred from a rule's name: a new primitive that reuses the ``ball`` box states its
own symmetry. :func:`check_entry` runs when an entry is added to the catalogue; a missing rule,
a rule of the wrong slot, an argument naming no parameter, or a rule meant for other operands
(a primitive with an operator's rule) raises :class:`CatalogueError` naming the entry.

Implementations take the analyser (``ctx``: ``solid``, ``band``, ``child_box``,
``corrected_l``, ``deform_region``, ``deform_factor``, ``repeat_factor``), the node and the
slot's inputs; they are plain functions so that an entry's rules can be read next to it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional, Sequence

import numpy as np

from . import interval as iv
from .boxes import (INF, Box, constant, constant_vector, hi, intersect_all, mag, number, number_hi, reflect, rotate,
                    sup, union_all, vector)
from .corrections import TwistBound
from .expr import Const, Expr, apply, to_glsl, uses_time_value

EXACT = "exact"
BOUND = "bound"
OVER = "overestimate"
_RANK = {EXACT: 0, BOUND: 1, OVER: 2}
# Bounds within this of 1 are 1: the margin the interval arithmetic adds for float rounding.
ROUNDING = 1e-8
ONE = Const(1.0)

SLOTS = ("exactness", "lipschitz", "bbox", "anchor", "symmetry")
# Which entries a rule kind is meant for: primitives (no operand), operators of one shape,
# combinators of several, or any.
NO_OPERAND, ONE_OPERAND, SOME_OPERANDS, ANY_OPERANDS = "none", "one", "some", "any"


def worst(*classes: str) -> str:
    return max(classes, key=lambda c: _RANK[c])


class CatalogueError(Exception):
    """A catalogue entry whose analysis rules are missing, unknown or do not fit it."""


@dataclass(frozen=True)
class RuleKind:
    """One kind of rule: its name (in the docs), the slot it fills, its implementation, the
    entries it is meant for (``operands``) and the parameters it reads (``params``, plus the
    rule's arguments when ``args_are_params``)."""

    name: str
    slot: str
    implementation: Callable
    operands: str = ANY_OPERANDS
    params: tuple[str, ...] = ()
    args_are_params: bool = False
    check_args: Optional[Callable[[object, tuple], Optional[str]]] = None

    def __call__(self, reason: str, *args) -> "Rule":
        return Rule(self, reason, tuple(args))


@dataclass(frozen=True)
class Rule:
    rule_kind: RuleKind
    reason: str
    args: tuple = ()

    @property
    def kind(self) -> str:
        return self.rule_kind.name

    @property
    def implementation(self) -> Callable:
        return self.rule_kind.implementation


@dataclass(frozen=True)
class Rules:
    """The five rules of an entry; ``keeps_shape``: whether a positive factor on an operand's
    distance leaves this node's shape unchanged (where a local correction may be placed);
    ``convex``: a primitive whose solid is convex for every value of its parameters (elongate's
    exactness reads it)."""

    exactness: Rule
    lipschitz: Rule
    bbox: Rule
    anchor: Rule
    symmetry: Rule
    keeps_shape: bool = True
    convex: bool = False
    local: Optional[Rule] = None

    def slots(self) -> tuple[tuple[str, Rule], ...]:
        return tuple((slot, getattr(self, slot)) for slot in SLOTS)


def check_entry(entry) -> None:
    """Raise :class:`CatalogueError` (naming the entry) unless its rules are complete and fit it."""
    where = f"catalogue entry '{entry.name}' ({entry.dim}D {entry.kind}, {entry.signature})"
    rules = entry.rules
    if not isinstance(rules, Rules):
        raise CatalogueError(f"{where}: no analysis rules (rules=Rules(exactness=..., lipschitz=..., bbox=..., "
                             f"anchor=..., symmetry=...)), got {rules!r}")
    shapes = [p for p in entry.params if p.is_shape]
    if not shapes:
        operands = NO_OPERAND
    elif entry.kind == "combinator":
        operands = SOME_OPERANDS
    else:
        operands = ONE_OPERAND
    if rules.convex and operands != NO_OPERAND:
        raise CatalogueError(f"{where}: only a primitive is declared convex")
    names = {p.name for p in entry.params} | set(getattr(entry, "prepared_names", ()))
    for slot in SLOTS:
        rule = getattr(rules, slot, None)
        if not isinstance(rule, Rule) or not isinstance(rule.rule_kind, RuleKind):
            raise CatalogueError(f"{where}: its {slot} rule is {rule!r}, not a rule of sdflang.rules "
                                 f"(one of: {', '.join(k.name for k in KINDS if k.slot == slot)})")
        kind = rule.rule_kind
        if kind.slot != slot:
            raise CatalogueError(f"{where}: its {slot} rule '{kind.name}' is a {kind.slot} rule")
        if kind not in KINDS:
            raise CatalogueError(f"{where}: its {slot} rule '{kind.name}' is not one of sdflang.rules.KINDS")
        if kind.operands not in (ANY_OPERANDS, operands):
            raise CatalogueError(f"{where}: its {slot} rule '{kind.name}' is for entries with "
                                 f"{_OPERAND_WORDS[kind.operands]}, and this one has {_OPERAND_WORDS[operands]}")
        read = kind.params + (tuple(rule.args) if kind.args_are_params else ())
        missing = [name for name in read if name not in names]
        if missing:
            raise CatalogueError(f"{where}: its {slot} rule '{kind.name}' reads the parameter(s) "
                                 f"{', '.join(missing)}, which the entry does not have")
        if kind.check_args is not None:
            problem = kind.check_args(entry, rule.args)
            if problem:
                raise CatalogueError(f"{where}: its {slot} rule '{kind.name}': {problem}")
        if not isinstance(rule.reason, str) or len(rule.reason) < 10:
            raise CatalogueError(f"{where}: its {slot} rule '{kind.name}' needs a reason of a few words")
    local = rules.local
    if local is not None:
        if not isinstance(local, Rule) or local.rule_kind not in KINDS or local.rule_kind.slot != "local":
            raise CatalogueError(f"{where}: its local rule is {local!r}, not a local rule of sdflang.rules "
                                 f"(one of: {', '.join(k.name for k in KINDS if k.slot == 'local')})")
        if local.rule_kind.operands not in (ANY_OPERANDS, operands):
            raise CatalogueError(f"{where}: its local rule '{local.kind}' is for entries with "
                                 f"{_OPERAND_WORDS[local.rule_kind.operands]}, and this one has {_OPERAND_WORDS[operands]}")
        if not isinstance(local.reason, str) or len(local.reason) < 10:
            raise CatalogueError(f"{where}: its local rule '{local.kind}' needs a reason of a few words")


_OPERAND_WORDS = {NO_OPERAND: "no shape operand (a primitive)", ONE_OPERAND: "one shape operand",
                  SOME_OPERANDS: "several shape operands (a combinator)"}


def _axes_in_dim(entry, args: tuple) -> Optional[str]:
    if len(args) != 2 or not all(isinstance(a, int) and 0 <= a < entry.dim for a in args) or args[0] == args[1]:
        return f"needs two distinct axes of {entry.dim}D, got {args!r}"
    return None


def _axes_list(entry, args: tuple) -> Optional[str]:
    if not all(isinstance(a, int) and 0 <= a < entry.dim for a in args):
        return f"needs axes of {entry.dim}D, got {args!r}"
    return None


# ==== bounding boxes: f(ctx, node, c, solid, args) -> Box ========================================
#
# solid: a box containing {p : f(p) <= c}; else a box containing {p : |f(p)| <= c}.


def _box_ball(ctx, node, c, solid, args):
    r = number_hi(node, "r") + c
    return Box((-r,) * node.dim, (r,) * node.dim)


def _box_box(ctx, node, c, solid, args):
    h = [hi(i) + c for i in vector(node, "half_size")]
    return Box(tuple(-v for v in h), tuple(h))


def _box_hull(ctx, node, c, solid, args):
    points = [vector(node, name) for name in args if name != "r"]
    grow = c + (number_hi(node, "r") if "r" in args else 0.0)
    lo = tuple(min(float(p[i].lo) for p in points) - grow for i in range(node.dim))
    top = tuple(max(float(p[i].hi) for p in points) + grow for i in range(node.dim))
    return Box(lo, top)


def _box_line(ctx, node, c, solid, args):
    a, b = vector(node, "a"), vector(node, "b")
    lo, top = [], []
    for i in range(node.dim):
        fixed = float(a[i].lo) == float(a[i].hi) == float(b[i].lo) == float(b[i].hi)
        lo.append(float(a[i].lo) - c if fixed else -INF)
        top.append(float(a[i].hi) + c if fixed else INF)
    return Box(tuple(lo), tuple(top))


def _box_plane(ctx, node, c, solid, args):
    n = constant_vector(node, "normal")
    offset = number(node, "offset")
    box = Box.everything(3)
    if n is None:
        return box
    axes = [i for i, v in enumerate(n) if v != 0.0]
    if len(axes) != 1:
        return box
    i = axes[0]
    sign = 1.0 if n[i] > 0 else -1.0
    # sign * p_i <= offset + c (solid); |sign * p_i - offset| <= c (band)
    top = hi(offset) + c
    bottom = float(offset.lo) - c
    lo, up = list(box.lo), list(box.hi)
    if sign > 0:
        up[i] = top
        if not solid:
            lo[i] = bottom
    else:
        lo[i] = -top
        if not solid:
            up[i] = -bottom
    return Box(tuple(lo), tuple(up))


def _box_torus(ctx, node, c, solid, args):
    minor = number_hi(node, "minor") + c
    ring = number_hi(node, "major") + minor
    return Box((-ring, -minor, -ring), (ring, minor, ring))


def _box_cylinder(ctx, node, c, solid, args):
    r = number_hi(node, "r") + c
    return Box((-r, -INF, -r), (r, INF, r))


def _box_capped_cylinder(ctx, node, c, solid, args):
    r = number_hi(node, "r") + c
    h = number_hi(node, "half_height") + c
    return Box((-r, -h, -r), (r, h, r))


def _mapped(ctx, node, c, solid, function: Callable[[list], list]) -> Box:
    inner = ctx.child_box(node, c, solid)
    if inner.is_empty:
        return inner
    return Box.from_intervals(function(inner.intervals()))


def _box_translate(ctx, node, c, solid, args):
    offsets = constant_vector(node, "v")
    if offsets is not None:  # the same ends as the interval sum below, on floats
        inner = ctx.child_box(node, c, solid)
        return inner if inner.is_empty else inner.shifted(offsets)
    v = vector(node, "v")
    return _mapped(ctx, node, c, solid, lambda x: [a + b for a, b in zip(x, v)])


def _box_mirror(ctx, node, c, solid, args):
    n = vector(node, "normal")
    return _mapped(ctx, node, c, solid, lambda x: reflect(x, n, None))


def _box_mirror_line(ctx, node, c, solid, args):
    n, a = vector(node, "normal"), vector(node, "a")
    return _mapped(ctx, node, c, solid, lambda x: reflect(x, n, a))


def _box_scale(ctx, node, c, solid, args):
    # f = |k| f_s(p / k): the level c is the operand's level c / |k|, largest at the least |k| for
    # c > 0 and at the greatest for c <= 0. A k that passes through 0 over time leaves a level
    # c <= 0 bounded: {f <= c} is k times a subset of the operand's {f_s <= c / max |k|}.
    k = number(node, "k")
    magnitudes = (abs(float(k.lo)), abs(float(k.hi)))
    if bool(k.contains_zero()):
        if c > 0:
            return Box.everything(node.dim)
        level = c / max(magnitudes)
    else:
        level = c / (min(magnitudes) if c > 0 else max(magnitudes))
    inner = ctx.child_box(node, level, solid)
    if inner.is_empty:
        return inner
    return Box.from_intervals([x * k for x in inner.intervals()])


def _box_rotate(ctx, node, c, solid, args):
    i, j = args
    angle = node.prepared_argument("angle")
    return _mapped(ctx, node, c, solid, lambda x: rotate(x, i, j, angle, +1))


def _box_repeat(ctx, node, c, solid, args):
    inner = ctx.child_box(node, c, solid)
    return inner if inner.is_empty else Box.everything(node.dim)


def _box_revolve(ctx, node, c, solid, args):
    profile = ctx.child_box(node, c, solid)
    if profile.is_empty:
        return Box.empty(3)
    rho = max(profile.hi[0] + number_hi(node, "offset"), 0.0)
    return Box((-rho, profile.lo[1], -rho), (rho, profile.hi[1], rho))


def _box_extrude(ctx, node, c, solid, args):
    profile = ctx.child_box(node, c, solid)
    if profile.is_empty:
        return Box.empty(3)
    h = number_hi(node, "half_height") + c if args else INF
    return Box((profile.lo[0], profile.lo[1], -h), (profile.hi[0], profile.hi[1], h))


def _box_twist(ctx, node, c, solid, args):
    inner = ctx.child_box(node, c, solid)
    if inner.is_empty:
        return inner
    rho = inner.radius_y()
    return Box((-rho, inner.lo[1], -rho), (rho, inner.hi[1], rho))


def _box_deform(ctx, node, c, solid, args):
    target = ctx.child_box(node, c, solid)
    return ctx.deform_region(node, target).box


def _box_union(ctx, node, c, solid, args):
    return union_all([ctx.child_box(node, c, solid, i) for i in range(len(node.children))], node.dim)


def _box_intersect(ctx, node, c, solid, args):
    solids = intersect_all([ctx.solid(ch, c) for ch in node.children], node.dim)
    if solid:
        return solids
    return solids.intersect(union_all([ctx.band(ch, c) for ch in node.children], node.dim))


def _box_subtract(ctx, node, c, solid, args):
    first = ctx.solid(node.children[0], c)
    if solid:
        return first
    return first.intersect(union_all([ctx.band(ch, c) for ch in node.children], node.dim))


def _blend(node) -> float:
    k = max(number_hi(node, "k"), 0.0)
    return (len(node.children) - 1) * k / 4.0


def _box_smooth_union(ctx, node, c, solid, args):
    e = _blend(node)
    return union_all([ctx.child_box(node, c + e, solid, i) for i in range(len(node.children))], node.dim)


def _box_smooth_intersect(ctx, node, c, solid, args):
    solids = intersect_all([ctx.solid(ch, c) for ch in node.children], node.dim)
    if solid:
        return solids
    e = _blend(node)
    return solids.intersect(union_all([ctx.band(ch, c + e) for ch in node.children], node.dim))


def _box_smooth_subtract(ctx, node, c, solid, args):
    first = ctx.solid(node.children[0], c)
    if solid:
        return first
    e = _blend(node)
    return first.intersect(union_all([ctx.band(ch, c + e) for ch in node.children], node.dim))


def _box_invert(ctx, node, c, solid, args):
    return Box.everything(node.dim) if solid else ctx.band(node.children[0], c)


def _box_inflate(ctx, node, c, solid, args):
    r = number(node, "r")
    if solid:
        return ctx.solid(node.children[0], c + hi(r))
    return ctx.band(node.children[0], c + mag(r))


def _box_onion(ctx, node, c, solid, args):
    return ctx.band(node.children[0], c + number_hi(node, "thickness"))


def varies_over(value) -> str:
    """What a value that is not a constant varies over, for a diagnostic: time, or its params' ranges."""
    return "over time" if uses_time_value(value) else "over the ranges of its params"


def _magnitudes(node, name: str):
    """The largest magnitude over time of a number parameter, or of each component of a vector."""
    value = node.prepared_argument(name)
    if hasattr(value, "items"):
        return tuple(mag(i) for i in vector(node, name))
    return mag(number(node, name))


def _box_formula(ctx, node, c, solid, args):
    """A primitive's box from its parameters' largest magnitudes: args are (names, function of c
    and those magnitudes giving (lo, hi)); for an exact field it is the shape's box grown by c."""
    names, function = args
    lo, top = function(c, *(_magnitudes(node, name) for name in names))
    return Box(tuple(float(v) for v in lo), tuple(float(v) for v in top))


def _formula_box_args(entry, args: tuple) -> Optional[str]:
    if len(args) != 2 or not isinstance(args[0], tuple) or not callable(args[1]):
        return f"needs (parameter names, function), got {args!r}"
    names = {p.name for p in entry.params} | set(getattr(entry, "prepared_names", ()))
    missing = [n for n in args[0] if n not in names]
    return f"reads the parameter(s) {', '.join(missing)}, which the entry does not have" if missing else None


# ==== anchors: f(ctx, node, anchor, args) -> the operands' anchor box ============================


def _bounded(mapping: Callable) -> Callable:
    """An anchor mapping of bounded, non-empty boxes: empty stays empty, unbounded is everything."""

    def anchor(ctx, node, box: Box, args):
        if box.is_empty:
            return box
        if not box.is_bounded:
            return Box.everything(node.children[0].dim)
        return mapping(ctx, node, box, box.intervals(), args)

    anchor.__doc__ = mapping.__doc__
    return anchor


def _anchor_none(ctx, node, box, args):
    return None


def _anchor_same(ctx, node, box, args):
    return box


def _anchor_translate(ctx, node, box, args):
    if box.is_empty:
        return box
    if not box.is_bounded:
        return Box.everything(node.children[0].dim)
    offsets = constant_vector(node, "v")
    if offsets is not None:  # the same ends as the interval difference below, on floats
        return box.shifted([-v for v in offsets])
    return Box.from_intervals([a - b for a, b in zip(box.intervals(), vector(node, "v"))])


@_bounded
def _anchor_mirror(ctx, node, box, x, args):
    return Box.from_intervals(reflect(x, vector(node, "normal"), None))


@_bounded
def _anchor_mirror_line(ctx, node, box, x, args):
    return Box.from_intervals(reflect(x, vector(node, "normal"), vector(node, "a")))


@_bounded
def _anchor_scale(ctx, node, box, x, args):
    k = number(node, "k")
    return Box.from_intervals([a / k for a in x])


@_bounded
def _anchor_rotate(ctx, node, box, x, args):
    i, j = args
    return Box.from_intervals(rotate(x, i, j, node.prepared_argument("angle"), -1))


@_bounded
def _anchor_repeat(ctx, node, box, x, args):
    period = vector(node, "period")
    return Box(tuple(-hi(p) / 2 for p in period), tuple(hi(p) / 2 for p in period))


@_bounded
def _anchor_revolve(ctx, node, box, x, args):
    rho = iv.Interval.of(0.0, math.hypot(box.magnitude(0), box.magnitude(2)))
    return Box.from_intervals([rho - number(node, "offset"), x[1]])


@_bounded
def _anchor_extrude(ctx, node, box, x, args):
    return Box.from_intervals(x[:2])


@_bounded
def _anchor_twist(ctx, node, box, x, args):
    rho = box.radius_y()
    return Box((-rho, box.lo[1], -rho), (rho, box.hi[1], rho))


@_bounded
def _anchor_deform(ctx, node, box, x, args):
    values = [iv.evaluate(item, x) for item in node.prepared_argument("map").items]
    return Box.from_intervals(values)


# ==== exactness: f(ctx, node, children, args) -> (inside, outside) ===============================


def _exact(ctx, node, children, args):
    return EXACT, EXACT


def _exact_torus(ctx, node, children, args):
    # Outside, length(q) - minor is the distance to the tube around the centre circle for any
    # radii. Inside it is minor minus the distance to that circle, which is the depth only when
    # the tube does not reach past the Y axis (minor <= major): a bound otherwise (at the origin of
    # torus(0.1, 0.3) it is 0.2 against a depth of 0.283).
    if number_hi(node, "minor") <= float(number(node, "major").lo):
        return EXACT, EXACT
    return BOUND, EXACT


def _bound_by_formula(ctx, node, children, args):
    return BOUND, BOUND


def _exact_outside(ctx, node, children, args):
    return BOUND, EXACT


def reach_of_arc(radius: float, angle_lo: float, angle_hi: float) -> float:
    """The smallest reach (distance from the curve to the points with two nearest curve points)
    of a circular arc of the given radius whose half-angle a lies in [angle_lo, angle_hi] (within
    [0, pi]): r for a <= pi/2 (the centre) or a = pi (a full circle); r sin(a) between (the points
    of the ray opposite the arc's middle are nearest to both ends, the closest at r sin(a))."""
    if angle_lo >= math.pi or angle_hi <= math.pi / 2:
        return radius
    if angle_hi >= math.pi:
        return 0.0
    return radius * math.sin(angle_hi)


def _exact_arc(ctx, node, children, args):
    # The distance to a curve minus t is exact outside the tube for any curve; inside it is the depth
    # only while t is at most the curve's reach (beyond, the tube overlaps itself: a bound).
    radius, angle, thickness = args
    r = number(node, radius)
    a = number(node, angle)
    a_lo, a_hi = min(max(float(a.lo), 0.0), math.pi), min(max(float(a.hi), 0.0), math.pi)
    reach = reach_of_arc(float(r.lo), a_lo, a_hi) if math.isfinite(float(r.lo)) else 0.0
    if number_hi(node, thickness) <= reach:
        return EXACT, EXACT
    return BOUND, EXACT


def _keep(ctx, node, children, args):
    return children[0].inside, children[0].outside


def _exact_union(ctx, node, children, args):
    if len(children) == 1:
        return _keep(ctx, node, children, args)
    return worst(BOUND, *(c.inside for c in children)), worst(*(c.outside for c in children))


def _exact_intersect(ctx, node, children, args):
    if len(children) == 1:
        return _keep(ctx, node, children, args)
    return worst(*(c.inside for c in children)), worst(BOUND, *(c.outside for c in children))


def _exact_subtract(ctx, node, children, args):
    # a minus b = intersect(a, invert(b)): b's outside class counts inside.
    first, rest = children[0], children[1:]
    inside = worst(first.inside, *(c.outside for c in rest))
    return inside, worst(BOUND, first.outside, *(c.inside for c in rest))


def _exact_smooth(ctx, node, children, args):
    if len(children) == 1:
        return _keep(ctx, node, children, args)
    both = worst(BOUND, *(c.inside for c in children), *(c.outside for c in children))
    return both, both


def _exact_invert(ctx, node, children, args):
    return children[0].outside, children[0].inside


def _exact_inflate(ctx, node, children, args):
    child = children[0]
    r = number(node, "r")
    both = worst(BOUND, child.inside, child.outside)
    if float(r.lo) > 0.0:
        return both, child.outside
    if float(r.hi) < 0.0:
        return child.inside, both
    if float(r.lo) == float(r.hi) == 0.0:
        return child.inside, child.outside
    return both, both


def _exact_onion(ctx, node, children, args):
    child = children[0]
    both = worst(child.inside, child.outside)
    return worst(BOUND, both), both


def _exact_revolve(ctx, node, children, args):
    child = children[0]
    profile = ctx.band(node.children[0], 0.0)
    crosses = profile.is_empty is False and profile.lo[0] + float(number(node, "offset").lo) < 0.0
    if crosses:
        return worst(BOUND, child.inside), worst(BOUND, child.outside)
    return child.inside, child.outside


def _exact_twist(ctx, node, children, args):
    k = number(node, "k")
    if float(k.lo) == float(k.hi) == 0.0:
        return _keep(ctx, node, children, args)
    return OVER, OVER


def _exact_deform(ctx, node, children, args):
    top = sup(ctx.deform_factor(node)[0])
    if top <= 1.0 + ROUNDING:
        return worst(BOUND, children[0].inside), worst(BOUND, children[0].outside)
    return OVER, OVER


def _exact_repeat(ctx, node, children, args):
    factor, _ = ctx.repeat_factor(node, children[0], None)
    if factor == 1.0:
        return _keep(ctx, node, children, args)
    return OVER, OVER


# ==== Lipschitz: f(ctx, node, children, anchor, args) -> (L, L with corrected operands, own factor,
# explanation) =====================================================================================


def _largest(items: Sequence[Optional[Expr]]) -> Optional[Expr]:
    if len(items) == 1:  # an operator of one operand (translate, rotate, ...): its L as it is
        item = items[0]
        return item if item is None or type(item) is Const else bounded_over_time(item)
    if any(i is None for i in items):
        return None
    if all(type(i) is Const for i in items):
        # apply("max", ...) folded in turn, on the floats (a union of thousands of shapes).
        top = items[0].value
        for item in items[1:]:
            value = item.value
            top = top if top > value else value
        if math.isfinite(top):
            return Const(top)
    out = items[0]
    for item in items[1:]:
        out = apply("max", out, item)
    return bounded_over_time(out)


def bounded_over_time(expr: Optional[Expr]) -> Optional[Expr]:
    """A constant L where the expression's bound over all time is finite, else the expression."""
    if expr is None or isinstance(expr, Const):
        return expr
    top = sup(expr)
    return Const(top) if math.isfinite(top) else expr


def _times(a: Optional[Expr], b: Optional[Expr]) -> Optional[Expr]:
    if a is None or b is None:
        return None
    return bounded_over_time(apply("*", a, b))


def _lipschitz_one(ctx, node, children, anchor, args):
    return ONE, ONE, None, ""


def _lipschitz_largest(ctx, node, children, anchor, args):
    if len(children) == 1:  # an operator of one operand: its L as it is (what _largest gives)
        raw, corrected = children[0].lipschitz_expr, ctx.corrected_l[id(children[0].node)]
        return (raw if raw is None or type(raw) is Const else bounded_over_time(raw),
                corrected if corrected is None or type(corrected) is Const else bounded_over_time(corrected), None, "")
    raw = [c.lipschitz_expr for c in children]
    corrected = [ctx.corrected_l[id(c.node)] for c in children]
    return _largest(raw), _largest(corrected), None, ""


def _with_factor(ctx, children, factor: Optional[Expr], explanation: str):
    raw = children[0].lipschitz_expr
    corrected = ctx.corrected_l[id(children[0].node)]
    if isinstance(factor, Const) and factor.value <= 1.0 + ROUNDING:
        # No overestimate from this node's own rule (k = 0, a contracting map, ...).
        return raw, corrected, None, ""
    return _times(raw, factor), _times(corrected, factor), factor, explanation


def sigma_shear(s: float) -> float:
    """The largest singular value of the shear [[1, 0], [s, 1]]: (s + sqrt(4 + s^2)) / 2."""
    return (s + math.sqrt(4.0 + s * s)) / 2.0


def _twist_radius(ctx, node, anchor) -> float:
    """The surface of the twist lies within the operand's radius (turning about Y keeps it)."""
    region = ctx.band(node.children[0], 0.0)
    if anchor is not None:
        region = region.union(anchor)
    return region.radius_y()


def _lipschitz_twist(ctx, node, children, anchor, args):
    radius = _twist_radius(ctx, node, anchor)
    k_expr = node.prepared_argument("k")
    k = mag(number(node, "k"))
    if not math.isfinite(radius):
        return _with_factor(ctx, children, None, "twist: its shape reaches infinitely far from the Y axis, "
                                                 "so no Lipschitz bound exists")
    if math.isfinite(k):
        value = sigma_shear(k * radius)
        shown = f"k={k:g}" if isinstance(k_expr, Const) else f"k up to {k:g} {varies_over(k_expr)}"
        return _with_factor(ctx, children, Const(value),
                            f"twist({shown}) can overestimate distances by up to {value:.3g}x "
                            f"(Lipschitz bound over its radius {radius:.2g})")
    # k unbounded over time: the bound at the current k, computed at run time.
    kr = apply("*", apply("abs", k_expr), Const(radius))
    value = apply("/", apply("+", kr, apply("sqrt", apply("+", Const(4.0), apply("*", kr, kr)))), Const(2.0))
    return _with_factor(ctx, children, value,
                        f"twist(k={to_glsl(k_expr, time='time')}): k is unbounded over time; it can overestimate "
                        f"distances by (kR + sqrt(4 + (kR)^2))/2 with R = {radius:.2g}, computed at run time")


# ==== local Lipschitz bounds: f(ctx, node, children, anchor, args) -> bound or None ===============


def _local_twist(ctx, node, children, anchor, args):
    """The twist's bound at the point's radius (:class:`sdflang.corrections.TwistBound`), where its
    operand's field as corrected is a bound (L <= 1) and its surface's radius is finite."""
    operand = ctx.corrected_l[id(children[0].node)]
    if not (isinstance(operand, Const) and operand.value <= 1.0 + ROUNDING):
        return None
    radius = _twist_radius(ctx, node, anchor)
    if not math.isfinite(radius):
        return None
    return TwistBound(node.prepared_argument("k"), radius)


def _lipschitz_deform(ctx, node, children, anchor, args):
    factor, explanation = ctx.deform_factor(node, anchor)
    return _with_factor(ctx, children, factor, explanation)


def _lipschitz_repeat(ctx, node, children, anchor, args):
    value, explanation = ctx.repeat_factor(node, children[0], anchor)
    return _with_factor(ctx, children, None if value is None else Const(value), explanation)


# ==== symmetry: f(ctx, node, children, args) -> axes i with f(p) = f(p, p_i negated) =============


def _symmetric_axes(ctx, node, children, args):
    """The axes listed (every axis when none are): the shape is mirror-symmetric in them by its formula."""
    return frozenset(args) if args else frozenset(range(node.dim))


def _no_symmetry(ctx, node, children, args):
    return frozenset()


def _symmetric_points(ctx, node, children, args):
    """Axes in which mirroring the constant points (the args) gives the same set of points."""
    points = [constant_vector(node, name) for name in args]
    if any(p is None for p in points):
        return frozenset()
    out = set()
    for i in range(node.dim):
        mirrored = [tuple(-v if k == i else v for k, v in enumerate(p)) for p in points]
        if sorted(mirrored) == sorted(points):
            out.add(i)
    return frozenset(out)


def _symmetric_curve(ctx, node, children, args):
    """Axes in which mirroring a Bezier curve's control point keeps it and keeps or swaps its ends."""
    a, b, c = (constant_vector(node, name) for name in ("a", "b", "c"))
    if a is None or b is None or c is None:
        return frozenset()

    def mirrored(p, i):
        return tuple(-v if k == i else v for k, v in enumerate(p))

    return frozenset(i for i in range(node.dim)
                     if mirrored(b, i) == b and sorted([mirrored(a, i), mirrored(c, i)]) == sorted([a, c]))


def _on_line(point, a, b) -> bool:
    p, a, b = (np.asarray(v, dtype=np.float64) for v in (point, a, b))
    d = b - a
    t = np.dot(p - a, d) / np.dot(d, d)
    return float(np.linalg.norm(p - a - t * d)) <= 1e-12 * (1.0 + float(np.linalg.norm(p)))


def _symmetric_line(ctx, node, children, args):
    points = [constant_vector(node, name) for name in ("a", "b")]
    if any(p is None for p in points):
        return frozenset()
    out = set()
    for i in range(node.dim):
        mirrored = [tuple(-v if k == i else v for k, v in enumerate(p)) for p in points]
        if all(_on_line(m, points[0], points[1]) for m in mirrored):
            out.add(i)
    return frozenset(out)


def _symmetric_plane(ctx, node, children, args):
    n = constant_vector(node, "normal")
    return frozenset(i for i in range(3) if n is not None and n[i] == 0.0)


def _symmetry_common(ctx, node, children, args):
    out = frozenset(range(node.dim))
    for child in children:
        out = out & child.symmetric
    return out


def _symmetry_keep(ctx, node, children, args):
    return children[0].symmetric


def _symmetry_translate(ctx, node, children, args):
    symmetric = children[0].symmetric
    if not symmetric:
        return symmetric
    v = constant_vector(node, "v")
    return frozenset(i for i in symmetric if v is not None and v[i] == 0.0)


def _symmetry_mirror(ctx, node, children, args):
    return _mirrored(node, children, constant_vector(node, "normal"), (0.0,) * node.dim)


def _symmetry_mirror_line(ctx, node, children, args):
    return _mirrored(node, children, constant_vector(node, "normal"), constant_vector(node, "a"))


def _mirrored(node, children, n, a) -> frozenset:
    if n is None or a is None:
        return frozenset()
    return frozenset(i for i in children[0].symmetric if n[i] == 0.0 or (abs(n[i]) == 1.0 and a[i] == 0.0))


# A rotation counts as a multiple of a quarter turn when its cosine and sine are within this of
# the quarter turn's (0 or +-1): tested on cos and sin of the angle, never on the angle itself,
# whose float64 value at 1e17 rad says nothing about where it points.
QUARTER_TOLERANCE = 1e-12


def quarter_turns(angle: Optional[float]) -> Optional[int]:
    """The number of quarter turns (0..3) the angle is, judged by its cos and sin; None if none."""
    if angle is None or not math.isfinite(angle):
        return None
    c, s = math.cos(angle), math.sin(angle)
    for turns, (qc, qs) in enumerate(((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))):
        if abs(c - qc) <= QUARTER_TOLERANCE and abs(s - qs) <= QUARTER_TOLERANCE:
            return turns
    return None


def _symmetry_rotate(ctx, node, children, args):
    i, j = args
    inner = children[0].symmetric
    others = frozenset(k for k in inner if k not in (i, j))
    turns = quarter_turns(constant(node, "angle"))
    if turns is None:
        return others
    if turns % 2 == 0:
        return others | frozenset(k for k in inner if k in (i, j))
    swapped = {i: j, j: i}
    return others | frozenset(k for k in (i, j) if swapped[k] in inner)


def _symmetry_revolve(ctx, node, children, args):
    return frozenset({0, 2}) | (frozenset({1}) if 1 in children[0].symmetric else frozenset())


def _symmetry_extrude(ctx, node, children, args):
    return frozenset({2}) | frozenset(k for k in children[0].symmetric if k in (0, 1))


# ==== issue 17's operators: non-uniform scale, elongate, folds, finite and polar repetition ========


def _scale_vector_factor(node) -> float:
    """The smallest scale factor over time (the distance is multiplied by it)."""
    return min(float(i.lo) for i in vector(node, "factors"))


def _box_scale_vector(ctx, node, c, solid, args):
    # f = m f_s(p / k), m = min |k| (here the smallest factor: none below 0 over time, else no box):
    # f <= c is f_s <= c / m at p / k.
    m = _scale_vector_factor(node)
    if not m > 0.0:
        return Box.everything(node.dim)
    inner = ctx.child_box(node, c / m, solid)
    if inner.is_empty:
        return inner
    return Box.from_intervals([x * k for x, k in zip(inner.intervals(), vector(node, "factors"))])


@_bounded
def _anchor_scale_vector(ctx, node, box, x, args):
    return Box.from_intervals([a / k for a, k in zip(x, vector(node, "factors"))])


def _exact_scale_vector(ctx, node, children, args):
    k = constant_vector(node, "factors")
    if k is not None and len(set(k)) == 1:
        return _keep(ctx, node, children, args)
    child = children[0]
    return worst(BOUND, child.inside), worst(BOUND, child.outside)


def _exact_elongate(ctx, node, children, args):
    # q = p - clamp(p, -h, h) is 1-Lipschitz, so f(q) never exceeds the distance on either side.
    # Outside it is the distance when the operand is a convex primitive symmetric in every pulled
    # axis: its nearest point s to q has s_i = 0 where q_i = 0 (a unique nearest point, mirrored
    # into itself) and the sign of q_i elsewhere, so s moved back by +-h_i lies on the elongated
    # shape at |q - s| from p. Inside it is only a bound (rect((0.1, 0.3)) pulled by 0.1 along X
    # is 0.2 deep at its centre, f says 0.1).
    pulled = [i for i, v in enumerate(vector(node, "h")) if not float(v.lo) == float(v.hi) == 0.0]
    child = children[0]
    if not pulled:
        return _keep(ctx, node, children, args)
    entry = getattr(node.children[0], "entry", None)
    convex = entry is not None and entry.rules.convex
    if convex and all(i in child.symmetric for i in pulled):
        return worst(BOUND, child.inside), child.outside
    return worst(BOUND, child.inside), worst(BOUND, child.outside)


def _box_elongate(ctx, node, c, solid, args):
    inner = ctx.child_box(node, c, solid)
    if inner.is_empty:
        return inner
    h = [mag(i) for i in vector(node, "h")]
    return Box(tuple(lo - e for lo, e in zip(inner.lo, h)), tuple(top + e for top, e in zip(inner.hi, h)))


@_bounded
def _anchor_elongate(ctx, node, box, x, args):
    # p - clamp(p, -h, h) is non-decreasing in each coordinate: the region's ends mapped.
    h = [hi(i) for i in vector(node, "h")]
    lo = [v - min(max(v, -e), e) for v, e in zip(box.lo, h)]
    top = [v - min(max(v, -e), e) for v, e in zip(box.hi, h)]
    return Box(tuple(lo), tuple(top))


def _fold_axis(args) -> int:
    return args[0]


def _exact_fold(ctx, node, children, args):
    # The operand's part at p_i >= 0 and its mirror image: for a point with p_i >= 0 the nearest
    # point of the union is the operand's when the operand lies in p_i >= 0 (outside; inside
    # too when it does not touch the mirror plane, where the two halves would merge); an operand
    # crossing the plane is read where it is cut off: a bound.
    i = _fold_axis(args)
    child = children[0]
    solid = ctx.solid(node.children[0], 0.0)
    if solid.is_empty:
        return worst(BOUND, child.inside), worst(BOUND, child.outside)
    low = solid.lo[i]
    inside = child.inside if low > 0.0 else worst(BOUND, child.inside)
    outside = child.outside if low >= 0.0 else worst(BOUND, child.outside)
    return inside, outside


def _box_fold(ctx, node, c, solid, args):
    i = _fold_axis(args)
    inner = ctx.child_box(node, c, solid)
    if inner.is_empty or inner.hi[i] < 0.0:
        return Box.empty(node.dim)
    lo, top = list(inner.lo), list(inner.hi)
    lo[i], top[i] = -inner.hi[i], inner.hi[i]
    return Box(tuple(lo), tuple(top))


@_bounded
def _anchor_fold(ctx, node, box, x, args):
    i = _fold_axis(args)
    lo, top = list(box.lo), list(box.hi)
    lo[i], top[i] = (0.0 if box.lo[i] <= 0.0 <= box.hi[i] else min(abs(box.lo[i]), abs(box.hi[i]))), box.magnitude(i)
    return Box(tuple(lo), tuple(top))


def _symmetry_fold(ctx, node, children, args):
    return children[0].symmetric | frozenset({_fold_axis(args)})


def _finite_extent(node) -> list[float]:
    """Per axis, how far the outermost copies' centres are from the origin: period (n - 1) / 2."""
    return [hi(c) * (hi(n) - 1.0) / 2.0 for c, n in zip(vector(node, "period"), vector(node, "count"))]


def _box_finite_repeat(ctx, node, c, solid, args):
    inner = ctx.child_box(node, c, solid)
    if inner.is_empty:
        return inner
    reach = _finite_extent(node)
    return Box(tuple(lo - r for lo, r in zip(inner.lo, reach)), tuple(top + r for top, r in zip(inner.hi, reach)))


@_bounded
def _anchor_finite_repeat(ctx, node, box, x, args):
    # Inside the array the point is folded into the central cell (|q| <= period / 2); beyond its
    # ends it keeps its offset from the outermost copy, at least period (count - 1) / 2 from the
    # origin: q = p - r at the high end (q <= hi - r), q = p + r at the low end (q >= lo + r).
    period, count = vector(node, "period"), vector(node, "count")
    least = [float(p.lo) * (float(n.lo) - 1.0) / 2.0 for p, n in zip(period, count)]
    lo = [min(-hi(p) / 2, v + r) for p, v, r in zip(period, box.lo, least)]
    top = [max(hi(p) / 2, v - r) for p, v, r in zip(period, box.hi, least)]
    return Box(tuple(lo), tuple(top))


def _polar_axes(node) -> tuple[int, int]:
    """The plane of a polar repetition: (the sector's middle axis, the other in-plane axis)."""
    return (0, 1) if node.dim == 2 else (0, 2)


def polar_fit(ctx, node, child) -> tuple[bool, bool]:
    """(symmetric, fits): whether the operand is mirror-symmetric about its sector's middle line
    (+X), and whether its box lies inside its sector (angles within pi / n of +X)."""
    middle, other = _polar_axes(node)
    n = constant(node, "n")
    symmetric = other in child.symmetric
    box = ctx.band(node.children[0], 0.0).union(ctx.solid(node.children[0], 0.0))
    if box.is_empty:
        return symmetric, True
    if n is None or not box.is_bounded:
        return symmetric, False
    low, wide = box.lo[middle], box.magnitude(other)
    if n <= 1.0:
        return symmetric, True
    if n <= 2.0:
        return symmetric, low > 0.0
    return symmetric, low > 0.0 and wide < low * math.tan(math.pi / n)


def _exact_polar(ctx, node, children, args):
    # Symmetric about its sector's middle and inside its sector: the union of the copies is
    # dihedral, and a point's nearest surface point lies in its own half sector, on its own copy.
    if constant(node, "n") == 1.0:
        return _keep(ctx, node, children, args)
    child = children[0]
    symmetric, fits = polar_fit(ctx, node, child)
    if symmetric and fits:
        return _keep(ctx, node, children, args)
    if symmetric:
        return worst(BOUND, child.inside), worst(BOUND, child.outside)
    return OVER, OVER


def _lipschitz_polar(ctx, node, children, anchor, args):
    if constant(node, "n") == 1.0 or polar_fit(ctx, node, children[0])[0]:
        return _with_factor(ctx, children, ONE, "")
    return _with_factor(ctx, children, None, "repeat_polar: the shape is not mirror-symmetric about its sector's "
                                              "middle line, so its distance jumps at the sector edges; "
                                              "no Lipschitz bound exists")


def _radius_in_plane(box: Box, node) -> float:
    middle, other = _polar_axes(node)
    return math.hypot(box.magnitude(middle), box.magnitude(other))


def _box_polar(ctx, node, c, solid, args):
    inner = ctx.child_box(node, c, solid)
    if inner.is_empty:
        return inner
    rho = _radius_in_plane(inner, node)
    lo, top = list(inner.lo), list(inner.hi)
    for axis in _polar_axes(node):
        lo[axis], top[axis] = -rho, rho
    return Box(tuple(lo), tuple(top))


@_bounded
def _anchor_polar(ctx, node, box, x, args):
    rho = _radius_in_plane(box, node)
    lo, top = list(box.lo), list(box.hi)
    for axis in _polar_axes(node):
        lo[axis], top[axis] = -rho, rho
    return Box(tuple(lo), tuple(top))


def _symmetry_polar(ctx, node, children, args):
    middle, other = _polar_axes(node)
    inner = children[0].symmetric
    out = frozenset(k for k in inner if k not in (middle, other))
    n = constant(node, "n")
    if n == 1.0:
        return inner
    if other in inner:
        out |= frozenset({other})
        if n is not None and n % 2 == 0:
            out |= frozenset({middle})
    return out


def sigma_bend(s: float) -> float:
    """The largest singular value of [[1 + s, 0], [s, 1]]: the bend's Jacobian R(-kx) [[1 - k y, 0],
    [k x, 1]] at its largest over |x|, |y| <= R, s = |k| R (the value grows with |1 - k y| and |k x|)."""
    a, b = 1.0 + s, s
    total = a * a + b * b + 1.0
    return math.sqrt((total + math.sqrt(max(total * total - 4.0 * a * a, 0.0))) / 2.0)


def _lipschitz_bend(ctx, node, children, anchor, args):
    # The bent surface keeps its distance from the Z axis: it lies within the operand's radius R.
    region = ctx.band(node.children[0], 0.0)
    if anchor is not None:
        region = region.union(anchor)
    radius = math.hypot(region.magnitude(0), region.magnitude(1)) if not region.is_empty else 0.0
    k = mag(number(node, "k"))
    if not (math.isfinite(radius) and math.isfinite(k)):
        return _with_factor(ctx, children, None, "bend: its shape reaches infinitely far from the Z axis, or k is "
                                                 "unbounded over time, so no Lipschitz bound exists")
    value = sigma_bend(k * radius)
    k_expr = node.prepared_argument("k")
    shown = f"k={k:g}" if isinstance(k_expr, Const) else f"k up to {k:g} {varies_over(k_expr)}"
    return _with_factor(ctx, children, Const(value), f"bend({shown}) can overestimate distances by up to {value:.3g}x "
                                                     f"(Lipschitz bound over its radius {radius:.2g})")


def _box_bend(ctx, node, c, solid, args):
    inner = ctx.child_box(node, c, solid)
    if inner.is_empty:
        return inner
    rho = math.hypot(inner.magnitude(0), inner.magnitude(1))
    return Box((-rho, -rho, inner.lo[2]), (rho, rho, inner.hi[2]))


@_bounded
def _anchor_bend(ctx, node, box, x, args):
    rho = math.hypot(box.magnitude(0), box.magnitude(1))
    return Box((-rho, -rho, box.lo[2]), (rho, rho, box.hi[2]))


# ==== the vocabulary ==============================================================================

K = RuleKind

# exactness
EXACT_BY_FORMULA = K("exact", "exactness", _exact, NO_OPERAND)
EXACT_TORUS = K("torus", "exactness", _exact_torus, NO_OPERAND, ("major", "minor"))
KEEP_CLASS = K("keep", "exactness", _keep, ONE_OPERAND)
BOUND_BY_FORMULA = K("bound", "exactness", _bound_by_formula, NO_OPERAND)
EXACT_OUTSIDE = K("exact_outside", "exactness", _exact_outside, NO_OPERAND)
ARC_CLASS = K("arc", "exactness", _exact_arc, NO_OPERAND, args_are_params=True)
UNION_CLASS = K("union", "exactness", _exact_union, SOME_OPERANDS)
INTERSECT_CLASS = K("intersect", "exactness", _exact_intersect, SOME_OPERANDS)
SUBTRACT_CLASS = K("subtract", "exactness", _exact_subtract, SOME_OPERANDS)
SMOOTH_CLASS = K("smooth", "exactness", _exact_smooth, SOME_OPERANDS, ("k",))
INVERT_CLASS = K("invert", "exactness", _exact_invert, ONE_OPERAND)
INFLATE_CLASS = K("inflate", "exactness", _exact_inflate, ONE_OPERAND, ("r",))
ONION_CLASS = K("onion", "exactness", _exact_onion, ONE_OPERAND, ("thickness",))
REVOLVE_CLASS = K("revolve", "exactness", _exact_revolve, ONE_OPERAND, ("offset",))
TWIST_CLASS = K("twist", "exactness", _exact_twist, ONE_OPERAND, ("k",))
DEFORM_CLASS = K("deform", "exactness", _exact_deform, ONE_OPERAND, ("map",))
REPEAT_CLASS = K("repeat", "exactness", _exact_repeat, ONE_OPERAND, ("period",))

# Lipschitz
ONE_LIPSCHITZ = K("one", "lipschitz", _lipschitz_one, NO_OPERAND)
KEEP_LIPSCHITZ = K("keep", "lipschitz", _lipschitz_largest, ONE_OPERAND)
LARGEST_LIPSCHITZ = K("max", "lipschitz", _lipschitz_largest, SOME_OPERANDS)
TWIST_LIPSCHITZ = K("twist", "lipschitz", _lipschitz_twist, ONE_OPERAND, ("k",))
DEFORM_LIPSCHITZ = K("deform", "lipschitz", _lipschitz_deform, ONE_OPERAND, ("map",))
REPEAT_LIPSCHITZ = K("repeat", "lipschitz", _lipschitz_repeat, ONE_OPERAND, ("period",))

# local Lipschitz bounds
TWIST_LOCAL = K("twist", "local", _local_twist, ONE_OPERAND, ("k",))

# bounding boxes
BALL_BOX = K("ball", "bbox", _box_ball, NO_OPERAND, ("r",))
BOX_BOX = K("box", "bbox", _box_box, NO_OPERAND, ("half_size",))
HULL_BOX = K("hull", "bbox", _box_hull, NO_OPERAND, args_are_params=True)
LINE_BOX = K("line", "bbox", _box_line, NO_OPERAND, ("a", "b"))
PLANE_BOX = K("plane", "bbox", _box_plane, NO_OPERAND, ("normal", "offset"))
TORUS_BOX = K("torus", "bbox", _box_torus, NO_OPERAND, ("major", "minor"))
CYLINDER_BOX = K("cylinder", "bbox", _box_cylinder, NO_OPERAND, ("r",))
CAPPED_CYLINDER_BOX = K("capped_cylinder", "bbox", _box_capped_cylinder, NO_OPERAND, ("r", "half_height"))
FORMULA_BOX = K("formula", "bbox", _box_formula, NO_OPERAND, check_args=_formula_box_args)
TRANSLATE_BOX = K("translate", "bbox", _box_translate, ONE_OPERAND, ("v",))
MIRROR_BOX = K("mirror", "bbox", _box_mirror, ONE_OPERAND, ("normal",))
MIRROR_LINE_BOX = K("mirror_line", "bbox", _box_mirror_line, ONE_OPERAND, ("normal", "a"))
SCALE_BOX = K("scale", "bbox", _box_scale, ONE_OPERAND, ("k",))
ROTATE_BOX = K("rotate", "bbox", _box_rotate, ONE_OPERAND, ("angle",), check_args=_axes_in_dim)
REPEAT_BOX = K("repeat", "bbox", _box_repeat, ONE_OPERAND)
REVOLVE_BOX = K("revolve", "bbox", _box_revolve, ONE_OPERAND, ("offset",))
EXTRUDE_BOX = K("extrude", "bbox", _box_extrude, ONE_OPERAND, args_are_params=True)
TWIST_BOX = K("twist", "bbox", _box_twist, ONE_OPERAND)
DEFORM_BOX = K("deform", "bbox", _box_deform, ONE_OPERAND, ("map",))
UNION_BOX = K("union", "bbox", _box_union, SOME_OPERANDS)
INTERSECT_BOX = K("intersect", "bbox", _box_intersect, SOME_OPERANDS)
SUBTRACT_BOX = K("subtract", "bbox", _box_subtract, SOME_OPERANDS)
SMOOTH_UNION_BOX = K("smooth_union", "bbox", _box_smooth_union, SOME_OPERANDS, ("k",))
SMOOTH_INTERSECT_BOX = K("smooth_intersect", "bbox", _box_smooth_intersect, SOME_OPERANDS, ("k",))
SMOOTH_SUBTRACT_BOX = K("smooth_subtract", "bbox", _box_smooth_subtract, SOME_OPERANDS, ("k",))
INVERT_BOX = K("invert", "bbox", _box_invert, ONE_OPERAND)
INFLATE_BOX = K("inflate", "bbox", _box_inflate, ONE_OPERAND, ("r",))
ONION_BOX = K("onion", "bbox", _box_onion, ONE_OPERAND, ("thickness",))

# anchors
NO_ANCHOR = K("none", "anchor", _anchor_none, NO_OPERAND)
SAME_ANCHOR = K("same", "anchor", _anchor_same)
TRANSLATE_ANCHOR = K("translate", "anchor", _anchor_translate, ONE_OPERAND, ("v",))
MIRROR_ANCHOR = K("mirror", "anchor", _anchor_mirror, ONE_OPERAND, ("normal",))
MIRROR_LINE_ANCHOR = K("mirror_line", "anchor", _anchor_mirror_line, ONE_OPERAND, ("normal", "a"))
SCALE_ANCHOR = K("scale", "anchor", _anchor_scale, ONE_OPERAND, ("k",))
ROTATE_ANCHOR = K("rotate", "anchor", _anchor_rotate, ONE_OPERAND, ("angle",), check_args=_axes_in_dim)
REPEAT_ANCHOR = K("repeat", "anchor", _anchor_repeat, ONE_OPERAND, ("period",))
REVOLVE_ANCHOR = K("revolve", "anchor", _anchor_revolve, ONE_OPERAND, ("offset",))
EXTRUDE_ANCHOR = K("extrude", "anchor", _anchor_extrude, ONE_OPERAND)
TWIST_ANCHOR = K("twist", "anchor", _anchor_twist, ONE_OPERAND)
DEFORM_ANCHOR = K("deform", "anchor", _anchor_deform, ONE_OPERAND, ("map",))

# symmetry
SYMMETRIC_AXES = K("axes", "symmetry", _symmetric_axes, NO_OPERAND, check_args=_axes_list)
NO_SYMMETRY = K("none", "symmetry", _no_symmetry)
SYMMETRIC_POINTS = K("points", "symmetry", _symmetric_points, NO_OPERAND, args_are_params=True)
SYMMETRIC_LINE = K("line", "symmetry", _symmetric_line, NO_OPERAND, ("a", "b"))
SYMMETRIC_CURVE = K("curve", "symmetry", _symmetric_curve, NO_OPERAND, ("a", "b", "c"))
SYMMETRIC_PLANE = K("plane", "symmetry", _symmetric_plane, NO_OPERAND, ("normal",))
COMMON_SYMMETRY = K("common", "symmetry", _symmetry_common, SOME_OPERANDS)
KEEP_SYMMETRY = K("keep", "symmetry", _symmetry_keep, ONE_OPERAND)
TRANSLATE_SYMMETRY = K("translate", "symmetry", _symmetry_translate, ONE_OPERAND, ("v",))
MIRROR_SYMMETRY = K("mirror", "symmetry", _symmetry_mirror, ONE_OPERAND, ("normal",))
MIRROR_LINE_SYMMETRY = K("mirror_line", "symmetry", _symmetry_mirror_line, ONE_OPERAND, ("normal", "a"))
ROTATE_SYMMETRY = K("rotate", "symmetry", _symmetry_rotate, ONE_OPERAND, ("angle",), check_args=_axes_in_dim)
REVOLVE_SYMMETRY = K("revolve", "symmetry", _symmetry_revolve, ONE_OPERAND)
EXTRUDE_SYMMETRY = K("extrude", "symmetry", _symmetry_extrude, ONE_OPERAND)

# issue 17's operators
SCALE_VECTOR_CLASS = K("scale_vector", "exactness", _exact_scale_vector, ONE_OPERAND, ("factors",))
SCALE_VECTOR_BOX = K("scale_vector", "bbox", _box_scale_vector, ONE_OPERAND, ("factors",))
SCALE_VECTOR_ANCHOR = K("scale_vector", "anchor", _anchor_scale_vector, ONE_OPERAND, ("factors",))
ELONGATE_CLASS = K("elongate", "exactness", _exact_elongate, ONE_OPERAND, ("h",))
ELONGATE_BOX = K("elongate", "bbox", _box_elongate, ONE_OPERAND, ("h",))
ELONGATE_ANCHOR = K("elongate", "anchor", _anchor_elongate, ONE_OPERAND, ("h",))
FOLD_CLASS = K("fold", "exactness", _exact_fold, ONE_OPERAND, check_args=_axes_list)
FOLD_BOX = K("fold", "bbox", _box_fold, ONE_OPERAND, check_args=_axes_list)
FOLD_ANCHOR = K("fold", "anchor", _anchor_fold, ONE_OPERAND, check_args=_axes_list)
FOLD_SYMMETRY = K("fold", "symmetry", _symmetry_fold, ONE_OPERAND, check_args=_axes_list)
FINITE_REPEAT_BOX = K("finite_repeat", "bbox", _box_finite_repeat, ONE_OPERAND, ("period", "count"))
FINITE_REPEAT_ANCHOR = K("finite_repeat", "anchor", _anchor_finite_repeat, ONE_OPERAND, ("period", "count"))
POLAR_CLASS = K("polar", "exactness", _exact_polar, ONE_OPERAND, ("n",))
POLAR_LIPSCHITZ = K("polar", "lipschitz", _lipschitz_polar, ONE_OPERAND, ("n",))
POLAR_BOX = K("polar", "bbox", _box_polar, ONE_OPERAND)
POLAR_ANCHOR = K("polar", "anchor", _anchor_polar, ONE_OPERAND)
POLAR_SYMMETRY = K("polar", "symmetry", _symmetry_polar, ONE_OPERAND, ("n",))
BEND_CLASS = K("bend", "exactness", _exact_twist, ONE_OPERAND, ("k",))
BEND_LIPSCHITZ = K("bend", "lipschitz", _lipschitz_bend, ONE_OPERAND, ("k",))
BEND_BOX = K("bend", "bbox", _box_bend, ONE_OPERAND)
BEND_ANCHOR = K("bend", "anchor", _anchor_bend, ONE_OPERAND)


def _polygon_corners(node) -> list[list]:
    """The vertices of a polygon (its flattened ``points``) as intervals, [x, y] each."""
    items = vector(node, "points")
    return [items[i:i + 2] for i in range(0, len(items), 2)]


def _box_polygon(ctx, node, c, solid, args):
    corners = _polygon_corners(node)
    lo = tuple(min(float(p[i].lo) for p in corners) - c for i in range(2))
    top = tuple(max(float(p[i].hi) for p in corners) + c for i in range(2))
    return Box(lo, top)


def _symmetric_polygon(ctx, node, children, args):
    """Axes in which the mirrored constant vertices are the same closed chain (any start, either direction)."""
    values = constant_vector(node, "points")
    if values is None:
        return frozenset()
    corners = [values[i:i + 2] for i in range(0, len(values), 2)]
    count = len(corners)
    chains = {tuple(corners[(start + k) % count] for k in range(count)) for start in range(count)}
    chains |= {chain[::-1] for chain in chains}
    out = set()
    for axis in range(2):
        mirrored = tuple(tuple(-v if k == axis else v for k, v in enumerate(p)) for p in corners)
        if mirrored in chains:
            out.add(axis)
    return frozenset(out)


POLYGON_BOX = K("polygon", "bbox", _box_polygon, NO_OPERAND, ("points",))
SYMMETRIC_POLYGON = K("polygon", "symmetry", _symmetric_polygon, NO_OPERAND, ("points",))

KINDS: tuple[RuleKind, ...] = tuple(value for value in list(globals().values()) if isinstance(value, RuleKind))
