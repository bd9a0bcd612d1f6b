"""A bounding volume hierarchy of large unions, built at compile time from the analysis's boxes.

The operands of a ``union`` (or ``smooth_union``) with many operands are grouped by where
they are: each group has the box around its operands' boxes (the analysis's, which hold
the operands' surfaces), and the generated scene function evaluates a group only where the
distance to its box is below the distance found so far (plus the blend radius ``k`` of a
smooth union). What skipping a group does to the field:

* union of operands that are exact outside (the analysis's class): outside a group's box
  every operand of the group is at least the distance to the box away, so a skipped group
  could not have lowered the minimum: the culled field equals the flat one (up to the
  rounding of the box's float32 corners, which are grown outwards by a few ulps). Inside a
  solid (a negative distance so far) every group is skipped: the sign stays, the depth is a
  bound.
* union of bound (or corrected) operands: a bound need not grow with the distance to its
  box, so a skipped group could have lowered the value; the culled field then lies between
  the flat field and the true distance: still a bound, the same surface.
* smooth union (quadratic smooth min): where an operand is at least ``k`` above the value so
  far, the blend is the plain minimum; the test adds ``k`` to the distance so far, and the
  groups are contiguous runs of the operands in the order written (the smooth minimum is
  not associative), so the same holds as for the union.

The classes the analysis reports stay true: exact stays exact outside, a bound stays a
bound. Operands with an infinite (or empty) box are evaluated first, outside the hierarchy,
for a union; a smooth union with such an operand, or a blend radius that varies with time,
is left flat.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

from .boxes import Box
from .expr import Const
from .scene import Scene, ShapeNode, walk

# A union with fewer operands is emitted flat: the box tests would cost more than they save.
MIN_OPERANDS = 8
# Operands per leaf group: evaluated together once the leaf's box test passes.
LEAF_SIZE = 4
# Entries the hierarchy regroups, and whether their operands may be reordered.
REORDERABLE = {"union": True, "smooth_union": False}


@dataclass(frozen=True)
class Group:
    """Operands (indices into the combinator's children) within one box: a leaf lists its
    ``members``; an inner group its ``parts``, each with its own box."""

    box: Box
    members: tuple[int, ...] = ()
    parts: tuple["Group", ...] = ()

    @property
    def size(self) -> int:
        return len(self.members) + sum(part.size for part in self.parts)

    def centre_half(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """The box as centre and half-size, the half-size grown so that the float32 literals
        still hold the box (a box test may only ever read low)."""
        centre = [_short((lo + hi) / 2) for lo, hi in zip(self.box.lo, self.box.hi)]
        half = [_short_up(max(c - lo, hi - c) + 1e-6 * (abs(c) + hi - lo) + 1e-30)
                for c, lo, hi in zip(centre, self.box.lo, self.box.hi)]
        return tuple(centre), tuple(half)


@dataclass(frozen=True)
class Hierarchy:
    """How one combinator's operands are evaluated: ``first`` always, in that order, then the
    groups of ``root``, each where the distance to its box is below the value so far plus
    ``margin`` (0 for a union, the blend radius for a smooth union)."""

    first: tuple[int, ...]
    root: Group
    margin: float


def _short(value: float) -> float:
    """``value`` to 4 significant digits (a short literal)."""
    return float(f"{value:.4g}")


def _short_up(value: float) -> float:
    """The smallest number of 4 significant digits at least ``value`` (> 0)."""
    exponent = math.floor(math.log10(value)) - 3
    return math.ceil(value / 10.0 ** exponent) * 10.0 ** exponent if exponent < 0 else math.ceil(value)


def _hull(boxes: list[Box]) -> Box:
    dim = boxes[0].dim
    lo = tuple(min(b.lo[i] for b in boxes) for i in range(dim))
    hi = tuple(max(b.hi[i] for b in boxes) for i in range(dim))
    return Box(lo, hi)


def median_split(indices: list[int], boxes: dict[int, Box], reorder: bool = True, leaf_size: int = LEAF_SIZE,
                 levels: int = 1) -> Group:
    """The group of the operands ``indices`` (``boxes``: each one's box, by index): a leaf of at
    most ``leaf_size``, else parts split at the median of the boxes' centres along the axis where
    they spread most (``reorder``; else in the order given), ``levels`` times over: two halves
    for 1, up to eight parts for 3 (a shallower tree of the same boxes)."""
    box = _hull([boxes[i] for i in indices])
    if len(indices) <= leaf_size:
        return Group(box, members=tuple(indices))
    pieces = [indices]
    for _ in range(levels):
        pieces = [half for piece in pieces
                  for half in (_halves(piece, boxes, reorder) if len(piece) > leaf_size else (piece,))]
    return Group(box, parts=tuple(median_split(piece, boxes, reorder, leaf_size, levels) for piece in pieces))


def _halves(indices: list[int], boxes: dict[int, Box], reorder: bool) -> tuple[list[int], list[int]]:
    if reorder:
        centres = {i: tuple((lo + hi) / 2 for lo, hi in zip(boxes[i].lo, boxes[i].hi)) for i in indices}
        dim = boxes[indices[0]].dim
        axis = max(range(dim), key=lambda a: max(centres[i][a] for i in indices) - min(centres[i][a] for i in indices))
        indices = sorted(indices, key=lambda i: (centres[i][axis], i))
    middle = len(indices) // 2
    return indices[:middle], indices[middle:]


def _blend_radius(node: ShapeNode) -> Optional[float]:
    k = node.prepared_argument("k")
    return float(k.value) if isinstance(k, Const) and math.isfinite(k.value) and k.value >= 0 else None


def hierarchy_of(node: ShapeNode, boxes: dict[int, Box]) -> Optional[Hierarchy]:
    """The hierarchy of one combinator node (``boxes``: the analysis's box of each child by
    index), or None where it stays flat."""
    if stays_flat(node, boxes) is not None:
        return None
    bounded = [i for i in range(len(node.children)) if boxes[i].is_bounded and not boxes[i].is_empty]
    first = tuple(i for i in range(len(node.children)) if i not in set(bounded))
    margin = 0.0 if REORDERABLE[node.entry.name] else _blend_radius(node)
    return Hierarchy(first, median_split(bounded, boxes, REORDERABLE[node.entry.name]), margin)


def stays_flat(node: ShapeNode, boxes: dict[int, Box]) -> Optional[str]:
    """Why a combinator node gets no hierarchy (words for a diagnostic), or None where it gets one."""
    reorder = REORDERABLE.get(node.entry.name)
    if reorder is None:
        return f"the form regroups {' and '.join(REORDERABLE)}, not {node.entry.name}"
    bounded = sum(1 for i in range(len(node.children)) if boxes[i].is_bounded and not boxes[i].is_empty)
    if not reorder:
        if _blend_radius(node) is None:
            return "its blend radius is not a constant"
        if bounded < len(node.children):
            return "an operand's box is unbounded (a smooth union keeps its operands in order)"
    if len(node.children) < MIN_OPERANDS or bounded < MIN_OPERANDS:
        return (f"it has {len(node.children)} operands" + (f", {bounded} with a bounded box" if bounded < len(node.children) else "")
                + f", and the form needs {MIN_OPERANDS} with a bounded box")
    return None


def scene_hierarchies(scene: Scene, analysis) -> dict[int, Hierarchy]:
    """``id(node)`` -> :class:`Hierarchy` for every large union of the scene (``analysis``:
    its :class:`sdflang.analysis.SceneAnalysis`, whose boxes hold the operands' surfaces)."""
    found = {}
    for node in walk(scene.root):
        if isinstance(node, ShapeNode) and node.entry.combine is not None and len(node.children) >= MIN_OPERANDS:
            boxes = {i: analysis.node(child).bbox for i, child in enumerate(node.children)}
            hierarchy = hierarchy_of(node, boxes)
            if hierarchy is not None:
                found[id(node)] = hierarchy
    return found
