"""polygon(points...): the exact signed distance to a polygon from its vertices, against independent truth.

The truth shares nothing with sdflang.polygon: |d| is the distance to the boundary densely
sampled (every edge at a step of 2e-5, queried through scipy's k-d tree), and the sign is
matplotlib's point-in-polygon test (``Path.contains_points``), at 10^5 points for each polygon,
convex and not, either orientation, with horizontal edges and vertices level with each other
(the cases a crossing rule gets wrong first). The Lipschitz bound L = 1 holds on 10^6 pairs,
the analysis's box holds the solid, its symmetry claims hold, and the GLSL equals the float64
reference on real GL.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.path import Path as PlanePath
from scipy.spatial import cKDTree

import sdflang
from sdflang import gl, reference

STEP = 2e-5
COUNT = 100_000

POLYGONS = {
    # a convex pentagon, counter-clockwise
    "convex": [(0.35, 0.0), (0.11, 0.33), (-0.28, 0.2), (-0.28, -0.2), (0.11, -0.33)],
    # an arrow, clockwise: a reflex vertex, horizontal edges, vertices level with each other
    "arrow clockwise": [(-0.4, 0.1), (0.1, 0.1), (0.1, 0.3), (0.45, 0.0), (0.1, -0.3), (0.1, -0.1), (-0.4, -0.1)][::-1],
    # a comb: three teeth, many edges level with each other, deep notches
    "comb": [(-0.4, -0.3), (0.4, -0.3), (0.4, 0.3), (0.25, 0.3), (0.25, -0.1), (0.1, -0.1), (0.1, 0.3),
             (-0.05, 0.3), (-0.05, -0.1), (-0.2, -0.1), (-0.2, 0.3), (-0.4, 0.3)],
    # a star of 7 points, not convex anywhere near its tips
    "star": [((0.45 if k % 2 == 0 else 0.18) * math.cos(k * math.pi / 7 + 0.3),
              (0.45 if k % 2 == 0 else 0.18) * math.sin(k * math.pi / 7 + 0.3)) for k in range(14)],
    # a bow tie: the chain crosses itself (even-odd fill: both lobes inside)
    "bow tie": [(-0.4, -0.3), (0.4, 0.3), (0.4, -0.3), (-0.4, 0.3)],
}


def scene_text(vertices) -> str:
    return "polygon(" + ", ".join(f"({x!r}, {y!r})" for x, y in vertices) + ")"


def boundary_samples(vertices) -> np.ndarray:
    corners = np.asarray(vertices, dtype=np.float64)
    pieces = []
    for a, b in zip(corners, np.roll(corners, -1, axis=0)):
        count = max(2, int(math.ceil(np.linalg.norm(b - a) / STEP)) + 1)
        pieces.append(a + np.linspace(0.0, 1.0, count)[:, None] * (b - a))
    return np.concatenate(pieces)


def queries(samples: np.ndarray, seed: int) -> np.ndarray:
    """Half uniform over the polygon's surroundings, half near its boundary."""
    rng = np.random.default_rng(seed)
    uniform = rng.uniform(-0.6, 0.6, (COUNT // 2, 2))
    near = samples[rng.integers(0, len(samples), COUNT - COUNT // 2)] + rng.normal(0.0, 0.02, (COUNT - COUNT // 2, 2))
    return np.concatenate([uniform, near])


@pytest.mark.parametrize("name", sorted(POLYGONS))
def test_polygon_is_the_exact_signed_distance(name):
    vertices = POLYGONS[name]
    scene = sdflang.compile(scene_text(vertices), target="sdf").scene
    samples = boundary_samples(vertices)
    points = queries(samples, seed=len(name))
    values = reference.distance(scene, points)
    nearest = cKDTree(samples).query(points)[0]  # within STEP / 2 above the true distance
    assert np.max(np.abs(values) - nearest) <= 1e-12, "|d| exceeds the distance to the boundary"
    assert np.max(nearest - np.abs(values)) <= STEP / 2 + 1e-12, "|d| falls short of the distance to the boundary"
    inside = PlanePath(np.asarray(vertices)).contains_points(points)
    clear = nearest > 1e-6  # on the boundary either sign is right (and matplotlib's answer is arbitrary)
    assert np.array_equal(values[clear] < 0, inside[clear]), "the sign disagrees with the point-in-polygon test"
    assert 0.05 < inside.mean() < 0.95


@pytest.mark.parametrize("name", sorted(POLYGONS))
def test_polygon_on_gl_equals_the_reference(name):
    result = sdflang.compile(scene_text(POLYGONS[name]), target="sdf")
    points = np.random.default_rng(7).uniform(-0.6, 0.6, (COUNT, 2)).astype(np.float32).astype(np.float64)
    expected = reference.distance(result.scene, points)
    on_gl = gl.evaluate_points(result.glsl, "sceneSDF(q.xy)", points).astype(np.float64)
    assert np.max(np.abs(on_gl - expected)) < 1e-5


def test_polygon_is_one_lipschitz_on_a_million_pairs():
    """|f(p) - f(q)| <= |p - q| on 10^6 pairs (near and far), and nearly equal on some (L = 1 is tight)."""
    rng = np.random.default_rng(11)
    for vertices in (POLYGONS["comb"], POLYGONS["star"]):
        scene = sdflang.compile(scene_text(vertices), target="sdf").scene
        p = rng.uniform(-0.6, 0.6, (500_000, 2))
        q = np.where(rng.random((500_000, 1)) < 0.5, p + rng.normal(0.0, 0.01, p.shape), rng.uniform(-0.6, 0.6, p.shape))
        ratio = np.abs(reference.distance(scene, p) - reference.distance(scene, q)) / np.linalg.norm(p - q, axis=-1)
        assert ratio.max() <= 1.0 + 1e-9
        assert ratio.max() > 0.99


def test_analysis_declares_exact_one_lipschitz_and_a_box_that_holds_the_solid():
    vertices = POLYGONS["arrow clockwise"]
    result = sdflang.compile(scene_text(vertices), target="sdf")
    root = result.analysis.root
    assert (root.inside, root.outside) == ("exact", "exact") and root.lipschitz == 1.0
    corners = np.asarray(vertices)
    assert np.allclose(root.bbox.lo, corners.min(axis=0)) and np.allclose(root.bbox.hi, corners.max(axis=0))


@pytest.mark.parametrize("vertices, axes", [
    ([(0.3, 0.0), (0.0, 0.2), (-0.3, 0.0), (0.0, -0.2)], {0, 1}),  # a rhombus, from any vertex
    ([(0.0, -0.2), (0.3, 0.0), (0.0, 0.2), (-0.3, 0.0)], {0, 1}),
    ([(-0.3, -0.2), (0.3, -0.2), (0.0, 0.3)], {0}),  # symmetric in x only
    ([(-0.3, -0.2), (0.3, -0.2), (0.1, 0.3)], set()),
    (POLYGONS["arrow clockwise"], {1}),
    ([(-0.3, -0.2), (0.3, -0.2), (0.3, 0.2), (-0.3, 0.2), (0.0, 0.0)], {1}),  # a notch to the centre, from the left
    # the vertices are symmetric in y as a set, the chain is not (a notch in the top edge only)
    ([(-0.3, -0.2), (0.3, -0.2), (0.3, 0.2), (0.1, 0.0), (-0.1, 0.0), (-0.3, 0.2)], {0}),
])
def test_symmetry_claims_hold_numerically(vertices, axes):
    """The analysis's symmetric axes are those in which f(mirrored p) = f(p) (checked on 10^4 points)."""
    result = sdflang.compile(scene_text(vertices), target="sdf")
    assert set(result.analysis.root.symmetric) == axes
    points = np.random.default_rng(5).uniform(-0.5, 0.5, (10_000, 2))
    values = reference.distance(result.scene, points)
    for axis in range(2):
        mirrored = points.copy()
        mirrored[:, axis] *= -1
        same = np.allclose(reference.distance(result.scene, mirrored), values, atol=1e-12)
        assert same == (axis in axes), axis


def test_moving_vertices_follow_time_on_gl():
    text = "polygon((-0.3, -0.2), (0.3, -0.2 + 0.1 * time), (0.1 * sin(time), 0.3))"
    result = sdflang.compile(text, target="sdf")
    points = np.random.default_rng(3).uniform(-0.5, 0.5, (20_000, 2)).astype(np.float32).astype(np.float64)
    for time in (0.0, 1.3):
        expected = reference.distance(result.scene, points, time=time)
        truth = reference.distance(sdflang.compile(scene_text([(-0.3, -0.2), (0.3, -0.2 + 0.1 * time), (0.1 * math.sin(time), 0.3)]),
                                                   target="sdf").scene, points)
        assert np.allclose(expected, truth, atol=1e-12)
        on_gl = gl.evaluate_points(result.glsl, "sceneSDF(q.xy)", points, time=time).astype(np.float64)
        assert np.max(np.abs(on_gl - expected)) < 1e-5


def test_polygons_of_one_vertex_count_share_a_helper():
    text = "union(polygon((0, 0), (0.2, 0), (0, 0.2)), polygon((0, 0), (-0.2, 0), (0, -0.2)), rect(0.1))"
    glsl = sdflang.compile(text, target="sdf").glsl
    assert glsl.count("float sdPolygon3(") == 1 and glsl.count("sdPolygon3(p,") == 2
    four = sdflang.compile("union(polygon((0, 0), (0.2, 0), (0, 0.2)), polygon((0, 0), (0.2, 0), (0.2, 0.2), (0, 0.2)))",
                           target="sdf").glsl
    assert "float sdPolygon3(" in four and "float sdPolygon4(" in four


def test_mistakes_are_located_at_the_point():
    text = "polygon((0, 0), (0.3, 0), (0.3, 0.3, 0))"
    with pytest.raises(sdflang.CompileError) as caught:
        sdflang.compile(text, target="sdf")
    (diagnostic,) = caught.value.diagnostics
    assert (diagnostic.span.line, diagnostic.span.column) == (1, text.index("(0.3, 0.3, 0)") + 1)
    assert "vec2 points" in diagnostic.message and "vec3" in diagnostic.message
