"""Meshes from a scene: ``sdflang mesh`` (watertight triangle meshes of 3D scenes, SVG outlines
of 2D ones).

The field is sampled on a grid (:mod:`sdflang.mesh_sampling`), by the float64 reference in
numpy or on GL (:mod:`sdflang.mesh_gl`), skipping soundly what the analysis proves empty:
meshers that assume every field is 1-Lipschitz skip cells of a twist or a deform that hold
surface, and leave holes; this one does not.

The grid is then triangulated by dual contouring (:mod:`sdflang.mesh_dual`, the default) or
by one run of marching cubes (scikit-image's Lewiner variant) over the whole grid; either
gives one indexed mesh whose vertices are shared between neighbouring cells: closed and
consistently oriented (outward) when the shape lies inside the bounds, and closed by a cap
where the bounds cut it (the grid's outer layer counts as outside).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .analysis import SceneAnalysis
from .boxes import Box
# What the command and its tests use, from where it lives.
from .mesh_sampling import BATCH, Grid, Mesh, Sampled, SoundField, sample, sound_field  # noqa: F401
from .scene import Scene, ShapeNode, walk


def unbounded_part(scene: Scene, analysis: SceneAnalysis) -> Optional[ShapeNode]:
    """The first primitive (in file order) whose box is infinite, for an error that points at it."""
    for node in walk(scene.root):
        if isinstance(node, ShapeNode) and not node.children and not analysis.node(node).bbox.is_bounded:
            return node
    return None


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


METHODS = ("mc", "dc")
DEFAULT_METHOD = "dc"
EVALUATORS = ("numpy", "gl", "auto")
DEFAULT_EVALUATOR = "numpy"


def mesh_scene(scene: Scene, analysis: SceneAnalysis, bounds: Optional[Box] = None,
               resolution: Optional[int] = None, voxel: Optional[float] = None, time: float = 0.0,
               progress=None, method: str = DEFAULT_METHOD, evaluator: str = DEFAULT_EVALUATOR):
    """The scene's :class:`Mesh` (3D) or :class:`Outline` (2D) within ``bounds`` (default: the
    analysis's box, which must be finite: see :func:`unbounded_part`), by marching cubes
    (``method="mc"``) or dual contouring (``"dc"``, :mod:`sdflang.mesh_dual`), the grid sampled
    by the float64 reference (``evaluator="numpy"``) or on GL (``"gl"``, :mod:`sdflang.mesh_gl`;
    ``"auto"``: GL where a driver is found, else numpy). :class:`sdflang.gl.GLUnavailable`
    when ``"gl"`` finds no driver."""
    if method not in METHODS:
        raise MeshRequestError(f"--method takes {' or '.join(METHODS)}, not {method!r}")
    if evaluator not in EVALUATORS:
        raise MeshRequestError(f"--evaluator takes {', '.join(EVALUATORS)}, not {evaluator!r}")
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
    field = sound_field(scene, analysis, time)
    sampled = _sample_with(evaluator, scene, analysis, field, grid, time, progress)
    if scene.dim == 2:
        return trace_outline(sampled)
    if method == "dc":
        from .mesh_dual import dual_contour

        return dual_contour(sampled, field.evaluate, progress)
    return triangulate(sampled)


def _sample_with(evaluator: str, scene: Scene, analysis: SceneAnalysis, field: SoundField, grid: Grid,
                 time: float, progress) -> Sampled:
    if evaluator == "numpy":
        return sample(field, grid, progress)
    from . import gl
    from .mesh_gl import GLField

    try:
        on_gl = GLField(scene, analysis, field, grid, time)
    except gl.GLUnavailable:
        if evaluator == "gl":
            raise
        return sample(field, grid, progress)
    try:
        return sample(on_gl.field, grid, progress)
    finally:
        on_gl.release()
