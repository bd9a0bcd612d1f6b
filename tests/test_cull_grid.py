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
from random_unions import random_union, scene_functions

COUNT = 100_000
TOLERANCE = 1e-5


def _random_union(count: int, seed: int, **options) -> str:
    """The grid tests' unions: primitives of sizes up to 0.08."""
    return random_union(count, seed, largest=0.08, **options)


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


def test_at_the_cells_borders_the_field_stays_below_the_distance():
    """10^5 points within 1e-5 of a cell's face, where the GLSL's float32 lookup may pick either
    neighbouring cell: the field is at most the true distance (float64 reference), and at least
    min(flat, the least margin of the cells around the point) -- the flat field wherever it is
    below that margin."""
    text = _random_union(150, 5, extra=",\n    plane((0, 1, 0), -0.7)")
    _, grid = _grid_of(text)
    part, = grid.parts
    origin, cell, counts = (np.array(v, dtype=np.float64) for v in (part.origin, part.cell, part.counts))
    rng = np.random.default_rng(7)
    points = origin + rng.uniform(0, 1, (COUNT, 3)) * counts * cell
    axis = rng.integers(0, 3, COUNT)
    face = origin[axis] + rng.integers(0, counts[axis] + 1) * cell[axis]
    points[np.arange(COUNT), axis] = face + rng.uniform(-1e-5, 1e-5, COUNT)
    culled = _values(_glsl(text, "grid"), points)
    flat = _values(_glsl(text, "flat"), points)
    truth = reference.distance(sdflang.compile(text, target="sdf").scene, points)
    around = np.min([_margin(grid, points + step * np.eye(3)[a]) for a in range(3) for step in (-2e-5, 0.0, 2e-5)], axis=0)
    assert np.all(culled <= truth + TOLERANCE)
    assert np.all(culled >= np.minimum(flat, around) - TOLERANCE)
    below = flat < around - TOLERANCE
    assert below.mean() > 0.2
    assert np.max(np.abs(culled[below] - flat[below])) <= TOLERANCE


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


def _array_elements(glsl: str) -> int:
    return sum(int(count) for count in re.findall(r"const i?vec4 \w+\[(\d+)\]", glsl))


def test_the_grids_data_fits_the_drivers_constant_space_and_the_rest_goes_through_the_hierarchy():
    """4,999 primitives (a 10,000-node scene; 2 x 10^4 points near them): the grids' arrays take at most MAX_DATA vec4
    elements (within llvmpipe's 4,096-vec4 uniform space, past which Mesa's link took minutes:
    7,069 elements did not link in 120 s), the groups past it go through the hierarchy, and
    the field is still min(flat, margin) of the grids kept, never above the true distance."""
    from sdflang.compile_bench import grid_primitives

    text = "union(\n    plane((0, 1, 0), -0.5),\n" + ",\n".join(grid_primitives(4999)) + "\n)\n"
    result, grid = _grid_of(text)
    glsl = _glsl(text, "grid")
    assert 3_000 < _array_elements(glsl) <= cull_grid.MAX_DATA < 4_096
    assert 2_000 < grid.operands < 4_999 and grid.always == (0,) and grid.overflow.root.size == 4_999 - grid.operands
    rng = np.random.default_rng(8)
    points = np.column_stack([rng.uniform(-0.5, 0.5, 20_000), rng.uniform(-0.5, 0.5, 20_000), rng.uniform(0.4, 0.6, 20_000)])
    culled = _values(glsl, points)
    truth = reference.distance(result.scene, points)
    below = truth < _margin(grid, points) - TOLERANCE
    assert below.mean() > 0.3
    assert np.max(np.abs(culled[below] - truth[below])) <= TOLERANCE
    assert np.all(culled <= truth + TOLERANCE)


# --- the groups past the data budget, through a bounding volume hierarchy ----------------------------


@pytest.fixture
def small_budget(monkeypatch):
    """Grids of at most 40 operands and 120 vec4 of data in all: a union of 150 or 200 operands
    keeps one grid, and the groups past the budget go through the hierarchy."""
    monkeypatch.setattr(cull_grid, "MAX_PART", 40)
    monkeypatch.setattr(cull_grid, "MAX_DATA", 120)


def _members(group) -> list[int]:
    return list(group.members) + [index for part in group.parts for index in _members(part)]


def _groups(group) -> int:
    return 1 + sum(_groups(part) for part in group.parts)


def test_the_groups_past_the_budget_are_a_hierarchy_after_the_grids(small_budget):
    """Every grid operand once, in a grid or in the hierarchy; the hierarchy's box tests come
    after the grid's loops in the GLSL (so that the distance so far is already small near the
    grid's surfaces), and the operands that are no grid operands (the plane) before them."""
    text = _random_union(200, 1, extra=",\n    plane((0, 1, 0), -0.7)")
    _, grid = _grid_of(text)
    assert grid.always == (200,) and len(grid.parts) == 1
    overflow = _members(grid.overflow.root)
    grid_members = [index for kind in grid.parts[0].kinds for index in kind.members]
    assert sorted(overflow + grid_members) == list(range(200)) and len(overflow) == 175
    glsl = _glsl(text, "grid")
    scene = glsl[glsl.index("float sceneSDF(vec3 p) {"):]
    assert scene.index("sdPlane(p, ") < scene.index("GRID1_CELL[") < scene.index("if (dBounds3(p, ")
    assert scene.count("if (dBounds3(p, ") == _groups(grid.overflow.root)  # a box test for each group


@pytest.mark.parametrize("seed", [1, 2])
def test_past_the_budget_the_field_is_still_the_flat_one_below_the_margin(small_budget, seed):
    """10^5 points: with most of the union in the hierarchy, outside every solid the GL field is
    still the flat one within 1e-5 wherever that is below the grid's margin; inside, it keeps the
    sign and is at most as deep as the flat field (the tree form's bound: a group is skipped once
    the value so far is negative); outside, never above the true distance (the float64
    reference); never below min(flat, margin)."""
    text = _random_union(200, seed, extra=",\n    plane((0, 1, 0), -0.7)")
    _, grid = _grid_of(text)
    assert grid.overflow.root.size > 150
    grid_glsl = _glsl(text, "grid")
    points = _points(seed, 1.1)
    flat, culled = _values(_glsl(text, "flat"), points), _values(grid_glsl, points)
    truth = reference.distance(sdflang.compile(text, target="sdf").scene, points)
    margin = _margin(grid, points)
    below = (flat > 0) & (flat < margin - TOLERANCE)
    assert below.mean() > 0.3 and (~below).sum() > 1000
    assert np.max(np.abs(culled[below] - flat[below])) <= TOLERANCE
    inside = flat < -TOLERANCE
    assert inside.sum() > 1000
    assert np.all(culled[inside] < 0) and np.all(culled[inside] >= flat[inside] - TOLERANCE)
    assert np.all(culled[truth > 0] <= truth[truth > 0] + TOLERANCE)
    assert np.all(culled >= np.minimum(flat, margin) - TOLERANCE)


def test_past_the_budget_the_ids_are_the_flat_ones(small_budget):
    """Several ids, most operands in the hierarchy: the ids are the flat form's outside the solids
    wherever the flat field is below the margin."""
    text = _random_union(150, 4, tagged=True)
    result = sdflang.compile(f"marcher(form: grid)\n{text}", target="shadertoy")
    grid_functions = scene_functions(result)
    assert "GRID1_CELL" in grid_functions and "GRID2_CELL" not in grid_functions and "dBounds3(p, " in grid_functions
    flat_functions = scene_functions(sdflang.compile(f"marcher(form: flat)\n{text}", target="shadertoy"))
    _, grid = _grid_of(text)
    points = _points(4, 0.8)
    distance, _ = reference.distance_and_id(result.scene, points)
    # Outside the solids (inside, a group is skipped once the value so far is negative: the id is
    # that of a solid that holds the point, not always the deepest's) and away from float32 ties.
    below = (distance > 0) & (distance < _margin(grid, points) - 1e-3)
    assert below.mean() > 0.2
    np.testing.assert_array_equal(_values(grid_functions, points, "sceneMaterial")[below],
                                  _values(flat_functions, points, "sceneMaterial")[below])


def _raw_cost(text: str, size=(64, 36)) -> np.ndarray:
    """The cost view's raw channels: primitive evaluations, hit, steps, primitives."""
    result = sdflang.compile(text, target="shadertoy", view="cost")
    return gl.render_shadertoy("#define SDF_RAW\n" + result.glsl, size, float_output=True).astype(np.float64)


def test_past_the_budget_the_groups_are_culled(small_budget):
    """The cost view: evaluated at every point, the 175 operands past the budget would cost 175
    primitive evaluations per scene evaluation (the march's steps and the normal's 4 at a hit);
    through the hierarchy they cost a third of it at most (measured: 35 primitive evaluations per
    scene evaluation for the whole union of 200, 177 with those operands flat)."""
    text = "camera(eye: (0, 0, -2), target: (0, 0, 0))\n" + _random_union(200, 1)
    cost = _raw_cost("marcher(form: grid)\n" + text)
    hit, steps = cost[..., 1] > 0.5, cost[..., 2]
    assert hit.mean() > 0.1 and np.all(cost[..., 3] == 200)
    evaluations = steps + 4 * hit
    assert cost[..., 0].sum() < 175 / 3 * evaluations.sum()


def test_past_the_budget_the_picture_is_the_flat_one(small_budget):
    """As test_the_picture_is_the_same_but_where_the_hit_tolerance_lets_the_marches_end, with most
    operands in the hierarchy: at most 0.6 % of the pixels differ by more than 2/255, none at a
    strict hit tolerance."""
    text = _shadowed_scene()
    _, grid = _grid_of(text)
    assert grid.overflow.root.size > 100
    flat, culled = (_picture(text, f"form: {form}") for form in ("flat", "grid"))
    assert flat.std() > 10
    assert np.mean(_differ(flat, culled)) <= 0.006
    strict_flat, strict_culled = (_picture(text, f"{STRICT}form: {form}") for form in ("flat", "grid"))
    assert not _differ(strict_flat, strict_culled).any()


def test_ten_thousand_primitives_are_four_grids_and_a_hierarchy_of_the_rest():
    """The big-scenes scene at 10,000 primitives (Python only: llvmpipe takes minutes to link it):
    every primitive once, in a grid or in the hierarchy; the grids' data within MAX_DATA; a box
    test per group of the hierarchy in the scene function, after the grids."""
    from sdflang.compile_bench import grid_primitives

    text = "marcher(form: grid)\nunion(\n    plane((0, 1, 0), -0.5),\n" + ",\n".join(grid_primitives(10_000)) + "\n)\n"
    result = sdflang.compile(text)
    (grid,) = result.plan.instances.values()
    in_grids = [index for part in grid.parts for kind in part.kinds for index in kind.members]
    assert grid.always == (0,) and len(grid.parts) == 4
    assert sorted(in_grids + _members(grid.overflow.root)) == list(range(1, 10_001))
    assert grid.overflow.root.size == 7_500
    assert _array_elements(result.glsl) <= cull_grid.MAX_DATA
    scene = result.glsl[result.glsl.index("float sceneSDF(vec3 p) {"):]
    scene = scene[:scene.index("\n}\n")]
    assert scene.count("if (dBounds3(p, ") == _groups(grid.overflow.root)
    assert scene.rindex("GRID4_CELL[") < scene.index("if (dBounds3(p, ")


def test_materials_go_through_the_grid():
    """Several ids: the ids are the flat form's wherever the flat field is below the margin."""
    text = _random_union(120, 4, tagged=True)
    result = sdflang.compile(f"marcher(form: grid)\n{text}", target="shadertoy")
    grid_functions = scene_functions(result)
    assert "vec2 sceneMap(" in grid_functions and "GRID1_CELL" in grid_functions
    flat_functions = scene_functions(sdflang.compile(f"marcher(form: flat)\n{text}", target="shadertoy"))
    assert "GRID1_CELL" not in flat_functions
    _, grid = _grid_of(text)
    points = _points(4, 0.8)
    distance, ids = reference.distance_and_id(result.scene, points)
    below = distance < _margin(grid, points) - 1e-3  # away from float32 ties between operands
    assert below.mean() > 0.2
    np.testing.assert_array_equal(_values(grid_functions, points, "sceneMaterial")[below],
                                  _values(flat_functions, points, "sceneMaterial")[below])


SHADOWED = ("light point(position: (2, 3, -3), shadow: hard)\nlight directional(direction: (-1, 1, -1), shadow: hard)\n"
            "camera(eye: (0, 0.4, -2.2), target: (0, 0, 0))\n")
PICTURE = (160, 90)
# A hit tolerance and step limit at which both forms' marches end on the surface itself (0.001
# is the default; at 0.00003 no pixel of this scene differs any more, measured on llvmpipe).
STRICT = "epsilon: 0.00003, steps: 1024, "


def _shadowed_scene(look: str = "") -> str:
    """150 tagged operands over a plane, lit by two lights with hard shadows."""
    return look + SHADOWED + _random_union(150, 5, tagged=True, extra=",\n    plane((0, 1, 0), -0.7)")


def _picture(text: str, marcher: str, view: str = None) -> np.ndarray:
    """The shader's picture (ints) or, with ``view``, the view's raw float channels."""
    result = sdflang.compile(f"marcher({marcher})\n{text}", target="shadertoy", view=view)
    if view is None:
        return gl.render_shadertoy(result.glsl, PICTURE).astype(int)
    return gl.render_shadertoy("#define SDF_RAW\n" + result.glsl, PICTURE, float_output=True).astype(np.float64)


def _differ(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Pixels that differ by more than 2/255 in any channel."""
    return np.abs(a - b).max(axis=-1) > 2


@pytest.mark.parametrize("look", ["", "look(style: thesis)\n"])
def test_the_picture_is_the_same_but_where_the_hit_tolerance_lets_the_marches_end(look):
    """Two lights with hard shadows over a plane. The two forms march the same field (the flat
    one near the surface) but take different steps (the grid's are at most the margin in empty
    space), so each march stops at its own point within the hit tolerance (|d| < 0.001 t): the
    normal there, and the shadow rays' origins pushed off along it, differ a little, which at
    edges and shadow borders changes a pixel. Tolerance: at most 0.6 % of the pixels differ by
    more than 2/255 (measured on llvmpipe: 0.36 % in the default look, 0.40 % in the thesis's).
    That the residue is the tolerance's and not the field's: at a strict tolerance no pixel
    differs, and at the default one the grid's picture is no farther from the strict picture
    than the flat one's (measured: 817 and 821 pixels of 14,400 in the default look)."""
    text = _shadowed_scene(look)
    flat, culled = (_picture(text, f"form: {form}") for form in ("flat", "grid"))
    assert flat.std() > 10  # a picture, not a blank
    assert np.mean(_differ(flat, culled)) <= 0.006
    strict_flat, strict_culled = (_picture(text, f"{STRICT}form: {form}") for form in ("flat", "grid"))
    assert not _differ(strict_flat, strict_culled).any()
    assert _differ(culled, strict_flat).sum() <= 1.05 * _differ(flat, strict_flat).sum()


def _rays(size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Eye and unit ray directions (top row first) of SHADOWED's camera: looking at the origin
    from (0, 0.4, -2.2), the image plane at 1 (height 1)."""
    width, height = size
    eye = np.array([0.0, 0.4, -2.2])
    forward = -eye / np.linalg.norm(eye)
    right = np.cross([0.0, 1.0, 0.0], forward)
    right /= np.linalg.norm(right)
    up = np.cross(forward, right)
    x, y = np.meshgrid(np.arange(width) + 0.5, (np.arange(height) + 0.5)[::-1])
    directions = (((x - width / 2) / height)[..., None] * right + ((y - height / 2) / height)[..., None] * up
                  + forward).reshape(-1, 3)
    return eye, directions / np.linalg.norm(directions, axis=1, keepdims=True)


def _float64_march(scene, eye: np.ndarray, directions: np.ndarray, far: float = 20.0) -> np.ndarray:
    """t of the float64 reference field's surface along each ray (-1: none before ``far``),
    sphere traced to |d| < 1e-7."""
    t = np.zeros(len(directions))
    found = np.full(len(directions), -1.0)
    active = np.ones(len(directions), dtype=bool)
    for _ in range(2000):
        at = np.nonzero(active)[0]
        if not len(at):
            break
        d = reference.distance(scene, eye + directions[at] * t[at, None])
        hit = np.abs(d) < 1e-7
        found[at[hit]] = t[at[hit]] + d[hit]
        t[at] += d
        active[at[hit | (t[at] > far)]] = False
    return found


def test_both_marches_end_within_the_hit_tolerance_of_the_float64_surface():
    """Where each form's march stops (the depth view's t) against a strict march of the float64
    reference field: the two forms hit the same pixels, their t differ by less than the hit
    tolerance along the ray (0.001 max(t, 1) / cos, cos between the ray and the true normal)
    wherever all three hit, and the grid's t is within that tolerance of the true surface as
    often as the flat's (measured: 98.8 % of the pixels each; the rest are rays that pass a
    silhouette within the tolerance, which both forms take for a hit)."""
    text = _shadowed_scene()
    scene = sdflang.compile(text, target="sdf").scene
    depth = {form: _picture(text, f"form: {form}", view="depth").reshape(-1, 4) for form in ("flat", "grid")}
    hits = {form: np.where(values[:, 1] > 0.5, values[:, 0], -1.0) for form, values in depth.items()}
    np.testing.assert_array_equal(hits["flat"] >= 0, hits["grid"] >= 0)
    eye, directions = _rays(PICTURE)
    truth = _float64_march(scene, eye, directions)
    every = (hits["flat"] >= 0) & (truth >= 0)
    assert every.mean() > 0.5
    surface = eye + directions[every] * truth[every, None]
    gradient = np.stack([reference.distance(scene, surface + 1e-6 * axis) - reference.distance(scene, surface - 1e-6 * axis)
                         for axis in np.eye(3)], axis=-1)
    cos = np.abs(np.sum(gradient * directions[every], axis=1)) / np.linalg.norm(gradient, axis=1)
    tolerance = 0.001 * np.maximum(truth[every], 1.0) / np.maximum(cos, 1e-6)
    assert np.all(np.abs(hits["grid"][every] - hits["flat"][every]) <= tolerance)
    within = {form: np.mean(np.abs(t[every] - truth[every]) <= tolerance) for form, t in hits.items()}
    assert within["flat"] > 0.95
    assert within["grid"] >= within["flat"] - 0.002
