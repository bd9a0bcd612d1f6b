"""The Quilez-style catalogue entries of issue 17 against independent truth.

Each shape's truth comes from its geometry, never from its distance formula: the boundary is
sampled from a parametrization (polygon edges from the vertices, circle arcs, the ellipse's
(a cos t, b sin t), a Bezier curve's B(t), revolved or extruded profiles, polyhedron faces) and the
inside test is the shape's definition (point in polygon, inequalities). The distance to the
sampled boundary (a k-d tree) is B with D <= B <= D + delta (tests/test_ground_truth.py explains
the tolerance), at 10^5 query points per 2D case and 3 x 10^4 per 3D case, half uniform in the
cube, half near the surface:

* an exact side must have |f| <= B and |f - sign B| <= delta, and the right sign;
* a bound must have |f| <= B and the right sign;
* the analysis's L holds on 10^6 point pairs (|f(p) - f(q)| <= L |p - q|), and the largest
  sampled ratio is at least L / 3 (L not more than 3x loose);
* the analysis's class is the one these tests check (so a changed claim changes a test).
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np
import pytest
from matplotlib.path import Path as PolygonPath
from scipy.spatial import cKDTree

import sdflang
from sdflang import reference
from test_ground_truth import (ROUNDING, STEP2, STEP3, Profile, Sampled, Truth, arc, circle_profile, combined, polyline,
                               rounded_box, rounded_rect, surface_of_revolution)

QUERIES = 100_000
# In 3D a query far from a densely sampled surface makes the k-d tree visit much of it: 3 x 10^4
# queries keep a case within seconds on the test machines.
QUERIES_3D = 30_000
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


# --- 3D truth builders ------------------------------------------------------------------------------


def triangle_samples(a, b, c, step: float = STEP3) -> Sampled:
    """Points of the triangle a, b, c on a grid of its edge parameters, neighbours <= step apart
    along each edge direction: every point of the triangle is within step of one."""
    a, b, c = (np.asarray(v, dtype=np.float64) for v in (a, b, c))
    count = int(math.ceil(max(np.linalg.norm(b - a), np.linalg.norm(c - a)) / step)) + 1
    s, t = np.meshgrid(np.linspace(0, 1, count + 1), np.linspace(0, 1, count + 1), indexing="ij")
    keep = s + t <= 1.0 + 1e-12
    points = a + s[keep][:, None] * (b - a) + t[keep][:, None] * (c - a)
    edges = polyline([a, b, c], step / 4, closed=True).points  # the diagonal cut of the grid
    return Sampled(np.concatenate([points, edges]), step)


def polyhedron(faces, inside, step: float = STEP3) -> Truth:
    """A shape bounded by triangles (each a triple of vertices), with its inside test."""
    surface = triangle_samples(*faces[0], step)
    for face in faces[1:]:
        surface = surface + triangle_samples(*face, step)
    return Truth(surface, inside)


def octahedron_truth(r: float) -> Truth:
    faces = [((sx * r, 0, 0), (0, sy * r, 0), (0, 0, sz * r)) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    return polyhedron(faces, lambda q: np.sum(np.abs(q), axis=1) <= r)


def ellipsoid_truth(radii, step: float = STEP3) -> Truth:
    r = np.asarray(radii, dtype=np.float64)
    big = float(np.max(r))
    theta = np.linspace(0.0, math.pi, int(math.ceil(math.pi * big / step)) + 1)
    phi = np.linspace(0.0, 2 * math.pi, int(math.ceil(2 * math.pi * big / step)) + 1)
    tt, pp = np.meshgrid(theta, phi, indexing="ij")
    points = np.stack([r[0] * np.sin(tt) * np.cos(pp), r[1] * np.cos(tt), r[2] * np.sin(tt) * np.sin(pp)], axis=-1)
    return Truth(Sampled(points.reshape(-1, 3), step), lambda q: np.sum((q / r) ** 2, axis=1) <= 1.0)


def revolved_curve(profile: Sampled, inside2d, step: float = STEP3) -> Truth:
    """The 3D shape whose (distance from Y, y) section is a 2D region: its boundary curve's
    part off the axis (profile samples with rho >= 0) revolved about Y."""
    surface = surface_of_revolution(profile.points, profile.delta, step)
    return Truth(surface, lambda q: inside2d(np.stack([np.hypot(q[:, 0], q[:, 2]), q[:, 1]], axis=-1)))


def cone_profile(r1: float, r2: float, y0: float, y1: float) -> tuple[Sampled, Callable]:
    """The section of a capped cone: bottom radius, slanted side, top radius (rho >= 0)."""
    corners = [(0, y0), (r1, y0), (r2, y1)] + ([(0, y1)] if r2 > 0 else [])
    curve = polyline(corners, STEP3 / 2)
    path = PolygonPath(np.array([(-r1, y0), (r1, y0), (r2, y1), (-r2, y1)]))
    return curve, lambda q: path.contains_points(q)


def round_cone_truth(r1: float, r2: float, h: float) -> Truth:
    s = (r1 - r2) / h
    c = math.sqrt(1 - s * s)
    beta = math.atan2(s, c)  # the tangent points' direction from each centre
    lower = arc((0, 0), r1, -math.pi / 2, beta, STEP3 / 2).points
    upper = arc((0, h), r2, beta, math.pi / 2, STEP3 / 2).points
    t1, t2 = np.array([r1 * c, r1 * s]), np.array([r2 * c, h + r2 * s])
    tangent = polyline([t1, t2], STEP3 / 2).points
    curve = Sampled(np.concatenate([lower, tangent, upper]), STEP3 / 4)
    hull = PolygonPath(np.array([t1, t2, t2 * (-1, 1), t1 * (-1, 1)]))

    def inside(q):
        return (np.hypot(q[:, 0], q[:, 1]) <= r1) | (np.hypot(q[:, 0], q[:, 1] - h) <= r2) | hull.contains_points(q)

    return revolved_curve(curve, inside)


TRUTH_CASES_3D = [
    ("ellipsoid", "ellipsoid((0.4, 0.2, 0.3))", lambda: ellipsoid_truth((0.4, 0.2, 0.3)), ("bound", "bound")),
    ("ellipsoid flat", "ellipsoid((0.5, 0.05, 0.3))", lambda: ellipsoid_truth((0.5, 0.05, 0.3)), ("bound", "bound")),
    ("octahedron", "octahedron(0.4)", lambda: octahedron_truth(0.4), ("exact", "exact")),
    ("rounded_box", "rounded_box((0.3, 0.2, 0.25), 0.05)", lambda: rounded_box((0.25, 0.15, 0.2), 0.05), ("exact", "exact")),
    ("capped_cone", "capped_cone(0.3, 0.1, 0.25)", lambda: revolved_curve(*cone_profile(0.3, 0.1, -0.25, 0.25)), ("exact", "exact")),
    ("capped_cone wider top", "capped_cone(0.1, 0.4, 0.2)", lambda: revolved_curve(*cone_profile(0.1, 0.4, -0.2, 0.2)), ("exact", "exact")),
    ("cone", "cone(0.3, 0.5)", lambda: revolved_curve(*cone_profile(0.3, 0.0, 0.0, 0.5)), ("exact", "exact")),
    ("round_cone", "round_cone(0.2, 0.08, 0.4)", lambda: round_cone_truth(0.2, 0.08, 0.4), ("exact", "exact")),
    ("round rect", "round(rect((0.2, 0.1)), 0.05)", lambda: rounded_rect((0.2, 0.1), 0.05), ("bound", "exact")),
    ("round box", "round(box((0.2, 0.1, 0.15)), 0.05)", lambda: rounded_box((0.2, 0.1, 0.15), 0.05), ("bound", "exact")),
]
TRUTH_CASES += TRUTH_CASES_3D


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
    queries = query_points(truth, scene.dim, QUERIES if scene.dim == 2 else QUERIES_3D)
    values = reference.distance(scene, queries)
    # Once, and without repeated samples (a pole's or an axis point's copies): a k-d tree with
    # many equal points degrades to a linear search.
    brute = cKDTree(np.unique(truth.surface.points, axis=0)).query(queries)[0]
    inside = np.zeros(len(queries), dtype=bool) if truth.inside is None else truth.inside(queries)
    signed = brute if truth.inside is None else np.where(inside, -brute, brute)
    wrong_sign = (values < -ROUNDING) & ~inside if truth.inside is None else \
        ((values < -ROUNDING) & ~inside) | ((values > ROUNDING) & inside)
    over = np.abs(values) - brute
    assert not wrong_sign.any(), f"{text}: wrong sign at {queries[wrong_sign][:3].tolist()}"
    assert np.max(over) <= ROUNDING, f"{text}: |f| exceeds the distance to the surface by {np.max(over):.3g}"
    sides = {"outside": ~inside} if truth.inside is None else {"inside": inside, "outside": ~inside}
    for side, where in sides.items():
        assert where.sum() > 1000, (text, side)
        if claim[0 if side == "inside" else 1] == "exact":
            error = float(np.max(np.abs(values[where] - signed[where])))
            assert error <= truth.surface.delta + ROUNDING, f"{text} {side}: error {error:.3g} > delta {truth.surface.delta:.3g}"


def _new_entry_examples() -> list[str]:
    """The examples of the entries these cases cover (one L check per entry)."""
    from sdflang.catalogue import ENTRIES

    covered = {id(sdflang.compile(t, target="sdf").scene.root.entry) for _, t, _, _ in TRUTH_CASES}
    return [e.example for e in ENTRIES if id(e) in covered]


@pytest.mark.parametrize("text", _new_entry_examples())
def test_lipschitz_holds_on_a_million_pairs_and_is_tight(text):
    result = sdflang.compile(text, target="sdf")
    scene = result.scene
    lipschitz = result.analysis.lipschitz
    # Both points of a pair in the analysed box (where a bend's L is claimed), within the cube.
    box = result.analysis.bbox
    lo = np.maximum(np.array(box.lo), -HALF_WIDTH)
    hi = np.minimum(np.array(box.hi), HALF_WIDTH)
    rng = np.random.default_rng(1)
    p = rng.uniform(lo, hi, (PAIRS, scene.dim))
    direction = rng.normal(size=p.shape)
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    q = np.clip(p + direction * np.exp(rng.uniform(math.log(1e-4), math.log(0.3), (PAIRS, 1))), lo, hi)
    keep = np.linalg.norm(p - q, axis=1) > 1e-6
    p, q = p[keep], q[keep]
    ratio = np.abs(reference.distance(scene, p) - reference.distance(scene, q)) / np.linalg.norm(p - q, axis=1)
    assert np.isfinite(lipschitz), text
    assert np.max(ratio) <= lipschitz * (1 + 1e-6) + ROUNDING, f"{text}: {np.max(ratio)} > L = {lipschitz}"
    assert np.max(ratio) >= lipschitz / 3, f"{text}: L = {lipschitz} is more than 3x loose ({np.max(ratio)})"
