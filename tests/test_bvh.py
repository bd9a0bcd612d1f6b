"""The bounding volume hierarchy of large unions (marcher(form: tree), sdflang.bvh) against the flat form.

Truth: the float64 reference evaluator (sdflang.reference) of the scene as written, and the flat
form's own GL values; every field value here comes from real GL (llvmpipe where no GPU).
"""

from __future__ import annotations

import numpy as np
import pytest

import sdflang
from sdflang import bvh, gl, reference
from sdflang.boxes import Box
from random_unions import random_union as _random_union, scene_functions

COUNT = 100_000
TOLERANCE = 1e-5


def _glsl(text: str, form: str, target: str = "sdf") -> str:
    return sdflang.compile(f"marcher(form: {form})\n{text}", target=target).glsl


def _points(seed: int, half: float = 0.9) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(-half, half, (COUNT, 3))


def _values(glsl: str, points: np.ndarray, function: str = "sceneSDF") -> np.ndarray:
    return gl.evaluate_points(glsl, f"{function}(q.xyz)", points)


def _compare(text: str, seed: int):
    flat_glsl, tree_glsl = _glsl(text, "flat"), _glsl(text, "tree")
    assert "dBounds3(" not in flat_glsl and "dBounds3(" in tree_glsl
    points = _points(seed)
    scene = sdflang.compile(text, target="sdf").scene
    return _values(flat_glsl, points), _values(tree_glsl, points), reference.distance(scene, points)


@pytest.mark.parametrize("seed", [1, 2])
def test_culled_union_equals_flat_outside_and_never_exceeds_the_distance(seed):
    """Exact operands: outside every solid the culled field is the flat one; inside it keeps the
    sign and is at most as deep (a bound, as the union's interior is); never above the truth."""
    flat, culled, truth = _compare(_random_union(120, seed, extra=",\n    plane((0, 1, 0), -0.7)"), seed)
    outside = flat > 0
    assert outside.mean() > 0.5 and (~outside).sum() > 100
    assert np.max(np.abs(culled[outside] - flat[outside])) <= TOLERANCE
    assert np.all(culled[truth > 0] <= truth[truth > 0] + TOLERANCE)
    inside = flat < -TOLERANCE
    assert np.all(culled[inside] < 0) and np.all(culled[inside] >= flat[inside] - TOLERANCE)
    assert np.all(culled[inside] >= truth[inside] - TOLERANCE)  # no deeper than the truth: a bound


def test_culled_smooth_union_equals_flat_outside():
    """A smooth union's groups are skipped only k above the distance so far, where the blend is
    the plain minimum: the same field outside (the operands in the order written)."""
    text = _random_union(40, 3, combinator="smooth_union", extra=",\n    k: 0.05")
    flat, culled, truth = _compare(text, 3)
    outside = flat > 0
    assert outside.mean() > 0.5
    assert np.max(np.abs(culled[outside] - flat[outside])) <= TOLERANCE
    assert np.max(np.abs(flat - truth)) <= 1e-4  # the flat form is the reference's field
    inside = flat < -TOLERANCE
    assert np.all(culled[inside] < 0) and np.all(culled[inside] >= flat[inside] - TOLERANCE)


def test_materials_go_through_the_same_hierarchy():
    text = _random_union(60, 4, tagged=True)
    tree_glsl = _glsl(text, "tree", target="shadertoy")
    assert tree_glsl.count("if (dBounds3(") == _glsl(text, "tree").count("if (dBounds3(")  # one body, sceneMap
    assert "vec2 sceneMap(" in tree_glsl and "float sceneMaterial(" in tree_glsl
    from sdflang.march_plan import plan_shadertoy

    result = sdflang.compile(f"marcher(form: tree)\n{text}", target="shadertoy")
    tree_functions = scene_functions(result)
    flat_functions = scene_functions(sdflang.compile(f"marcher(form: flat)\n{text}", target="shadertoy"))
    assert plan_shadertoy(result.analysis).hierarchies and "dBounds3" not in flat_functions
    points = _points(4)
    distance, ids = reference.distance_and_id(result.scene, points)
    flat_ids = _values(flat_functions, points, "sceneMaterial")
    tree_ids = _values(tree_functions, points, "sceneMaterial")
    outside = distance > 1e-3
    np.testing.assert_array_equal(tree_ids[outside], flat_ids[outside])
    assert np.mean(tree_ids[outside] == ids[outside]) > 0.999  # float32 ties aside


def test_the_picture_is_the_same():
    """Rendered with two lights and shadows: the tree's picture is the flat one's (tolerance: no
    more than 0.1 % of pixels differ by more than 2/255 in any channel)."""
    text = ("light point(position: (2, 3, -3), shadow: hard)\nlight directional(direction: (-1, 1, -1))\n"
            "camera(eye: (0, 0.4, -2.2), target: (0, 0, 0))\n" + _random_union(80, 5, tagged=True,
                                                                            extra=",\n    plane((0, 1, 0), -0.7)"))
    flat = gl.render_shadertoy(_glsl(text, "flat", "shadertoy"), (160, 90))
    tree = gl.render_shadertoy(_glsl(text, "tree", "shadertoy"), (160, 90))
    difference = np.abs(flat.astype(int) - tree.astype(int)).max(axis=-1)
    assert np.mean(difference > 2) <= 0.001
    assert flat.std() > 10  # a picture, not a blank


def test_small_unions_and_unboundable_smooth_unions_stay_flat():
    def hierarchy(text):
        return sdflang.compile(f"marcher(form: tree)\n{text}", target="sdf").plan.hierarchies

    assert not hierarchy(_random_union(bvh.MIN_OPERANDS - 1, 6))
    assert hierarchy(_random_union(bvh.MIN_OPERANDS, 6))
    assert not hierarchy(_random_union(20, 6, combinator="smooth_union", extra=",\n    plane((0, 1, 0), -0.7)"))
    assert not hierarchy(_random_union(20, 6, combinator="intersect"))
    assert not hierarchy("smooth_union(" + ", ".join(f"translate(sphere(0.1), ({i}, 0, 0))" for i in range(10))
                         + ", k: 0.1 + 0.05 * sin(time))")


def test_group_literals_hold_their_boxes_in_float32():
    """The centre and half-size written for a group, read as float32, cover the group's box."""
    rng = np.random.default_rng(7)
    for _ in range(200):
        lo = rng.uniform(-1e3, 1e3, 3) * rng.choice([1e-3, 1.0], 3)
        hi = lo + rng.uniform(0, 10, 3) * rng.choice([1e-4, 1.0], 3)
        centre, half = bvh.Group(Box(tuple(lo), tuple(hi))).centre_half()
        c32, h32 = np.float32(centre), np.float32(half)
        assert np.all(c32 - h32 <= lo) and np.all(c32 + h32 >= hi)


def test_unbounded_operands_come_first_and_every_operand_once():
    text = _random_union(50, 8, extra=",\n    plane((0, 1, 0), -0.7)")
    result = sdflang.compile(f"marcher(form: tree)\n{text}", target="sdf")
    (hierarchy,) = result.plan.hierarchies.values()
    assert hierarchy.first == (50,)

    def members(group):
        return list(group.members) + [i for part in group.parts for i in members(part)]

    assert sorted(members(hierarchy.root)) == list(range(50))
    assert result.glsl.count("float d1 = sdPlane(p, ") == 1 and result.glsl.index("sdPlane(p, ") < result.glsl.index("if (dBounds3(")


def _raw_cost(text: str, size=(64, 36)) -> np.ndarray:
    result = sdflang.compile(text, target="shadertoy", view="cost")
    renderer = gl.ShadertoyRenderer("#define SDF_RAW\n" + result.glsl, size, float_output=True)
    try:
        return renderer.render()
    finally:
        renderer.release()


def test_cost_view_counts_primitive_evaluations():
    """Flat: every evaluation computes every primitive, so the cost is primitives x (steps + the
    normal's 4 at a hit). The tree computes fewer, and never more than the flat form."""
    text = "camera(eye: (0, 0, -2), target: (0, 0, 0))\n" + _random_union(64, 9)
    flat = _raw_cost("marcher(form: flat)\n" + text)
    tree = _raw_cost("marcher(form: tree)\n" + text)
    hit, steps = flat[..., 1] > 0.5, flat[..., 2]
    assert hit.mean() > 0.1 and np.all(flat[..., 3] == 64)
    np.testing.assert_array_equal(flat[..., 0], 64 * (steps + 4 * hit))
    np.testing.assert_array_equal(tree[..., 2], steps)  # the same march
    assert np.all(tree[..., 0] <= flat[..., 0]) and tree[..., 0].mean() < flat[..., 0].mean() / 3
