"""The Quilez-style catalogue entries of issue 17 against independent truth.

Each shape's truth comes from its geometry, never from its distance formula: the boundary is
sampled from a parametrization (polygon edges from the vertices, circle arcs, the ellipse's
(a cos t, b sin t), a Bezier curve's B(t), revolved or extruded profiles, polyhedron faces) and the
inside test is the shape's definition (point in polygon, inequalities). The distance to the
sampled boundary (a k-d tree) is B with D <= B <= D + delta (tests/test_ground_truth.py explains
the tolerance), at 10^5 query points per case, half uniform in the cube, half near the surface:

* an exact side must have |f| <= B and |f - sign B| <= delta, and the right sign;
* a bound must have |f| <= B and the right sign;
* the analysis's L holds on 10^6 point pairs (|f(p) - f(q)| <= L |p - q|), and the largest
  sampled ratio is at least L / 3 (L not more than 3x loose);
* the analysis's class is the one these tests check (so a changed claim changes a test).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.path import Path as PolygonPath

import sdflang
from sdflang import reference
from test_ground_truth import (ROUNDING, STEP2, Profile, Sampled, Truth, arc, circle_profile, combined, compare,
                               polyline, rounded_rect)

QUERIES = 100_000
PAIRS = 1_000_000
HALF_WIDTH = 0.6


# --- truth builders -------------------------------------------------------------------------------


def polygon_profile(vertices, step: float = STEP2) -> Profile:
    vertices = np.asarray(vertices, dtype=np.float64)
    path = PolygonPath(vertices)
    return Profile(polyline(vertices, step, closed=True), lambda q: path.contains_points(q),
                   tuple(vertices.min(axis=0)), tuple(vertices.max(axis=0)))


def regular_vertices(r: float, n: int, inner: float | None = None) -> np.ndarray:
    """The vertices of a regular n-gon (or, with inner, a star) with a vertex on +Y."""
    points = []
    for k in range(n):
        angle = 2 * math.pi * k / n
        points.append((r * math.sin(angle), r * math.cos(angle)))
        if inner is not None:
            angle += math.pi / n
            points.append((inner * math.sin(angle), inner * math.cos(angle)))
    return np.array(points)


def ellipse_truth(a: float, b: float, step: float = STEP2) -> Truth:
    # Parameter steps so that neighbouring samples are at most step apart (|e'| <= max(a, b)).
    t = np.linspace(0.0, 2 * math.pi, int(math.ceil(2 * math.pi * max(a, b) / step)) + 1)
    points = np.stack([a * np.cos(t), b * np.sin(t)], axis=-1)
    return Truth(Sampled(points, step / 2), lambda q: (q[:, 0] / a) ** 2 + (q[:, 1] / b) ** 2 <= 1.0)


def _angle_from_y(q: np.ndarray) -> np.ndarray:
    return np.abs(np.arctan2(q[:, 0], q[:, 1]))


def annular_sector(r_in: float, r_out: float, angle: float, step: float = STEP2) -> Truth:
    """The points at radius r_in..r_out within angle of +Y: two arcs and two radial edges."""
    start, stop = math.pi / 2 - angle, math.pi / 2 + angle  # arc() angles are from +X
    parts = arc((0, 0), r_out, start, stop, step)
    if r_in > 0:
        parts = parts + arc((0, 0), r_in, start, stop, step)
    for side in (-1, 1):
        direction = np.array([side * math.sin(angle), math.cos(angle)])
        parts = parts + polyline([r_in * direction, r_out * direction], step)
    return Truth(parts, lambda q: (np.hypot(q[:, 0], q[:, 1]) >= r_in) & (np.hypot(q[:, 0], q[:, 1]) <= r_out)
                 & (_angle_from_y(q) <= angle))


def thick_arc_truth(r: float, angle: float, t: float) -> Truth:
    """The points within t of the arc: an annular sector with a disc at each end (their union)."""
    ends = [circle_profile((side * r * math.sin(angle), r * math.cos(angle)), t).truth for side in (-1, 1)]
    return combined([annular_sector(max(r - t, 0.0), r + t, angle)] + ends, "union")


def vesica_truth(r: float, d: float) -> Truth:
    return combined([circle_profile((-d, 0), r).truth, circle_profile((d, 0), r).truth], "intersect")


def bezier_truth(a, b, c, step: float = STEP2) -> Truth:
    a, b, c = (np.asarray(v, dtype=np.float64) for v in (a, b, c))
    speed = 2 * max(np.linalg.norm(b - a), np.linalg.norm(c - b))  # |B'(t)| <= 2 max(|b - a|, |c - b|)
    t = np.linspace(0.0, 1.0, int(math.ceil(speed / step)) + 1)[:, None]
    points = (1 - t) ** 2 * a + 2 * t * (1 - t) * b + t ** 2 * c
    return Truth(Sampled(points, step / 2), None)


# --- the cases: (name, scene, truth builder, claimed (inside, outside)) -----------------------------

TRUTH_CASES = [
    ("ellipse", "ellipse((0.4, 0.2))", lambda: ellipse_truth(0.4, 0.2), ("exact", "exact")),
    ("ellipse tall", "ellipse((0.1, 0.45))", lambda: ellipse_truth(0.1, 0.45), ("exact", "exact")),
    ("ellipse circle", "ellipse(0.3)", lambda: ellipse_truth(0.3, 0.3), ("exact", "exact")),
    ("rounded_rect", "rounded_rect((0.4, 0.2), 0.08)", lambda: rounded_rect((0.32, 0.12), 0.08), ("exact", "exact")),
    ("rounded_rect r clamped", "rounded_rect((0.3, 0.1), 0.5)", lambda: rounded_rect((0.2, 0.0), 0.1), ("exact", "exact")),
    ("regular_polygon 5", "regular_polygon(0.3, 5)", lambda: polygon_profile(regular_vertices(0.3, 5)).truth, ("exact", "exact")),
    ("regular_polygon 6", "regular_polygon(0.4, 6)", lambda: polygon_profile(regular_vertices(0.4, 6)).truth, ("exact", "exact")),
    ("regular_polygon 3", "regular_polygon(0.4, 3)", lambda: polygon_profile(regular_vertices(0.4, 3)).truth, ("exact", "exact")),
    ("equilateral_triangle", "equilateral_triangle(0.3)", lambda: polygon_profile(regular_vertices(0.3, 3)).truth, ("exact", "exact")),
    ("isosceles_triangle", "isosceles_triangle(0.2, 0.5)",
     lambda: polygon_profile([(-0.2, 0), (0.2, 0), (0, 0.5)]).truth, ("exact", "exact")),
    ("isosceles_triangle flat", "isosceles_triangle(0.5, 0.1)",
     lambda: polygon_profile([(-0.5, 0), (0.5, 0), (0, 0.1)]).truth, ("exact", "exact")),
    ("trapezoid", "trapezoid(0.3, 0.15, 0.2)",
     lambda: polygon_profile([(-0.3, -0.2), (0.3, -0.2), (0.15, 0.2), (-0.15, 0.2)]).truth, ("exact", "exact")),
    ("trapezoid wider top", "trapezoid(0.1, 0.4, 0.3)",
     lambda: polygon_profile([(-0.1, -0.3), (0.1, -0.3), (0.4, 0.3), (-0.4, 0.3)]).truth, ("exact", "exact")),
    ("rhombus", "rhombus((0.4, 0.2))", lambda: polygon_profile([(0.4, 0), (0, 0.2), (-0.4, 0), (0, -0.2)]).truth, ("exact", "exact")),
    ("star 5", "star(0.4, 5, 0.18)", lambda: polygon_profile(regular_vertices(0.4, 5, 0.18)).truth, ("exact", "exact")),
    ("star 8", "star(0.5, 8, 0.3)", lambda: polygon_profile(regular_vertices(0.5, 8, 0.3)).truth, ("exact", "exact")),
    ("pie", "pie(0.4, 0.8)", lambda: annular_sector(0.0, 0.4, 0.8), ("exact", "exact")),
    ("pie wide", "pie(0.4, 2.5)", lambda: annular_sector(0.0, 0.4, 2.5), ("exact", "exact")),
    ("arc", "arc(0.3, 2.0, 0.04)", lambda: thick_arc_truth(0.3, 2.0, 0.04), ("exact", "exact")),
    ("arc short", "arc(0.4, 0.5, 0.1)", lambda: thick_arc_truth(0.4, 0.5, 0.1), ("exact", "exact")),
    # The ends 2 r sin(2.9) = 0.143 apart overlap for t = 0.1: inside only a bound.
    ("arc overlapping ends", "arc(0.3, 2.9, 0.1)", lambda: thick_arc_truth(0.3, 2.9, 0.1), ("bound", "exact")),
    ("vesica", "vesica(0.4, 0.25)", lambda: vesica_truth(0.4, 0.25), ("exact", "exact")),
    ("vesica round", "vesica(0.3, 0.05)", lambda: vesica_truth(0.3, 0.05), ("exact", "exact")),
    ("bezier", "bezier((-0.4, -0.2), (0, 0.5), (0.4, -0.2))", lambda: bezier_truth((-0.4, -0.2), (0, 0.5), (0.4, -0.2)), ("exact", "exact")),
    ("bezier skew", "bezier((-0.3, 0.3), (0.5, 0.4), (0.1, -0.4))", lambda: bezier_truth((-0.3, 0.3), (0.5, 0.4), (0.1, -0.4)), ("exact", "exact")),
    ("bezier nearly straight", "bezier((-0.4, 0), (0.01, 0.02), (0.4, 0))", lambda: bezier_truth((-0.4, 0), (0.01, 0.02), (0.4, 0)), ("exact", "exact")),
]


def query_points(truth: Truth, dim: int, count: int = QUERIES, seed: int = 0) -> np.ndarray:
    """Half uniform in the cube, half near the surface (surface samples plus noise)."""
    rng = np.random.default_rng(seed)
    uniform = rng.uniform(-HALF_WIDTH, HALF_WIDTH, (count // 2, dim))
    samples = truth.surface.points
    near = samples[rng.integers(0, len(samples), count - count // 2)] + rng.normal(0.0, 0.02, (count - count // 2, dim))
    return np.clip(np.concatenate([uniform, near]), -HALF_WIDTH, HALF_WIDTH)


@pytest.mark.parametrize("text, build, claim", [pytest.param(t, b, c, id=n) for n, t, b, c in TRUTH_CASES])
def test_shape_against_its_geometry(text, build, claim):
    result = sdflang.compile(text, target="sdf")
    assert (result.analysis.root.inside, result.analysis.root.outside) == claim, text
    truth = build()
    scene = result.scene
    queries = query_points(truth, scene.dim)
    values = reference.distance(scene, queries)
    whole = compare(values, truth, queries)
    assert whole.bound, f"{text}: {whole}"
    if truth.inside is None:
        sides = {"outside": np.ones(len(queries), dtype=bool)}
    else:
        inside = truth.inside(queries)
        sides = {"inside": inside, "outside": ~inside}
    for side, where in sides.items():
        assert where.sum() > 1000, (text, side)
        if claim[0 if side == "inside" else 1] == "exact":
            check = compare(values, truth, queries, where=where)
            assert check.exact, f"{text} {side}: {check}"


def _new_entry_examples() -> list[str]:
    """The examples of the entries these cases cover (one L check per entry)."""
    from sdflang.catalogue import ENTRIES

    covered = {sdflang.compile(t, target="sdf").scene.root.entry.name for _, t, _, _ in TRUTH_CASES}
    return [e.example for e in ENTRIES if e.name in covered]


@pytest.mark.parametrize("text", _new_entry_examples())
def test_lipschitz_holds_on_a_million_pairs_and_is_tight(text):
    result = sdflang.compile(text, target="sdf")
    scene = result.scene
    lipschitz = result.analysis.lipschitz
    rng = np.random.default_rng(1)
    p = rng.uniform(-HALF_WIDTH, HALF_WIDTH, (PAIRS, scene.dim))
    direction = rng.normal(size=p.shape)
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    q = p + direction * np.exp(rng.uniform(math.log(1e-4), math.log(0.3), (PAIRS, 1)))
    ratio = np.abs(reference.distance(scene, p) - reference.distance(scene, q)) / np.linalg.norm(p - q, axis=1)
    assert np.max(ratio) <= lipschitz * (1 + 1e-6) + ROUNDING, f"{text}: {np.max(ratio)} > L = {lipschitz}"
    assert np.max(ratio) >= lipschitz / 3, f"{text}: L = {lipschitz} is more than 3x loose ({np.max(ratio)})"
