"""Sampling a scene's field on a grid for ``sdflang mesh`` (:mod:`sdflang.mesh`), skipping the
cells that the analysis proves empty, and the mesh type every mesher returns.

The field the mesher samples is a *bound* — it never exceeds the distance to the surface —
so a cell whose centre has ``|f| > r``, r the cell's half-diagonal, holds no surface and is not
refined. Which field is a bound depends on the scene (:func:`sound_field`): the field as
written when it is exact or a bound, the analysis's locally corrected field when the scene
needs a correction, and the field divided by the scene's L otherwise.

The kept cells' grid points get their true values; every other grid point gets a value of the
sign its skipped cell was proved to have.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from . import reference
from .analysis import SceneAnalysis
from .boxes import Box
from .scene import Scene


# The octree's cells tested at their centres are refined down to cubes of LEAF voxels a side,
# then split into single voxels tested at a corner (sample relies on LEAF being 2).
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
    # How the field is made from the scene's: with the analysis's local corrections or not, and
    # divided by what (what a GL evaluator must reproduce: :mod:`sdflang.mesh_gl`).
    corrected: bool = False
    divisor: float = 1.0
    # How much an evaluated value may differ from the field's true value (float32 rounding on
    # GL; 0 for the float64 reference): a cell is skipped only when |f| exceeds its radius by it.
    margin: float = 0.0


def sound_field(scene: Scene, analysis: SceneAnalysis, time: float = 0.0) -> SoundField:
    """The field to sample: a bound of the distance wherever the analysis can make one."""
    kind = analysis.sdf_exactness("auto")
    if kind in ("exact", "bound"):
        return SoundField(lambda p: reference.distance(scene, p, time), kind, True)
    if kind == "corrected":
        corrections = analysis.corrections("auto")
        return SoundField(lambda p: reference.distance(scene, p, time, corrections), kind, True, corrected=True)
    lipschitz = analysis.lipschitz
    if math.isfinite(lipschitz) and lipschitz > 0:
        return SoundField(lambda p: reference.distance(scene, p, time) / lipschitz,
                          f"divided by L = {lipschitz:.4g}", True, divisor=lipschitz)
    return SoundField(lambda p: reference.distance(scene, p, time), "no skipping (L unbounded)", False)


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
    cells_skipped: int  # voxels inside cells proved empty, whose other points were not evaluated for them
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
    cover the grid down to cells of :data:`LEAF` voxels, each tested at its centre, then to
    single voxels, each tested at the corner it shares with its parent; every cell proved
    empty is skipped. A grid point's value is computed once: the cells' centres and corners
    are grid points, and their values are kept for the grid."""
    started = _time.perf_counter()
    dim = len(grid.shape)
    cells_per_axis = np.array(grid.shape) - 1
    size = LEAF * (1 << max(0, math.ceil(math.log2(max(1, int(np.max(-(-cells_per_axis // LEAF))))))))
    # The proved sign of each cell of the current level (+1 outside, -1 inside, 0 undecided).
    signs = np.zeros(tuple(-(-cells_per_axis // size)), dtype=np.int8)
    corners = np.zeros((1, dim), dtype=np.int64)
    known = _KnownValues(grid)
    while True:
        if field.skips:
            centres = np.minimum(corners + size // 2, cells_per_axis)
            values = known.evaluate(field, known.linear(centres))
            # The centre is clamped into the grid for a cell that the grid's edge cuts short: it
            # stays within half a cell, per axis, of every point of the cell inside the grid.
            radius = math.sqrt(dim) * size * grid.voxel
            empty = np.abs(values) > _radius_bound(radius / 2.0) + field.margin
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
    # The last level: the 1-voxel cells of the kept cells. A voxel with a corner q at which
    # |f(q)| exceeds its diagonal holds no surface. Each voxel of a LEAF = 2 cell has one of
    # the cell's corners as its own, so these tests cost the cell's corners, which the grid
    # needs anyway wherever a neighbouring voxel is kept.
    voxels = _children(corners, 1, dim)
    voxels = voxels[np.all(voxels < cells_per_axis, axis=1)]
    # The proved sign of each voxel (0: kept), from its cell's and from the last level's tests.
    voxel_signs = _refine(signs, cells_per_axis)
    if field.skips and len(voxels):
        tested = voxels + (voxels - (voxels // LEAF) * LEAF)  # the parent's corner on the voxel's side
        at_corner = known.evaluate(field, known.linear(tested))
        empty = np.abs(at_corner) > _radius_bound(math.sqrt(dim) * grid.voxel) + field.margin
        voxel_signs[tuple(voxels[empty].T)] = np.where(at_corner[empty] > 0, 1, -1)
        voxels = voxels[~empty]
    needed = np.flatnonzero(_closed_voxels(voxel_signs == 0) & ~known.evaluated.reshape(grid.shape))
    if progress is not None:
        progress.reset(total=len(needed))
    known.evaluate(field, needed, progress)
    # Every other grid point gets the sign its skipped cells were proved to have (all the cells
    # around a point that are proved empty agree: the point is in each one's empty ball).
    values = _point_signs(voxel_signs).astype(np.float32)
    values *= np.float32(grid.voxel)
    np.copyto(values, known.values.reshape(grid.shape), where=known.evaluated.reshape(grid.shape))
    _outer_layer_outside(values, grid.voxel)
    cells = int(np.prod(cells_per_axis))
    return Sampled(grid, values, field.how, cells, cells - len(voxels), known.evaluations,
                   _time.perf_counter() - started)


def _radius_bound(radius: float) -> float:
    """A value whose magnitude exceeds this proves a cell of that half-diagonal empty (with a
    margin for the rounding of the radius itself)."""
    return radius * (1.0 + 1e-9) + 1e-12


class _KnownValues:
    """The field's values at grid points, each evaluated once; points are given by their
    index in the flattened grid."""

    def __init__(self, grid: Grid):
        self.grid = grid
        self.values = np.empty(int(np.prod(grid.shape)), dtype=np.float32)  # meaningful where evaluated
        self.evaluated = np.zeros(len(self.values), dtype=bool)
        self.evaluations = 0

    def linear(self, points: np.ndarray) -> np.ndarray:
        return np.ravel_multi_index(tuple(points.T), self.grid.shape)

    def evaluate(self, field: SoundField, linear: np.ndarray, progress=None) -> np.ndarray:
        """The values at the given grid points, as float32, evaluating those not yet known; a
        value of exactly 0 is stored as the smallest positive float32, so that no vertex falls
        on a grid point."""
        fresh = linear[~self.evaluated[linear]]
        if len(fresh):
            if len(fresh) > len(self.values) // 64:
                marks = np.zeros(len(self.values), dtype=bool)
                marks[fresh] = True
                fresh = np.flatnonzero(marks)
            else:
                fresh = np.sort(fresh)
                fresh = fresh[np.concatenate([[True], fresh[1:] != fresh[:-1]])]
            index = np.stack(np.unravel_index(fresh, self.grid.shape), axis=1)
            computed = _evaluate(field, self.grid.points(index.astype(np.float64)), progress)
            computed[computed == 0.0] = np.finfo(np.float32).tiny
            self.values[fresh] = computed
            self.evaluated[fresh] = True
            self.evaluations += len(fresh)
        return self.values[linear]


def _refine(cells: np.ndarray, shape) -> np.ndarray:
    """A level's per-cell array at the next level's resolution (each cell split in 2 per axis)."""
    for axis in range(cells.ndim):
        cells = np.repeat(cells, 2, axis=axis)
    return cells[tuple(slice(0, int(n)) for n in shape)]


def _point_signs(voxel_signs: np.ndarray) -> np.ndarray:
    """Per grid point, the nonzero sign of a voxel it is a corner of (0 where there is none)."""
    points = np.zeros(tuple(n + 1 for n in voxel_signs.shape), dtype=np.int8)
    points[tuple(slice(0, n) for n in voxel_signs.shape)] = voxel_signs
    for axis in range(voxel_signs.ndim):
        after = [slice(None)] * voxel_signs.ndim
        before = [slice(None)] * voxel_signs.ndim
        after[axis], before[axis] = slice(1, None), slice(0, -1)
        target = points[tuple(after)]
        np.copyto(target, points[tuple(before)].copy(), where=target == 0)
    return points


def _closed_voxels(kept: np.ndarray) -> np.ndarray:
    """The grid points at a corner of a kept voxel (one more point per axis than voxels)."""
    points = np.zeros(tuple(n + 1 for n in kept.shape), dtype=bool)
    points[tuple(slice(0, n) for n in kept.shape)] = kept
    for axis in range(kept.ndim):
        after = [slice(None)] * kept.ndim
        before = [slice(None)] * kept.ndim
        after[axis], before[axis] = slice(1, None), slice(0, -1)
        points[tuple(after)] |= points[tuple(before)].copy()
    return points


def _children(corners: np.ndarray, half: int, dim: int) -> np.ndarray:
    offsets = np.array(np.meshgrid(*[[0, half]] * dim, indexing="ij")).reshape(dim, -1).T
    return (corners[:, None, :] + offsets[None, :, :]).reshape(-1, dim)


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
