"""Where float32 GLSL cannot represent a scene's values faithfully: located warnings.

The reference evaluates in float64; the GLSL in float32, whose largest value is 3.4e38 and whose
smallest normal value is 1.2e-38 (GPUs flush smaller ones to zero). Four things go wrong there,
each warned at the node that causes it:

* a constant parameter beyond float32's range (it becomes inf), or one that must not be 0 (a
  period, a scale, a normal) but is below the smallest normal (GPUs read it as 0:
  ``repeat(s, 1e-38)`` divides by zero);
* the point at which a node is read grows past sqrt(3.4e38) = 1.8e19 (``scale(s, 1e-20)`` reads s
  at p / 1e-20; ``translate(s, (0, 3e38, 0))`` at p - 3e38): every helper squares its point's
  coordinates (a length), which overflows to inf;
* a primitive whose helper squares the point minus a parameter (``Entry.squared_params``: the
  torus's major radius, a segment's ends) of that size (``torus(3e38, 1e38)``);
* a shape whose distances are beyond float32's range though its operands' are not
  (``scale(sphere(1e30), 1e30)`` is -1e60 at its centre): :func:`extent_warnings`, after the
  analysis's boxes.

The region starts as the marcher's view (|coordinates| up to ``far``, at least 100) and goes down
the tree through each entry's anchor rule (:mod:`sdflang.rules`), which maps the region a node
is read in to its operands' coordinates. Parameters that grow without bound over time are not
judged (their range is the whole line).
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass

from . import interval as iv
from .boxes import Box
from .catalogue import MAP_TYPES, NONZERO, POSITIVE, Entry
from .diagnostics import Diagnostic
from .expr import Const, Vec
from .scene import Material, Scene, SceneNode, ShapeNode

FLOAT32_MAX = 3.4028234663852886e38
FLOAT32_TINY = 1.1754943508222875e-38
# Coordinates whose square still fits in float32.
SQUARE_LIMIT = math.sqrt(FLOAT32_MAX)
SMALLEST_VIEW = 100.0


def _magnitudes(value) -> list[tuple[float, float]]:
    """(smallest |v|, largest |v|) of each component of a prepared argument over all time."""
    items = value.items if type(value) is Vec else (value,)
    out = []
    for item in items:
        if type(item) is Const:
            size = abs(item.value)
            out.append((size, size))
            continue
        interval = iv.evaluate(item)
        lo, hi = float(interval.lo), float(interval.hi)
        smallest = 0.0 if lo <= 0.0 <= hi else min(abs(lo), abs(hi))
        out.append((smallest, max(abs(lo), abs(hi))))
    return out


@dataclass(frozen=True)
class _Judged:
    """What the walk reads of an entry's parameters, computed once per entry."""

    entry: Entry
    skipped: frozenset  # the shape and map parameters: not numbers to judge
    nonzero: frozenset  # the parameters that must not be 0 (a positive or nonzero constraint)


# id(entry) -> its _Judged (which holds the entry: an id reused by another entry is not taken).
_JUDGED: dict[int, _Judged] = {}


def _judged(entry: Entry) -> _Judged:
    known = _JUDGED.get(id(entry))
    if known is not None and known.entry is entry:
        return known
    params = {p.name: p for p in entry.params}
    judged = _Judged(entry, frozenset(name for name, p in params.items() if p.is_shape or p.type in MAP_TYPES),
                     frozenset(name for name, p in params.items() if p.constraint in (POSITIVE, NONZERO)))
    _JUDGED[id(entry)] = judged
    return judged


def check(scene: Scene) -> list[Diagnostic]:
    far = max(float(scene.settings.marcher.far), SMALLEST_VIEW)
    dim = scene.root.dim
    out: list[Diagnostic] = []
    view = Box((-far,) * dim, (far,) * dim)
    _visit(scene.root, view, _reach(view), out, warned_region=False)
    return out


def _reach(region: Box) -> float:
    """The largest |coordinate| of the region; inf when unbounded (so finite exactly when bounded)."""
    lo, hi = region.lo, region.hi
    if any(map(operator.gt, lo, hi)):
        return 0.0  # empty: bounded, and no point in it (Box.largest_magnitude)
    if all(map(math.isfinite, lo)) and all(map(math.isfinite, hi)):
        return max(map(abs, lo + hi))
    return math.inf


def _visit(node: SceneNode, region: Box, reach: float, out: list, warned_region: bool) -> None:
    """Warn at ``node`` and below; ``reach`` is ``_reach(region)``, computed once by the parent
    for all its operands (which share their region)."""
    while type(node) is Material:
        node = node.shape
    entry = node.entry
    judged = _judged(entry)
    largest_squared = 0.0
    skipped, nonzero, squared = judged.skipped, judged.nonzero, entry.squared_params
    for name, value in node.prepared:
        if name in skipped:
            continue
        if type(value) is Const:
            # One number (most parameters): what the general case below does with its one range.
            size = abs(value.value)
            if size == math.inf or size != size:
                continue
            if size > FLOAT32_MAX:
                out.append(_warning(node, f"{entry.name}: {name} = {size:.3g} is beyond float32's range "
                                          f"(largest {FLOAT32_MAX:.3g}): the GLSL reads it as infinity"))
            elif 0.0 < size < FLOAT32_TINY and name in nonzero:
                out.append(_warning(node, f"{entry.name}: {name} = {size:.3g} is below the smallest normal "
                                          f"float32 ({FLOAT32_TINY:.3g}): GPUs read it as 0"))
            if size > largest_squared and name in squared:
                largest_squared = size
            continue
        if type(value) is Vec:
            # Constant components of ordinary sizes (most vectors): nothing to warn about.
            sizes = [abs(item.value) for item in value.items if type(item) is Const]
            if len(sizes) == len(value.items) and all(size == 0.0 or FLOAT32_TINY <= size <= FLOAT32_MAX
                                                      for size in sizes):
                if name in squared and sizes and max(sizes) > largest_squared:
                    largest_squared = max(sizes)
                continue
        ranges = [(smallest, largest) for smallest, largest in _magnitudes(value) if math.isfinite(largest)]
        huge = [largest for _, largest in ranges if largest > FLOAT32_MAX]
        if huge:
            out.append(_warning(node, f"{entry.name}: {name} = {max(huge):.3g} is beyond float32's range "
                                      f"(largest {FLOAT32_MAX:.3g}): the GLSL reads it as infinity"))
        elif name in judged.nonzero:
            tiny = [smallest for smallest, _ in ranges if 0.0 < smallest < FLOAT32_TINY]
            if tiny:
                out.append(_warning(node, f"{entry.name}: {name} = {min(tiny):.3g} is below the smallest normal "
                                          f"float32 ({FLOAT32_TINY:.3g}): GPUs read it as 0"))
        if ranges and name in entry.squared_params:
            largest_squared = max(largest_squared, max(largest for _, largest in ranges))
    bounded = reach < math.inf
    if not warned_region and bounded and node.children == () and reach + largest_squared > SQUARE_LIMIT:
        out.append(_warning(node, f"{entry.name}: its helper squares lengths up to {reach + largest_squared:.3g}, "
                                  f"beyond float32's {SQUARE_LIMIT:.3g} (whose square is its largest value): "
                                  "the GLSL gives inf or NaN where the reference gives a distance"))
    if not node.children:
        return
    rule = entry.rules.anchor
    inner = rule.implementation(None, node, region, rule.args) if bounded else None
    inner = Box.everything(node.children[0].dim) if inner is None else inner
    reach_inside = reach if inner is region else _reach(inner)
    if not warned_region and reach <= SQUARE_LIMIT < reach_inside < math.inf:
        out.append(_warning(node, f"{entry.name}: its operand is read at coordinates up to {reach_inside:.3g} "
                                  f"(from a view of |coordinates| <= {reach:.3g}); float32 squares of them "
                                  f"overflow beyond {SQUARE_LIMIT:.3g}: the GLSL gives inf or NaN where the reference "
                                  "gives a distance"))
        warned_region = True
    for child in node.children:
        _visit(child, inner, reach_inside, out, warned_region)


def _beyond(box: Box) -> bool:
    """Whether a point of the box may be farther than float32's range from the origin, so that
    a distance there may be (an unbounded side, a plane's, is no size float32 must hold)."""
    ends = [abs(end) for end in box.lo + box.hi if math.isfinite(end)]
    return not box.is_empty and max(ends, default=0.0) * math.sqrt(box.dim) > FLOAT32_MAX


def _distance_at_origin(node: SceneNode) -> float:
    """The float64 reference's distance of the node at the origin of its coordinates, at time 0
    (0 where the reference cannot tell: a subtree too deep for its recursion)."""
    import numpy as np

    from . import reference  # (the reference evaluator is loaded only for a scene this large)

    try:
        with np.errstate(all="ignore"):  # (a product beyond float64 is inf: no warning printed)
            return float(reference.distance(node, [[0.0] * node.dim])[0])
    except RecursionError:
        return 0.0


def extent_warnings(nodes, boxes, warned) -> list[Diagnostic]:
    """A warning at each shape whose distance at its origin is beyond float32's range though
    its operands' are not (``scale(sphere(1e30), 1e30)``: -1e60): the innermost such node, the
    one that makes it so, where no float32 warning in its subtree (at the spans ``warned``) names
    a value of its own already (``torus(3e38, 1e38)``'s). ``boxes`` (id of a node -> its analysed
    bounding box) picks the nodes to evaluate: the reference confirms the size, which a box
    turned with its shape overstates (``rotXZ(sphere(3.3e38), 1)``'s reaches 4.6e38)."""
    out: list[Diagnostic] = []
    flagged: set[int] = set()  # the nodes whose subtree has a float32 warning
    for node in reversed(list(nodes)):  # children before their parents
        children = (node.shape,) if type(node) is Material else node.children
        if any(id(child) in flagged for child in children) or node.span in warned:
            flagged.add(id(node))
            continue
        if type(node) is not ShapeNode or not _beyond(boxes[id(node)]):
            continue
        distance = _distance_at_origin(node)
        if abs(distance) > FLOAT32_MAX:
            flagged.add(id(node))
            out.append(_warning(node, f"{node.entry.name}: its distance at its origin is {distance:.3g}, beyond "
                                      f"float32's range (largest {FLOAT32_MAX:.3g}): the GLSL gives "
                                      f"{'-' if distance < 0 else ''}inf there"))
    return out


def _warning(node: ShapeNode, message: str) -> Diagnostic:
    return Diagnostic("warning", "float32: " + message, node.span)
