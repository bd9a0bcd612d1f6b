"""Meshes from a scene: ``sdflang mesh`` (watertight triangle meshes of 3D scenes, SVG outlines
of 2D ones).

The field is the float64 reference (:mod:`sdflang.reference`), evaluated by numpy in
batches. Empty space is skipped soundly with what the analysis proved: the field the mesher
samples is a *bound* — it never exceeds the distance to the surface — so a cell whose centre
has ``|f| > r``, r the cell's half-diagonal, holds no surface and is not refined. Which field
is a bound depends on the scene (:func:`sound_field`): the field as written when it is exact or a
bound, the analysis's locally corrected field when the scene needs a correction, and the field
divided by the scene's L otherwise. Meshers that assume every field is 1-Lipschitz skip cells of
a twist or a deform that hold surface, and leave holes; this one does not.

The kept cells' grid points get their true values; every other grid point gets a value of the
sign its skipped cell was proved to have. One run of marching cubes (scikit-image's Lewiner
variant) over the whole grid then gives one indexed mesh whose vertices are shared between
neighbouring cells: closed and consistently oriented (outward) when the shape lies inside the
bounds, and closed by a cap where the bounds cut it (the grid's outer layer counts as outside).
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass
from typing import Callable, Optional, Sequence

import numpy as np

from . import reference
from .analysis import SceneAnalysis
from .boxes import Box
from .scene import Scene, ShapeNode, walk

# Octree leaves are cubes of LEAF voxels a side; coarser cells are refined until they are.
LEAF = 2
# Grid points outside the bounding box on each side, so that a shape touching its box is closed.
PADDING = 2
# Points per numpy batch of the reference evaluator (bounds its memory: ~100 bytes a point a node).
BATCH = 1 << 18
DEFAULT_RESOLUTION = 128


@dataclass(frozen=True)
class SoundField:
    """A field that never exceeds the distance to the scene's surface, and how it was made."""

    evaluate: Callable[[np.ndarray], np.ndarray]
    how: str  # "exact", "bound", "corrected", "divided by L = ..." or "no skipping (L unbounded)"
    skips: bool  # False: the field bounds nothing, so no cell may be skipped


def sound_field(scene: Scene, analysis: SceneAnalysis, time: float = 0.0) -> SoundField:
    """The field to sample: a bound of the distance wherever the analysis can make one."""
    kind = analysis.sdf_exactness("auto")
    if kind in ("exact", "bound"):
        return SoundField(lambda p: reference.distance(scene, p, time), kind, True)
    if kind == "corrected":
        corrections = analysis.corrections("auto")
        return SoundField(lambda p: reference.distance(scene, p, time, corrections), kind, True)
    lipschitz = analysis.lipschitz
    if math.isfinite(lipschitz) and lipschitz > 0:
        return SoundField(lambda p: reference.distance(scene, p, time) / lipschitz,
                          f"divided by L = {lipschitz:.4g}", True)
    return SoundField(lambda p: reference.distance(scene, p, time), "no skipping (L unbounded)", False)


def unbounded_part(scene: Scene, analysis: SceneAnalysis) -> Optional[ShapeNode]:
    """The first primitive (in file order) whose box is infinite, for an error that points at it."""
    for node in walk(scene.root):
        if isinstance(node, ShapeNode) and not node.children and not analysis.node(node).bbox.is_bounded:
            return node
    return None


@dataclass(frozen=True)
class Grid:
    """The sampling lattice: ``shape`` points per axis from ``origin``, ``voxel`` apart."""

    origin: np.ndarray
    voxel: float
    shape: tuple[int, ...]

    @staticmethod
    def around(box: Box, resolution: Optional[int] = None, voxel: Optional[float] = None) -> "Grid":
        """A grid over ``box`` (plus :data:`PADDING` voxels a side): ``resolution`` voxels along
        its longest side, or voxels of the given size."""
        lo, hi = np.array(box.lo, dtype=np.float64), np.array(box.hi, dtype=np.float64)
        extent = hi - lo
        if voxel is None:
            voxel = float(np.max(extent)) / float(resolution or DEFAULT_RESOLUTION)
        cells = np.maximum(np.ceil(extent / voxel - 1e-9).astype(int), 1)
        # Centre the grid on the box, so that the padding is the same on both sides.
        origin = lo - (cells * voxel - extent) / 2 - PADDING * voxel
        return Grid(origin, float(voxel), tuple(int(c) + 2 * PADDING + 1 for c in cells))

    def points(self, index: np.ndarray) -> np.ndarray:
        return self.origin + index * self.voxel


@dataclass(frozen=True)
class Sampled:
    """The grid's values and what sampling them cost."""

    grid: Grid
    values: np.ndarray  # float32, one per grid point: true where a kept cell needs it, else a sign
    field: str
    cells: int  # voxels in the grid
    cells_skipped: int  # voxels inside cells proved empty, whose points were never evaluated
    evaluations: int  # field evaluations (cell centres and grid points)
    seconds: float

    @property
    def skipped_fraction(self) -> float:
        return self.cells_skipped / self.cells if self.cells else 0.0


def _evaluate(field: SoundField, points: np.ndarray, progress=None) -> np.ndarray:
    out = np.empty(len(points), dtype=np.float64)
    for start in range(0, len(points), BATCH):
        chunk = points[start:start + BATCH]
        out[start:start + len(chunk)] = field.evaluate(chunk)
        if progress is not None:
            progress.update(len(chunk))
    return out


def sample(field: SoundField, grid: Grid, progress=None) -> Sampled:
    """Sample ``field`` on ``grid``, refining an octree (a quadtree in 2D) from cells that
    cover the grid down to leaves of :data:`LEAF` voxels, and skipping every cell whose centre
    value proves it empty."""
    started = _time.perf_counter()
    dim = len(grid.shape)
    cells_per_axis = np.array(grid.shape) - 1
    size = LEAF * (1 << max(0, math.ceil(math.log2(max(1, int(np.max(-(-cells_per_axis // LEAF))))))))
    # The proved sign of each cell of the current level (+1 outside, -1 inside, 0 undecided).
    signs = np.zeros(tuple(-(-cells_per_axis // size)), dtype=np.int8)
    corners = np.zeros((1, dim), dtype=np.int64)
    evaluations = 0
    while True:
        if field.skips:
            centres = grid.points(corners + size / 2.0)
            values = _evaluate(field, centres)
            evaluations += len(centres)
            radius = math.sqrt(dim) * size * grid.voxel / 2.0
            empty = np.abs(values) > radius * (1.0 + 1e-9) + 1e-12
            signs[tuple((corners[empty] // size).T)] = np.where(values[empty] > 0, 1, -1)
            corners = corners[~empty]
            if progress is not None:
                progress.set_postfix_str(f"cells of {size} voxels: {len(corners)} kept of {len(values)}")
        if size == LEAF:
            break
        size //= 2
        signs = _refine(signs, -(-cells_per_axis // size))
        corners = _children(corners, size, dim)
        corners = corners[np.all(corners < cells_per_axis, axis=1)]
    values = _upsample(signs, grid.shape).astype(np.float32) * np.float32(LEAF * grid.voxel)
    kept = np.zeros(signs.shape, dtype=bool)
    kept[tuple((corners // LEAF).T)] = True
    points = np.argwhere(_closed_cells(_upsample(kept, grid.shape)))
    if progress is not None:
        progress.reset(total=len(points))
    true_values = _evaluate(field, grid.points(points.astype(np.float64)), progress)
    evaluations += len(points)
    true_values[true_values == 0.0] = np.finfo(np.float32).tiny  # no vertex exactly on a grid point
    values[tuple(points.T)] = true_values
    _outer_layer_outside(values, grid.voxel)
    cells = int(np.prod(cells_per_axis))
    return Sampled(grid, values, field.how, cells, cells - _kept_voxels(corners, cells_per_axis), evaluations,
                   _time.perf_counter() - started)


def _refine(cells: np.ndarray, shape) -> np.ndarray:
    """A level's per-cell array at the next level's resolution (each cell split in 2 per axis)."""
    for axis in range(cells.ndim):
        cells = np.repeat(cells, 2, axis=axis)
    return cells[tuple(slice(0, int(n)) for n in shape)]


def _upsample(leaves: np.ndarray, shape) -> np.ndarray:
    """Per grid point, the value of the leaf the point starts (the last leaf for the last points)."""
    index = [np.minimum(np.arange(n) // LEAF, leaves.shape[axis] - 1) for axis, n in enumerate(shape)]
    return leaves[np.ix_(*index)]


def _closed_cells(starts: np.ndarray) -> np.ndarray:
    """Points of kept leaves, from the points that start one: a point on a leaf boundary
    (index a multiple of LEAF) also belongs to the leaf before it."""
    needed = starts.copy()
    for axis in range(needed.ndim):
        boundary = [slice(None)] * needed.ndim
        before = [slice(None)] * needed.ndim
        boundary[axis] = slice(LEAF, None, LEAF)
        before[axis] = slice(LEAF - 1, -1, LEAF)
        target = needed[tuple(boundary)]
        source = needed[tuple(before)]
        count = min(target.shape[axis], source.shape[axis])
        part = [slice(None)] * needed.ndim
        part[axis] = slice(0, count)
        target[tuple(part)] |= source[tuple(part)]
    return needed


def _children(corners: np.ndarray, half: int, dim: int) -> np.ndarray:
    offsets = np.array(np.meshgrid(*[[0, half]] * dim, indexing="ij")).reshape(dim, -1).T
    return (corners[:, None, :] + offsets[None, :, :]).reshape(-1, dim)


def _kept_voxels(kept: np.ndarray, cells_per_axis: np.ndarray) -> int:
    if len(kept) == 0:
        return 0
    extent = np.minimum(kept + LEAF, cells_per_axis) - kept
    return int(np.sum(np.prod(extent, axis=1)))


def _outer_layer_outside(values: np.ndarray, voxel: float) -> None:
    """The grid's outer layer counts as outside: a shape cut by the bounds is closed by a cap."""
    for axis in range(values.ndim):
        for end in (0, -1):
            face = [slice(None)] * values.ndim
            face[axis] = end
            layer = values[tuple(face)]
            layer[layer <= 0] = np.float32(voxel * 1e-3)


@dataclass(frozen=True)
class Mesh:
    """An indexed triangle mesh, faces wound so that their normals point out of the shape."""

    vertices: np.ndarray  # (V, 3) float64
    faces: np.ndarray  # (F, 3) int64
    sampled: Sampled

    @property
    def volume(self) -> float:
        """The enclosed volume (divergence theorem; positive when the faces face outwards)."""
        a, b, c = (self.vertices[self.faces[:, i]] for i in range(3))
        return float(np.sum(np.einsum("ij,ij->i", a, np.cross(b, c))) / 6.0)


def triangulate(sampled: Sampled) -> Mesh:
    """Marching cubes over the sampled grid, oriented outwards."""
    from skimage.measure import marching_cubes

    grid = sampled.grid
    if not (np.any(sampled.values < 0) and np.any(sampled.values > 0)):
        return Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64), sampled)
    vertices, faces, _, _ = marching_cubes(sampled.values, level=0.0, spacing=(grid.voxel,) * 3,
                                           method="lewiner")
    vertices = vertices.astype(np.float64) + grid.origin
    faces = faces.astype(np.int64)
    mesh = Mesh(vertices, faces, sampled)
    if mesh.volume < 0:
        mesh = Mesh(vertices, faces[:, ::-1].copy(), sampled)
    return mesh


@dataclass(frozen=True)
class Outline:
    """A 2D scene's outline: closed polylines (marching squares), in scene coordinates."""

    loops: tuple[np.ndarray, ...]
    sampled: Sampled

    @property
    def area(self) -> float:
        """The enclosed area, holes subtracted (shoelace; loops wound counter-clockwise around
        the shape's inside, clockwise around its holes)."""
        return sum(_signed_area(loop) for loop in self.loops)


def trace_outline(sampled: Sampled) -> Outline:
    """Marching squares over the sampled 2D grid; outer loops counter-clockwise, holes clockwise
    (a loop inside an odd number of others bounds a hole: the grid's outer layer is outside)."""
    from skimage.measure import find_contours

    grid = sampled.grid
    loops = []
    for contour in find_contours(sampled.values.astype(np.float64), 0.0):
        loop = contour * grid.voxel + grid.origin
        if len(loop) > 1 and np.allclose(loop[0], loop[-1]):
            loop = loop[:-1]
        if len(loop) >= 3:
            loops.append(loop)
    oriented = []
    for i, loop in enumerate(loops):
        depth = sum(_contains(other, loop[0]) for j, other in enumerate(loops) if j != i)
        counter_clockwise = _signed_area(loop) > 0
        oriented.append(loop if counter_clockwise == (depth % 2 == 0) else loop[::-1])
    return Outline(tuple(oriented), sampled)


def _signed_area(loop: np.ndarray) -> float:
    x, y = loop[:, 0], loop[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _contains(loop: np.ndarray, point: np.ndarray) -> bool:
    """Even-odd point-in-polygon test."""
    x, y = loop[:, 0], loop[:, 1]
    x2, y2 = np.roll(x, -1), np.roll(y, -1)
    crosses = (y > point[1]) != (y2 > point[1])
    with np.errstate(divide="ignore", invalid="ignore"):
        at = x + (point[1] - y) * (x2 - x) / (y2 - y)
    return bool(np.count_nonzero(crosses & (point[0] < at)) % 2)


# The most grid points one run samples (a float32 value and a flag each, plus marching cubes' own).
MAX_GRID_POINTS = 1 << 28


class MeshRequestError(ValueError):
    """A request no mesher run could meet (a grid too large, bounds of the wrong size): bad usage."""


def parse_bounds(text: str, dim: int) -> Optional[Box]:
    """``auto`` (None: the analysis's box) or x0,y0[,z0],x1,y1[,z1]."""
    if text == "auto":
        return None
    try:
        numbers = [float(part) for part in text.split(",")]
    except ValueError:
        numbers = []
    if len(numbers) != 2 * dim or not all(map(math.isfinite, numbers)):
        raise MeshRequestError(f"--bounds takes auto or {2 * dim} numbers {_corners(dim)} for a {dim}D scene, "
                               f"not {text!r}")
    box = Box(tuple(numbers[:dim]), tuple(numbers[dim:]))
    if any(lo >= hi for lo, hi in zip(box.lo, box.hi)):
        raise MeshRequestError(f"--bounds {text}: each low corner coordinate must be below the high one")
    return box


def _corners(dim: int) -> str:
    return ",".join(f"{a}0" for a in "xyz"[:dim]) + "," + ",".join(f"{a}1" for a in "xyz"[:dim])


def unbounded_message(node: ShapeNode, dim: int) -> str:
    return (f"the scene is unbounded ({node.entry.name} extends to infinity), so sdflang mesh cannot choose "
            f"its bounds: give them with --bounds={_corners(dim)}")


def mesh_scene(scene: Scene, analysis: SceneAnalysis, bounds: Optional[Box] = None,
               resolution: Optional[int] = None, voxel: Optional[float] = None, time: float = 0.0,
               progress=None):
    """The scene's :class:`Mesh` (3D) or :class:`Outline` (2D) within ``bounds`` (default: the
    analysis's box, which must be finite: see :func:`unbounded_part`)."""
    box = bounds if bounds is not None else analysis.bbox
    if box.is_empty:
        raise MeshRequestError("the scene is empty (its bounding box holds nothing): there is nothing to mesh")
    if not box.is_bounded:
        raise MeshRequestError("the scene is unbounded: give --bounds")
    if voxel is not None and not voxel > 0:
        raise MeshRequestError(f"--voxel must be a positive size, not {voxel:g}")
    grid = Grid.around(box, resolution, voxel)
    if math.prod(grid.shape) > MAX_GRID_POINTS:
        raise MeshRequestError(f"a grid of {' x '.join(map(str, grid.shape))} points is too large to sample "
                               f"(at most {MAX_GRID_POINTS:,}): choose a smaller --resolution or a larger --voxel")
    sampled = sample(sound_field(scene, analysis, time), grid, progress)
    return triangulate(sampled) if scene.dim == 3 else trace_outline(sampled)
