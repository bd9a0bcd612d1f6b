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
  then neither does any union above it: the ray is not clipped.

Float32 rounding must never cut a region: every offset is grown by :data:`RELATIVE_SLACK`
of its size at compile time, and the shader grows each test by the same fraction of the
ray origin's coordinate (``clipHalf``/``clipSlab``), which covers the rounding of the
intersection's arithmetic (a few units in the last place of the origin's coordinates).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

from .analysis import SceneAnalysis
from .boxes import Box
from .expr import Const, Vec
from .scene import Material, SceneNode, ShapeNode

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


def box_region(box: Box) -> Region:
    """The finite sides of a 3D box as half-spaces (an empty box is never passed)."""
    halfspaces = []
    for axis in range(3):
        unit = tuple(1.0 if i == axis else 0.0 for i in range(3))
        negative = tuple(-1.0 if i == axis else 0.0 for i in range(3))
        if math.isfinite(box.lo[axis]):
            halfspaces.append(HalfSpace(negative, -box.lo[axis]))
        if math.isfinite(box.hi[axis]):
            halfspaces.append(HalfSpace(unit, box.hi[axis]))
    return Region(tuple(halfspaces))


def _constant_vector(node: ShapeNode, name: str) -> Optional[tuple[float, ...]]:
    value = node.prepared_argument(name)
    if isinstance(value, Vec) and value.is_constant:
        return tuple(float(v) for v in value.values())
    return None


def _constant(node: ShapeNode, name: str) -> Optional[float]:
    value = node.prepared_argument(name)
    return float(value.value) if isinstance(value, Const) else None


class _Collector:
    def __init__(self, analysis: SceneAnalysis):
        self.analysis = analysis

    def regions(self, node: SceneNode) -> Optional[tuple[Region, ...]]:
        """Regions whose union holds the node's solid; None: unbounded (no clipping)."""
        if isinstance(node, Material):
            return self.regions(node.shape)
        box = self.analysis.node(node).bbox
        if box.is_empty:
            return ()
        name = node.entry.name
        if name == "union":
            found = [self.regions(child) for child in node.children]
            if any(f is None for f in found):
                return None
            return tuple(region for f in found for region in f)
        if name == "intersect":
            found = [self.regions(child) for child in node.children]
            single = [f for f in found if f is not None]
            if single and all(len(f) == 1 for f in single):
                merged = Region(tuple(h for f in single for h in f[0].halfspaces)
                                + box_region(box).halfspaces)
                return (merged,) if not merged.bounds_nothing else None
        if name == "plane":
            normal, offset = _constant_vector(node, "normal"), _constant(node, "offset")
            if normal is not None and offset is not None:
                return (Region((HalfSpace(normal, offset),)),)
        if name == "translate":
            v = _constant_vector(node, "v")
            inner = self.regions(node.children[0])
            if v is not None and inner is not None:
                return tuple(region.moved(v) for region in inner)
        region = box_region(box)
        return None if region.bounds_nothing else (region,)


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
    regions = _Collector(analysis).regions(analysis.scene.root)
    if regions is None:
        return None
    marcher = analysis.scene.settings.marcher
    widest = 2.0 * marcher.epsilon * max(1.0, marcher.far)  # the hit tolerance at the far plane, both sides
    return tuple(Region(region.halfspaces, region.thinner_than(widest)) for region in regions)
