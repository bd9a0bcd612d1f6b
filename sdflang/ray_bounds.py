"""Where a ray can meet the scene: convex regions from the analysis's boxes and planes' half-spaces.

The marcher clips every ray to these regions (``sceneBounds`` in the GLSL): a ray marches
only between its first entry into one of them and its last exit, and a ray that meets none
takes no step. What makes this sound is that the scene's solid (every point where the
field is <= 0, its surface included) lies in the union of the regions:

* a ``union`` lies in the union of its operands' regions;
* an ``intersect`` of operands with one region each lies in the intersection of those
  regions (their half-spaces together);
* a ``plane`` with a constant normal is its own half-space ``dot(p, n) <= offset``, so a
  ground plane of any orientation becomes an analytic floor (the march starts on it);
* ``translate`` by a constant vector moves its operand's regions;
* anything else lies in the analysis's solid box (:attr:`NodeAnalysis.bbox`, interval
  arithmetic, infinite where the shape is); a box with no finite side bounds nothing, and
  then neither does any union above it: the ray is not clipped;
* a union of more than :data:`MAX_REGIONS` regions lies in fewer: its finite boxes (an
  operand's analysed solid box where it has more than that many operands) are grouped into
  :data:`GROUPS` hulls, each the smallest box holding its members.

Float32 rounding must never cut a region: every offset is grown by :data:`RELATIVE_SLACK`
of its size at compile time, and the shader grows each test by the same fraction of the
ray origin's coordinate (``clipHalf``/``clipSlab``), which covers the rounding of the
intersection's arithmetic (a few units in the last place of the origin's coordinates).
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Optional

from .boxes import Box
from .expr import Const, Vec
from .fast_init import fast_frozen_init
from .scene import Material, SceneNode, ShapeNode

if TYPE_CHECKING:  # the analysis's camera warning reads the regions (sdflang.camera_warnings)
    from .analysis import SceneAnalysis

# How much every emitted offset grows, relative to (1 + its size): above float32's rounding
# (6e-8) by a wide margin, below any hit tolerance by as wide a one.
RELATIVE_SLACK = 1e-6


@dataclass(frozen=True)
class HalfSpace:
    """The points p with dot(normal, p) <= offset (``normal`` of unit length)."""

    normal: tuple[float, float, float]
    offset: float

    @property
    def axis(self) -> Optional[tuple[int, float]]:
        """(axis, sign) when the normal is +-1 along one axis, else None."""
        nonzero = [i for i, v in enumerate(self.normal) if v != 0.0]
        if len(nonzero) == 1 and abs(self.normal[nonzero[0]]) == 1.0:
            return nonzero[0], self.normal[nonzero[0]]
        return None

    def moved(self, v) -> "HalfSpace":
        return HalfSpace(self.normal, self.offset + sum(n * c for n, c in zip(self.normal, v)))


@dataclass(frozen=True)
class Region:
    """A convex region: the intersection of its half-spaces (none: all of space).

    The shader grows it along each ray by a share of the hit tolerance there
    (:meth:`tolerance_share`): a thin region (narrower than the largest tolerance in some
    axis: a line, a segment) by all of it, as what its solid's surface looks like is the
    tolerance itself; any other by half, which keeps a ground plane an analytic floor (a
    ray enters it within the tolerance of its surface and stops at the first step).
    """

    halfspaces: tuple[HalfSpace, ...]
    thin: bool = False

    @property
    def tolerance_share(self) -> float:
        return 1.0 if self.thin else 0.5

    @property
    def bounds_nothing(self) -> bool:
        return not self.halfspaces

    def moved(self, v) -> "Region":
        return Region(tuple(h.moved(v) for h in self.halfspaces), self.thin)

    def thinner_than(self, width: float) -> bool:
        """Whether some pair of opposite axis sides is less than ``width`` apart."""
        slabs, _ = self.slabs()
        return any(hi - lo < width for lo, hi in slabs.values())

    def slabs(self) -> tuple[dict, list]:
        """Axis half-spaces paired into slabs ({axis: [lo, hi]}, inf where a side is open) and
        the other half-spaces, for the emitter."""
        slabs: dict = {}
        others = []
        for h in self.halfspaces:
            axis = h.axis
            if axis is None:
                others.append(h)
                continue
            index, sign = axis
            lo, hi = slabs.get(index, [-math.inf, math.inf])
            if sign > 0:
                hi = min(hi, h.offset)
            else:
                lo = max(lo, -h.offset)
            slabs[index] = [lo, hi]
        return dict(sorted(slabs.items())), others


def _box_halfspaces(lo, hi) -> tuple[HalfSpace, ...]:
    """The finite sides of a 3D box [lo, hi] as half-spaces, axis by axis, low side first."""
    halfspaces = []
    for axis in range(3):
        if math.isfinite(lo[axis]):
            halfspaces.append(HalfSpace(_NEGATIVE[axis], -lo[axis]))
        if math.isfinite(hi[axis]):
            halfspaces.append(HalfSpace(_UNIT[axis], hi[axis]))
    return tuple(halfspaces)


_UNIT = tuple(tuple(1.0 if i == axis else 0.0 for i in range(3)) for axis in range(3))
_NEGATIVE = tuple(tuple(-1.0 if i == axis else 0.0 for i in range(3)) for axis in range(3))


def box_region(box: Box) -> Region:
    """The finite sides of a 3D box as half-spaces (an empty box is never passed)."""
    return Region(_box_halfspaces(box.lo, box.hi))


# A union of more regions than this has its finite boxes grouped into GROUPS hulls (each the
# smallest box holding its members): the shader tests every region of every span, and a
# union of thousands of small primitives made one region each (thousands of lines of GLSL,
# most of the compile's analysis time) where a few hulls clip its rays nearly as well.
MAX_REGIONS = 32
GROUPS = 8


@fast_frozen_init
@dataclass(frozen=True)
class _AxisBox:
    """A region that is an axis-aligned box while the regions are collected (the common case:
    every primitive's), its sides possibly infinite; ``thin`` where it holds a thin region."""

    lo: tuple[float, float, float]
    hi: tuple[float, float, float]
    thin: bool = False

    @property
    def is_finite(self) -> bool:
        return all(map(math.isfinite, self.lo)) and all(map(math.isfinite, self.hi))

    def moved(self, v) -> "_AxisBox":
        lo, hi = self.lo, self.hi
        return _AxisBox((lo[0] + v[0], lo[1] + v[1], lo[2] + v[2]), (hi[0] + v[0], hi[1] + v[1], hi[2] + v[2]),
                        self.thin)

    def region(self) -> Region:
        return Region(_box_halfspaces(self.lo, self.hi), self.thin)


def _hull(members: list[_AxisBox], widest: float) -> _AxisBox:
    """The smallest box holding ``members``; thin where one of them is (its solid's surface may
    be the tolerance itself, which only all of the tolerance covers)."""
    los = list(zip(*(m.lo for m in members)))
    his = list(zip(*(m.hi for m in members)))
    lo = (min(los[0]), min(los[1]), min(los[2]))
    hi = (max(his[0]), max(his[1]), max(his[2]))
    thin = any(m.thin for m in members) or any(
        b - a < widest for axis in range(3) for a, b in zip(los[axis], his[axis]))
    return _AxisBox(lo, hi, thin)


def grouped(boxes: list[_AxisBox], groups: int, widest: float) -> list[_AxisBox]:
    """``boxes`` (finite) as at most ``groups`` hulls: the most numerous group is split at the
    median of its members' centres along the axis where those centres spread widest, until
    there are ``groups`` (a deterministic top-down split, as a bounding volume hierarchy's
    first levels are built)."""
    centres = [[(m.lo[axis] + m.hi[axis]) * 0.5 for m in boxes] for axis in range(3)]
    parts = [list(range(len(boxes)))]
    while len(parts) < groups:
        index = max(range(len(parts)), key=lambda i: len(parts[i]))
        part = parts[index]
        if len(part) < 2:
            break
        spread = []
        for axis in range(3):
            values = [centres[axis][i] for i in part]
            spread.append(max(values) - min(values))
        order = sorted(part, key=centres[spread.index(max(spread))].__getitem__)
        half = len(order) // 2
        parts[index:index + 1] = [order[:half], order[half:]]
    return [_hull([boxes[i] for i in sorted(part)], widest) for part in parts]


def _constant_vector(node: ShapeNode, name: str) -> Optional[tuple[float, ...]]:
    value = node.prepared_argument(name)
    if type(value) is Vec and all(type(item) is Const for item in value.items):
        return tuple([float(item.value) for item in value.items])
    return None


def _constant(node: ShapeNode, name: str) -> Optional[float]:
    value = node.prepared_argument(name)
    return float(value.value) if isinstance(value, Const) else None


def _halfspaces(item) -> tuple[HalfSpace, ...]:
    return item.region().halfspaces if isinstance(item, _AxisBox) else item.halfspaces


class _Collector:
    """The regions of the nodes, each a :class:`Region` or, while it is an axis-aligned box, an
    :class:`_AxisBox` (turned into half-spaces at the end: most regions are a primitive's box,
    moved by translations and gathered by unions)."""

    def __init__(self, analysis: SceneAnalysis, widest: float):
        self.by_id = analysis.by_id
        self.widest = widest

    def regions(self, node: SceneNode) -> Optional[tuple]:
        """Regions whose union holds the node's solid; None: unbounded (no clipping)."""
        while isinstance(node, Material):
            node = node.shape
        box = self.by_id[id(node)].bbox
        lo, hi = box.lo, box.hi
        if lo[0] > hi[0] or lo[1] > hi[1] or lo[2] > hi[2]:
            return ()  # empty
        name = node.entry.name
        if name == "translate":
            v = _constant_vector(node, "v")
            inner = self.regions(node.children[0])
            if v is not None and inner is not None:
                return tuple([region.moved(v) for region in inner])
        elif name == "union":
            regions = self.regions
            gathered = []
            # Operands enough to be grouped: one whose analysed solid box is finite is that box
            # (its own regions would go into a hull of boxes anyway), without looking inside it.
            by_box = len(node.children) > MAX_REGIONS
            by_id = self.by_id
            for child in node.children:
                if by_box:
                    box = by_id[id(child)].bbox
                    if box.is_empty:
                        continue
                    if all(map(math.isfinite, box.lo)) and all(map(math.isfinite, box.hi)):
                        gathered.append(_AxisBox(box.lo, box.hi))
                        continue
                found = regions(child)
                if found is None:
                    return None
                gathered += found
            if len(gathered) > MAX_REGIONS:
                boxes, others = [], []
                for region in gathered:
                    (boxes if type(region) is _AxisBox and region.is_finite else others).append(region)
                if len(boxes) > GROUPS:
                    gathered = others + grouped(boxes, GROUPS, self.widest)
            return tuple(gathered)
        elif name == "intersect":
            found = [self.regions(child) for child in node.children]
            single = [f for f in found if f is not None]
            if single and all(len(f) == 1 for f in single):
                merged = Region(tuple(h for f in single for h in _halfspaces(f[0])) + _box_halfspaces(lo, hi))
                return (merged,) if not merged.bounds_nothing else None
        elif name == "plane":
            normal, offset = _constant_vector(node, "normal"), _constant(node, "offset")
            if normal is not None and offset is not None:
                return (Region((HalfSpace(normal, offset),)),)
        if not any(map(math.isfinite, lo)) and not any(map(math.isfinite, hi)):
            return None  # no finite side: nothing bounded
        return (_AxisBox(lo, hi),)


def inside(regions: Optional[tuple[Region, ...]], points, tolerance=0.0, margin: float = 0.0):
    """numpy: whether each point (..., 3) lies in one of the regions as the shader grows them:
    by ``margin``, by each region's share of the hit ``tolerance`` there (a number or one per
    point) and by the emitted slack. Every point where ``regions`` is None (nothing bounds the
    scene)."""
    import numpy as np

    points = np.asarray(points, dtype=np.float64)
    if regions is None:
        return np.ones(points.shape[:-1], dtype=bool)
    found = np.zeros(points.shape[:-1], dtype=bool)
    slack = RELATIVE_SLACK * (1.0 + np.abs(points).sum(axis=-1)) + margin
    for region in regions:
        within = np.ones(points.shape[:-1], dtype=bool)
        grow = slack + region.tolerance_share * np.asarray(tolerance, dtype=np.float64)
        for h in region.halfspaces:
            within &= points @ np.asarray(h.normal, dtype=np.float64) <= h.offset + RELATIVE_SLACK * (1 + abs(h.offset)) + grow
        found |= within
    return found


def scene_bounds(analysis: SceneAnalysis) -> Optional[tuple[Region, ...]]:
    """The regions that hold the scene's solid (3D scenes), or None where they bound nothing."""
    if analysis.scene.dim != 3:
        return None
    marcher = analysis.scene.settings.marcher
    widest = 2.0 * marcher.epsilon * max(1.0, marcher.far)  # the hit tolerance at the far plane, both sides
    regions = _Collector(analysis, widest).regions(analysis.scene.root)
    if regions is None:
        return None
    regions = [item.region() if isinstance(item, _AxisBox) else item for item in regions]
    return tuple(Region(region.halfspaces, region.thin or region.thinner_than(widest)) for region in regions)
