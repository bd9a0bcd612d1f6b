"""The culling grid of large unions (marcher(form: grid), sdflang.cull_grid) against the flat form.

Truths: the float64 reference evaluator (sdflang.reference) of each operand and of the scene as
written, and the flat form's own GL values. The grid's claim: at every point its field is
min(flat field, margin) -- the flat field wherever that is below the margin, a lower bound of
the distance elsewhere -- where the margin is the cell's (or the distance to the grid's box,
where larger). The model test reads the grid's data with its own lookup, in float64; the GL tests
run the generated GLSL on real GL (llvmpipe where no GPU).
"""

from __future__ import annotations

import numpy as np
import pytest

import sdflang
from sdflang import cull_grid, gl, reference

COUNT = 100_000
TOLERANCE = 1e-5


def _random_union(count: int, seed: int, extra: str = "", tagged: bool = False, spread: float = 0.6) -> str:
    """``count`` small exact primitives (spheres, boxes, tori, capsules) at random places and sizes."""
    rng = np.random.default_rng(seed)
    shapes = []
    for index in range(count):
        x, y, z = rng.uniform(-spread, spread, 3)
        r = rng.uniform(0.02, 0.08)
        kind = index % 4
        shape = (f"sphere({r:.4f})" if kind == 0 else f"box(({r:.4f}, {r * 0.7:.4f}, {r * 1.3:.4f}))" if kind == 1
                 else f"torus({r:.4f}, {r * 0.3:.4f})" if kind == 2 else f"capsule((0, 0, 0), (0, {r:.4f}, 0), {r * 0.4:.4f})")
        tag = f" @ id {index % 3 + 1}" if tagged else ""
        shapes.append(f"translate({shape}, ({x:.4f}, {y:.4f}, {z:.4f})){tag}")
    return "union(\n    " + ",\n    ".join(shapes) + f"{extra}\n)\n"


def _points(seed: int, half: float = 1.0) -> np.ndarray:
    """Points in and around the operands, a share of them outside the grid's box."""
    return np.random.default_rng(seed).uniform(-half, half, (COUNT, 3))


def _margin(grid: cull_grid.CullGrid, points: np.ndarray) -> np.ndarray:
    """The margin at each point by the grid's data: the cell's, or the distance to its box."""
    lo, hi = np.array(grid.bounds.lo), np.array(grid.bounds.hi)
    outside = np.linalg.norm(np.maximum(np.maximum(lo - points, points - hi), 0.0), axis=1)
    return np.maximum(np.array(grid.margins)[grid.cell_of(points)], outside)


def _grid_of(text: str) -> tuple:
    result = sdflang.compile(text, target="sdf")
    grids = cull_grid.scene_grids(result.scene, result.analysis, result.plan.corrections)
    return result, grids[id(result.scene.root)]


def test_the_grids_lists_and_margins_give_the_flat_field_below_the_margin():
    """Float64 model of the lookup: at every point, min over the cell's operands (and the
    operands outside the grid) and the margin is exactly min(flat, margin); a large share of
    the points is below the margin."""
    result, grid = _grid_of(_random_union(160, 1, extra=",\n    plane((0, 1, 0), -0.7)"))
    root = result.scene.root
    assert grid.always == (160,) and grid.operands == 160 and len(grid.kinds) == 4
    points = _points(1, 1.2)
    each = np.array([reference.distance(child, points) for child in root.children])
    flat = each.min(axis=0)
    numbered = [index for kind in grid.kinds for index in kind.members]
    culled = np.full(len(points), np.inf)
    for index in grid.always:
        culled = np.minimum(culled, each[index])
    cells = grid.cell_of(points)
    for cell in np.unique(cells):
        at = cells == cell
        for number in grid.rows[grid.starts[cell]:grid.starts[cell + 1]]:
            culled[at] = np.minimum(culled[at], each[numbered[number], at])
    margin = _margin(grid, points)
    culled = np.minimum(culled, margin)
    np.testing.assert_array_equal(culled, np.minimum(flat, margin))
    assert 0.2 < np.mean(flat < margin) < 0.9
    assert np.min(grid.margins) >= grid.reach > 0
    assert grid.mean_list < 40  # the point of it: far fewer than 160 operands per evaluation


def test_every_solid_is_listed_by_the_cells_it_touches():
    """Inside any operand the flat field is negative, below every margin: the cell lists it."""
    result, grid = _grid_of(_random_union(64, 2))
    points = _points(2, 0.7)
    flat = reference.distance(result.scene, points)
    inside = flat < 0
    assert inside.sum() > 1000
    assert np.all(_margin(grid, points)[inside] > 0)


def test_small_unions_and_non_exact_operands_stay_out_of_the_grid():
    result = sdflang.compile(_random_union(10, 3), target="sdf")
    assert cull_grid.scene_grids(result.scene, result.analysis, result.plan.corrections) == {}
    # An ellipsoid is a bound, not exact outside: evaluated at every point, not through the grid.
    text = _random_union(40, 4, extra=",\n    translate(ellipsoid((0.1, 0.2, 0.3)), (0, 0.5, 0))")
    result, grid = _grid_of(text)
    assert grid.always == (40,) and grid.operands == 40


def test_the_margin_stays_above_the_hit_tolerance():
    """Margins are never taken for a hit: at least twice epsilon at the grid's far corner."""
    text = "marcher(epsilon: 0.01)\n" + _random_union(200, 5)
    result, grid = _grid_of(text)
    eye = np.array([0.0, 0.0, -1.0])
    far = np.linalg.norm(np.maximum(np.abs(eye - np.array(grid.bounds.lo)), np.abs(eye - np.array(grid.bounds.hi))))
    assert min(grid.margins) >= 2 * 0.01 * far * (1 - 1e-5)
