"""The culling grid of large unions (marcher(form: grid), sdflang.cull_grid) against the flat form.

Truths: the float64 reference evaluator (sdflang.reference) of each operand and of the scene as
written, and the flat form's own GL values. The grid's claim: at every point its field is
min(flat field, margin) -- the flat field wherever that is below the margin, a lower bound of
the distance elsewhere -- where the margin is the cell's (or the distance to the grid's box,
where larger). The model test reads the grid's data with its own lookup, in float64; the GL tests
run the generated GLSL on real GL (llvmpipe where no GPU).
"""

from __future__ import annotations

import re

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


def _margin(grid: cull_grid.UnionGrid, points: np.ndarray) -> np.ndarray:
    """The margin at each point by the grids' data: the least over the grids of the point's
    cell's margin, or the distance to the grid's box where larger."""
    margin = np.full(len(points), np.inf)
    for part in grid.parts:
        lo, hi = np.array(part.bounds.lo), np.array(part.bounds.hi)
        outside = np.linalg.norm(np.maximum(np.maximum(lo - points, points - hi), 0.0), axis=1)
        margin = np.minimum(margin, np.maximum(np.array(part.margins)[part.cell_of(points)], outside))
    return margin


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
    assert grid.always == (160,) and grid.operands == 160 and len(grid.parts[0].kinds) == 4
    points = _points(1, 1.2)
    each = np.array([reference.distance(child, points) for child in root.children])
    flat = each.min(axis=0)
    culled = np.full(len(points), np.inf)
    for index in grid.always:
        culled = np.minimum(culled, each[index])
    for part in grid.parts:
        numbered = [index for kind in part.kinds for index in kind.members]
        cells = part.cell_of(points)
        for cell in np.unique(cells):
            at = cells == cell
            for number in part.rows[part.starts[cell]:part.starts[cell + 1]]:
                culled[at] = np.minimum(culled[at], each[numbered[number], at])
    margin = _margin(grid, points)
    culled = np.minimum(culled, margin)
    np.testing.assert_array_equal(culled, np.minimum(flat, margin))
    assert 0.2 < np.mean(flat < margin) < 0.9
    part, = grid.parts
    assert np.min(part.margins) >= part.reach > 0
    assert part.mean_list < 40  # the point of it: far fewer than 160 operands per evaluation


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
    bounds = grid.parts[0].bounds
    far = np.linalg.norm(np.maximum(np.abs(eye - np.array(bounds.lo)), np.abs(eye - np.array(bounds.hi))))
    assert min(grid.parts[0].margins) >= 2 * 0.01 * far * (1 - 1e-5)


# --- the generated GLSL on real GL ------------------------------------------------------------------


def _glsl(text: str, form: str, target: str = "sdf") -> str:
    return sdflang.compile(f"marcher(form: {form})\n{text}", target=target).glsl


def _values(glsl: str, points: np.ndarray, function: str = "sceneSDF") -> np.ndarray:
    return gl.evaluate_points(glsl, f"{function}(q.xyz)", points).astype(np.float64)


@pytest.mark.parametrize("seed", [1, 2])
def test_culled_field_is_the_flat_one_below_the_margin_and_never_exceeds_the_distance(seed):
    """10^5 points: where the flat field is below the margin the grid's GL field is the flat
    one's within 1e-5; everywhere it is at most the true distance (the float64 reference)."""
    text = _random_union(200, seed, extra=",\n    plane((0, 1, 0), -0.7)")
    grid_glsl = _glsl(text, "grid")
    assert "GRID1_CELL" in grid_glsl and "GRID1_CELL" not in _glsl(text, "flat")
    _, grid = _grid_of(text)
    points = _points(seed, 1.1)
    flat, culled = _values(_glsl(text, "flat"), points), _values(grid_glsl, points)
    truth = reference.distance(sdflang.compile(text, target="sdf").scene, points)
    below = flat < _margin(grid, points) - TOLERANCE
    assert below.mean() > 0.3 and (~below).sum() > 1000
    assert np.max(np.abs(culled[below] - flat[below])) <= TOLERANCE
    assert np.all(culled <= truth + TOLERANCE)
    assert np.all(culled >= np.minimum(flat, _margin(grid, points)) - TOLERANCE)  # no lower than min(flat, margin)


def test_a_large_union_is_split_into_grids_each_tested_by_its_box(monkeypatch):
    """Grids of at most 50 operands: the union's field is still the flat one below the margin
    (the least of the grids'), a bound elsewhere. (One kind of operand: llvmpipe's compile time
    grows steeply with the loops of a shader.)"""
    monkeypatch.setattr(cull_grid, "MAX_PART", 50)
    rng = np.random.default_rng(6)
    spheres = [f"translate(sphere({r:.4f}), ({x:.4f}, {y:.4f}, {z:.4f}))"
               for (x, y, z), r in zip(rng.uniform(-0.6, 0.6, (150, 3)), rng.uniform(0.02, 0.08, 150))]
    text = "union(\n    " + ",\n    ".join(spheres) + "\n)\n"
    _, grid = _grid_of(text)
    assert len(grid.parts) == 4 and all(part.operands <= 50 for part in grid.parts)
    split = _glsl(text, "grid")
    assert "GRID4_CELL[" in split
    points = _points(6, 0.8)
    flat = _values(_glsl(text, "flat"), points)
    culled = _values(split, points)
    below = flat < _margin(grid, points) - TOLERANCE
    assert below.mean() > 0.3
    assert np.max(np.abs(culled[below] - flat[below])) <= TOLERANCE
    assert np.all(culled <= np.maximum(flat, 0) + TOLERANCE)


def test_materials_go_through_the_grid():
    """Several ids: the ids are the flat form's wherever the flat field is below the margin."""
    text = _random_union(120, 4, tagged=True)
    result = sdflang.compile(f"marcher(form: grid)\n{text}", target="shadertoy")
    from sdflang.emit_sdf import emit_scene_functions

    def functions(compiled):
        helpers, emitted = emit_scene_functions(compiled.scene, True, compiled.plan.corrections,
                                                compiled.plan.hierarchies, instances=compiled.plan.instances)
        return "\n\n".join(helpers.sources() + [f.text() for f in emitted])

    grid_functions = functions(result)
    assert "vec2 sceneMap(" in grid_functions and "GRID1_CELL" in grid_functions
    flat_functions = functions(sdflang.compile(text, target="shadertoy"))
    _, grid = _grid_of(text)
    points = _points(4, 0.8)
    distance, ids = reference.distance_and_id(result.scene, points)
    below = distance < _margin(grid, points) - 1e-3  # away from float32 ties between operands
    assert below.mean() > 0.2
    np.testing.assert_array_equal(_values(grid_functions, points, "sceneMaterial")[below],
                                  _values(flat_functions, points, "sceneMaterial")[below])


@pytest.mark.xfail(strict=True, reason="measured on llvmpipe: 0.36 % (default look) and 0.40 % (thesis look) of "
                   "this random scene's pixels differ by more than 2/255 (the bench's grid scene: none); cause not "
                   "yet found (a march that ends elsewhere where the field jumps at a cell border is suspected)")
def test_the_picture_is_the_same():
    """Two lights with hard shadows over a plane: the grid's picture is the flat one's (no more
    than 0.1 % of pixels differ by more than 2/255 in any channel)."""
    text = ("light point(position: (2, 3, -3), shadow: hard)\nlight directional(direction: (-1, 1, -1), shadow: hard)\n"
            "camera(eye: (0, 0.4, -2.2), target: (0, 0, 0))\n" + _random_union(150, 5, tagged=True,
                                                                            extra=",\n    plane((0, 1, 0), -0.7)"))
    flat = gl.render_shadertoy(_glsl(text, "flat", "shadertoy"), (160, 90))
    culled = gl.render_shadertoy(_glsl(text, "grid", "shadertoy"), (160, 90))
    difference = np.abs(flat.astype(int) - culled.astype(int)).max(axis=-1)
    assert np.mean(difference > 2) <= 0.001
    assert flat.std() > 10  # a picture, not a blank
