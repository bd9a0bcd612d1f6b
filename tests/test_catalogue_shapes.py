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
from typing import Callable

import numpy as np
import pytest
from matplotlib.path import Path as PolygonPath
from scipy.spatial import cKDTree

import sdflang
from sdflang import formulas, reference
from test_ground_truth import (ROUNDING, STEP2, STEP3, Profile, Sampled, Truth, affine, arc, box_truth, capsule_truth,
                               circle_profile, combined, extruded, polyline, rect_profile, rotation, rounded_box,
                               rounded_rect,
                               sphere_truth, tube)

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


def pyramid_truth(b: float, h: float) -> Truth:
    corners = [(b, 0, b), (-b, 0, b), (-b, 0, -b), (b, 0, -b)]
    apex = (0, h, 0)
    faces = [(corners[0], corners[1], corners[2]), (corners[0], corners[2], corners[3])]
    faces += [(corners[i], corners[(i + 1) % 4], apex) for i in range(4)]

    def inside(q):
        return (q[:, 1] >= 0) & (h * np.abs(q[:, 0]) + b * q[:, 1] <= h * b) & (h * np.abs(q[:, 2]) + b * q[:, 1] <= h * b)

    return polyhedron(faces, inside)


def rings(radii: np.ndarray, step: float) -> tuple[np.ndarray, np.ndarray]:
    """For circles of the given radii, (circle index, angle) of points at most step apart along
    each: every circle gets its own count (a pole's small circles are not oversampled, which
    would crowd the k-d tree)."""
    counts = np.maximum(np.ceil(2 * math.pi * np.abs(radii) / step).astype(int), 1)
    index = np.repeat(np.arange(len(radii)), counts)
    first = np.cumsum(counts) - counts
    return index, 2 * math.pi * (np.arange(len(index)) - first[index]) / counts[index]


def ellipsoid_truth(radii, step: float = STEP3) -> Truth:
    """Latitude rings (x, z) = sin(t) (r_x cos u, r_z sin u), y = r_y cos(t): t steps move a point
    at most step (|d/dt| <= max r), and each ring's u steps at most step too."""
    r = np.asarray(radii, dtype=np.float64)
    theta = np.linspace(0.0, math.pi, int(math.ceil(math.pi * float(np.max(r)) / step)) + 1)
    ring, u = rings(max(r[0], r[2]) * np.sin(theta), step)
    t = theta[ring]
    points = np.stack([r[0] * np.sin(t) * np.cos(u), r[1] * np.cos(t), r[2] * np.sin(t) * np.sin(u)], axis=-1)
    return Truth(Sampled(points, step), lambda q: np.sum((q / r) ** 2, axis=1) <= 1.0)


def revolved_curve(profile: Sampled, inside2d, step: float = STEP3) -> Truth:
    """The 3D shape whose (distance from Y, y) section is a 2D region: its boundary curve's
    part off the axis (profile samples with rho >= 0) revolved about Y."""
    ring, angle = rings(profile.points[:, 0], step)
    rho, height = profile.points[ring, 0], profile.points[ring, 1]
    surface = Sampled(np.stack([rho * np.cos(angle), height, rho * np.sin(angle)], axis=-1), profile.delta + step / 2)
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


def solid_angle_truth(r: float, angle: float) -> Truth:
    end = r * np.array([math.sin(angle), math.cos(angle)])
    curve = arc((0, 0), r, math.pi / 2 - angle, math.pi / 2, STEP3 / 2) + polyline([(0, 0), end], STEP3 / 2)
    return revolved_curve(Sampled(curve.points, STEP3 / 4),
                          lambda q: (np.hypot(q[:, 0], q[:, 1]) <= r) & (np.arctan2(q[:, 0], q[:, 1]) <= angle))


def torus_patch(centre, radius: float, tube: float, plane: tuple[int, int], start: float, stop: float,
                step: float = STEP3) -> Sampled:
    """The tube of radius ``tube`` around the arc of the circle of ``radius`` about ``centre`` in
    the given plane (axes i, j; angles from +i towards +j), the third axis the tube's height."""
    i, j = plane
    k = 3 - i - j
    u = np.linspace(start, stop, int(math.ceil((stop - start) * (radius + tube) / step)) + 1)
    v = np.linspace(0.0, 2 * math.pi, int(math.ceil(2 * math.pi * tube / step)) + 1)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    ring = radius + tube * np.cos(vv)
    points = np.zeros(uu.shape + (3,))
    points[..., i], points[..., j], points[..., k] = ring * np.cos(uu), ring * np.sin(uu), tube * np.sin(vv)
    return Sampled(points.reshape(-1, 3) + np.asarray(centre, dtype=np.float64), step)


def capped_torus_truth(R: float, r: float, a: float) -> Truth:
    """The ring's arc within a of +X (XZ plane: angles from +X towards +Z), tube r, ball ends."""
    def in_tube(q):
        angle = np.abs(np.arctan2(q[:, 2], q[:, 0]))
        return (angle <= a) & ((np.hypot(q[:, 0], q[:, 2]) - R) ** 2 + q[:, 1] ** 2 <= r * r)

    section = Truth(torus_patch((0, 0, 0), R, r, (0, 2), -a, a), in_tube)
    ends = [sphere_truth((R * math.cos(a), 0, side * R * math.sin(a)), r) for side in (-1, 1)]
    return combined([section] + ends, "union")


def link_truth(le: float, R: float, r: float) -> Truth:
    parts = []
    for side in (-1, 1):
        def half(q, side=side):
            y = side * (q[:, 1] - side * le)
            return (y >= 0) & ((np.hypot(q[:, 0], q[:, 1] - side * le) - R) ** 2 + q[:, 2] ** 2 <= r * r)

        start = 0.0 if side > 0 else math.pi
        parts.append(Truth(torus_patch((0, side * le, 0), R, r, (0, 1), start, start + math.pi), half))

        def straight(q, side=side):
            return (np.abs(q[:, 1]) <= le) & ((q[:, 0] - side * R) ** 2 + q[:, 2] ** 2 <= r * r)

        parts.append(Truth(tube((side * R, -le, 0), (side * R, le, 0), r, STEP3), straight))
    return combined(parts, "union")


def box_frame_truth(b, e: float) -> Truth:
    b = np.asarray(b, dtype=np.float64)
    bars = []
    for axis in range(3):
        others = [k for k in range(3) if k != axis]
        for s1 in (-1, 1):
            for s2 in (-1, 1):
                centre, half = np.zeros(3), np.full(3, e)
                centre[others[0]], centre[others[1]] = s1 * (b[others[0]] - e), s2 * (b[others[1]] - e)
                half[axis] = b[axis]
                # strictly inside: a bar's face that is coplanar with a neighbour's stays a sample
                bars.append(Truth(box_truth(centre, half).surface,
                                  lambda q, c=centre, h=half: np.all(np.abs(q - c) < h, axis=-1)))
    return combined(bars, "union")


def rounded_rhombus_profile(a: float, b: float, r: float, step: float = STEP3 / 2) -> Profile:
    """The rhombus (+-a, 0), (0, +-b) grown by r: its edges moved out by r and arcs at its corners."""
    corners = np.array([(a, 0.0), (0.0, b), (-a, 0.0), (0.0, -b)])
    parts = []
    normals = []
    for k in range(4):
        p0, p1 = corners[k], corners[(k + 1) % 4]
        edge = p1 - p0
        n = np.array([edge[1], -edge[0]]) / np.linalg.norm(edge)
        if n @ p0 < 0:
            n = -n
        normals.append(n)
        parts.append(polyline([p0 + r * n, p1 + r * n], step).points)
    for k in range(4):
        start = math.atan2(*normals[k - 1][::-1])
        stop = math.atan2(*normals[k][::-1])
        if stop < start:
            stop += 2 * math.pi
        if r > 0:
            parts.append(arc(corners[k], r, start, stop, step).points)
    rhombus_path = PolygonPath(corners)

    def inside(q):
        near = np.min([formulas.segment_distance(q, corners[k], corners[(k + 1) % 4]) for k in range(4)], axis=0) <= r
        return rhombus_path.contains_points(q) | near

    return Profile(Sampled(np.concatenate(parts), step / 2), inside, (-a - r, -b - r), (a + r, b + r))


def rhombus3_truth(a: float, b: float, h: float, r: float) -> Truth:
    """Extruded along Z in (x, z, y) order, then the axes swapped to put the extrusion on Y."""
    swap = np.array([[1.0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])
    return affine(extruded(rounded_rhombus_profile(a, b, r), h), swap)


TRUTH_CASES_3D = [
    ("ellipsoid", "ellipsoid((0.4, 0.2, 0.3))", lambda: ellipsoid_truth((0.4, 0.2, 0.3)), ("bound", "bound")),
    ("ellipsoid flat", "ellipsoid((0.5, 0.05, 0.3))", lambda: ellipsoid_truth((0.5, 0.05, 0.3)), ("bound", "bound")),
    ("octahedron", "octahedron(0.4)", lambda: octahedron_truth(0.4), ("exact", "exact")),
    ("rounded_box", "rounded_box((0.3, 0.2, 0.25), 0.05)", lambda: rounded_box((0.25, 0.15, 0.2), 0.05), ("exact", "exact")),
    ("box_frame", "box_frame((0.3, 0.25, 0.2), 0.03)", lambda: box_frame_truth((0.3, 0.25, 0.2), 0.03), ("bound", "exact")),
    ("capped_cone", "capped_cone(0.3, 0.1, 0.25)", lambda: revolved_curve(*cone_profile(0.3, 0.1, -0.25, 0.25)), ("exact", "exact")),
    ("capped_cone wider top", "capped_cone(0.1, 0.4, 0.2)", lambda: revolved_curve(*cone_profile(0.1, 0.4, -0.2, 0.2)), ("exact", "exact")),
    ("cone", "cone(0.3, 0.5)", lambda: revolved_curve(*cone_profile(0.3, 0.0, 0.0, 0.5)), ("exact", "exact")),
    ("round_cone", "round_cone(0.2, 0.08, 0.4)", lambda: round_cone_truth(0.2, 0.08, 0.4), ("exact", "exact")),
    ("round_cone growing", "round_cone(0.05, 0.2, 0.3)", lambda: round_cone_truth(0.05, 0.2, 0.3), ("exact", "exact")),
    ("round_cone ball inside", "round_cone(0.3, 0.1, 0.15)", lambda: sphere_truth((0, 0, 0), 0.3), ("exact", "exact")),
    ("hex_prism", "hex_prism(0.3, 0.2)", lambda: extruded(polygon_profile(regular_vertices(0.3, 6), STEP3), 0.2), ("exact", "exact")),
    ("tri_prism", "tri_prism(0.3, 0.2)", lambda: extruded(polygon_profile(regular_vertices(0.3, 3), STEP3), 0.2), ("exact", "exact")),
    ("capped_torus", "capped_torus(0.3, 0.06, 2.2)", lambda: capped_torus_truth(0.3, 0.06, 2.2), ("exact", "exact")),
    ("capped_torus short", "capped_torus(0.3, 0.1, 0.8)", lambda: capped_torus_truth(0.3, 0.1, 0.8), ("exact", "exact")),
    ("link", "link(0.15, 0.15, 0.05)", lambda: link_truth(0.15, 0.15, 0.05), ("exact", "exact")),
    ("pyramid", "pyramid(0.3, 0.4)", lambda: pyramid_truth(0.3, 0.4), ("exact", "exact")),
    ("pyramid flat", "pyramid(0.4, 0.1)", lambda: pyramid_truth(0.4, 0.1), ("exact", "exact")),
    ("solid_angle", "solid_angle(0.4, 0.6)", lambda: solid_angle_truth(0.4, 0.6), ("exact", "exact")),
    ("solid_angle wide", "solid_angle(0.4, 2.2)", lambda: solid_angle_truth(0.4, 2.2), ("exact", "exact")),
    ("rhombus 3D", "rhombus((0.3, 0.2), 0.1, 0.03)", lambda: rhombus3_truth(0.3, 0.2, 0.1, 0.03), ("exact", "exact")),
    ("rhombus 3D sharp", "rhombus((0.2, 0.4), 0.2)", lambda: rhombus3_truth(0.2, 0.4, 0.2, 0.0), ("exact", "exact")),
    ("vertical_capsule", "vertical_capsule(0.2, 0.1)", lambda: capsule_truth((0, -0.2, 0), (0, 0.2, 0), 0.1), ("exact", "exact")),
]
TRUTH_CASES += TRUTH_CASES_3D


# --- operators: truths built from their operands' geometry -------------------------------------------


def union_of(truths: list[Truth]) -> Truth:
    return combined(truths, "union")


def grid_centres(period, count) -> np.ndarray:
    axes = [c * (np.arange(n) - (n - 1) / 2) for c, n in zip(period, count)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(period))


def polar_centres(radius: float, n: int, dim: int) -> list[np.ndarray]:
    out = []
    for k in range(n):
        a = 2 * math.pi * k / n
        out.append(np.array([radius * math.cos(a), radius * math.sin(a)]) if dim == 2
                   else np.array([radius * math.cos(a), 0.0, radius * math.sin(a)]))
    return out


def rotated_copies(truth: Truth, n: int) -> Truth:
    return union_of([affine(truth, rotation(2, 0, 1, 2 * math.pi * k / n)) for k in range(n)])


def cone_pulled_along_x(r: float, h: float, e: float) -> Truth:
    """cone(r, h) cut at x = 0, its halves moved to x = +-e and the gap filled by its section there
    (the triangle |z| <= r (1 - y / h), 0 <= y <= h) extruded from -e to e."""
    def in_cone(q):
        return (q[:, 1] >= 0) & (q[:, 1] <= h) & (np.hypot(q[:, 0], q[:, 2]) <= r * (1 - q[:, 1] / h))

    cone = revolved_curve(*cone_profile(r, 0.0, 0.0, h))
    samples = cone.surface.points
    halves = samples + np.where(samples[:, :1] >= 0, e, -e) * np.array([1.0, 0.0, 0.0])
    section = polyline([(0.0, -r), (0.0, r), (h, 0.0)], STEP3 / 2, closed=True)  # (y, z)
    along = np.linspace(-e, e, int(math.ceil(2 * e / STEP3)) + 1)
    gap = np.stack([np.repeat(along, len(section.points)), np.tile(section.points[:, 0], len(along)),
                    np.tile(section.points[:, 1], len(along))], axis=-1)

    def inside(q):
        return in_cone(np.stack([q[:, 0] - np.clip(q[:, 0], -e, e), q[:, 1], q[:, 2]], axis=-1))

    return Truth(Sampled(np.concatenate([halves, gap]), max(cone.surface.delta, section.delta + STEP3 / 2)), inside)


def sector_piece(profile: Profile, n: int, reach: float) -> Truth:
    """The part of a 2D shape within pi / n of +X (its boundary there and the sector's two edges
    inside it). A point on an edge counts as in the sector despite rounding: the edges' samples
    lie inside the neighbouring copies, and the union drops them."""
    def in_sector(q):
        return np.abs(np.arctan2(q[:, 1], q[:, 0])) <= math.pi / n + 1e-9

    edges = [polyline([(0.0, 0.0), (reach * math.cos(a), reach * math.sin(a))], STEP2).points for a in (-math.pi / n, math.pi / n)]
    edges = np.concatenate(edges)
    boundary = profile.boundary.points
    points = np.concatenate([boundary[in_sector(boundary)], edges[profile.inside(edges)]])
    return Truth(Sampled(points, profile.boundary.delta), lambda q: in_sector(q) & profile.inside(q))


TRUTH_CASES_OPERATORS = [
    ("round rect", "round(rect((0.2, 0.1)), 0.05)", lambda: rounded_rect((0.2, 0.1), 0.05), ("bound", "exact")),
    ("round box", "round(box((0.2, 0.1, 0.15)), 0.05)", lambda: rounded_box((0.2, 0.1, 0.15), 0.05), ("bound", "exact")),
    ("scale vector 2D", "scale(circle(0.2), (2, 1))", lambda: ellipse_truth(0.4, 0.2), ("bound", "bound")),
    ("scale vector uniform", "scale(rect(0.1), (1.5, 1.5))", lambda: rect_profile((0, 0), (0.15, 0.15)).truth, ("exact", "exact")),
    ("scale vector 3D", "scale(sphere(0.2), (1, 2, 1.5))", lambda: ellipsoid_truth((0.2, 0.4, 0.3)), ("bound", "bound")),
    # A convex primitive symmetric in the pulled axes: exact outside; inside a bound (see below).
    ("elongate 2D", "elongate(circle(0.1), (0.2, 0))", lambda: rounded_rect((0.2, 0.0), 0.1), ("bound", "exact")),
    ("elongate 3D", "elongate(sphere(0.1), (0.2, 0, 0.1))", lambda: rounded_box((0.2, 0.0, 0.1), 0.1), ("bound", "exact")),
    ("elongate cone sideways", "elongate(cone(0.2, 0.3), (0.1, 0, 0))", lambda: cone_pulled_along_x(0.2, 0.3, 0.1), ("bound", "exact")),
    ("elongate two balls", "elongate(union(translate(sphere(0.1), (0, 0.3, 0)), translate(sphere(0.1), (0, -0.3, 0))), (0, 0.05, 0))",
     lambda: union_of([sphere_truth((0, 0.35, 0), 0.1), sphere_truth((0, -0.35, 0), 0.1)]), ("bound", "bound")),
    ("repeat finite 2D", "repeat(circle(0.05), 0.2, 3)",
     lambda: union_of([circle_profile(c, 0.05).truth for c in grid_centres((0.2, 0.2), (3, 3))]), ("exact", "exact")),
    ("repeat finite 2D even", "repeat(rect((0.04, 0.03)), (0.2, 0.15), (2, 4))",
     lambda: union_of([rect_profile(c, (0.04, 0.03)).truth for c in grid_centres((0.2, 0.15), (2, 4))]), ("exact", "exact")),
    ("repeat finite 3D", "repeat(sphere(0.05), 0.2, (3, 1, 2))",
     lambda: union_of([sphere_truth(c, 0.05) for c in grid_centres((0.2, 0.2, 0.2), (3, 1, 2))]), ("exact", "exact")),
    # One copy along X and Z: only Y is folded, so the bar need not fit a cell along X.
    ("repeat finite one copy along x", "repeat(box((0.2, 0.03, 0.03)), 0.1, (1, 3, 1))",
     lambda: union_of([box_truth(c, (0.2, 0.03, 0.03)) for c in grid_centres((0.1, 0.1, 0.1), (1, 3, 1))]), ("exact", "exact")),
    ("repeat_polar 2D", "repeat_polar(translate(circle(0.08), (0.3, 0)), 6)",
     lambda: union_of([circle_profile(c, 0.08).truth for c in polar_centres(0.3, 6, 2)]), ("exact", "exact")),
    ("repeat_polar 2D rect", "repeat_polar(translate(rect((0.05, 0.1)), (0.3, 0)), 5)",
     lambda: rotated_copies(rect_profile((0.3, 0), (0.05, 0.1)).truth, 5), ("exact", "exact")),
    # Symmetric about +X but wider than its sector: each copy is cut by the sector's edges.
    ("repeat_polar 2D cut by its sector", "repeat_polar(translate(rect((0.1, 0.1)), (0.12, 0)), 6)",
     lambda: rotated_copies(sector_piece(rect_profile((0.12, 0), (0.1, 0.1)), 6, 0.3), 6), ("bound", "bound")),
    ("repeat_polar 3D", "repeat_polar(translate(sphere(0.08), (0.3, 0, 0)), 5)",
     lambda: union_of([sphere_truth(c, 0.08) for c in polar_centres(0.3, 5, 3)]), ("exact", "exact")),
    ("fold_x 2D", "fold_x(translate(circle(0.2), (0.3, 0)))",
     lambda: union_of([circle_profile((0.3, 0), 0.2).truth, circle_profile((-0.3, 0), 0.2).truth]), ("exact", "exact")),
    ("fold_x 2D crossing", "fold_x(translate(rect((0.2, 0.15)), (0.1, 0)))",
     lambda: rect_profile((0, 0), (0.3, 0.15)).truth, ("bound", "bound")),
    ("fold_y 2D", "fold_y(translate(rect(0.1), (0.1, 0.25)))",
     lambda: union_of([rect_profile((0.1, 0.25), (0.1, 0.1)).truth, rect_profile((0.1, -0.25), (0.1, 0.1)).truth]), ("exact", "exact")),
    ("fold_x 3D", "fold_x(translate(sphere(0.2), (0.3, 0, 0)))",
     lambda: union_of([sphere_truth((0.3, 0, 0), 0.2), sphere_truth((-0.3, 0, 0), 0.2)]), ("exact", "exact")),
    ("fold_y 3D", "fold_y(translate(box(0.1), (0, 0.2, 0.1)))",
     lambda: union_of([box_truth((0, 0.2, 0.1), (0.1, 0.1, 0.1)), box_truth((0, -0.2, 0.1), (0.1, 0.1, 0.1))]), ("exact", "exact")),
    ("fold_z 3D", "fold_z(translate(sphere(0.2), (0, 0, 0.3)))",
     lambda: union_of([sphere_truth((0, 0, 0.3), 0.2), sphere_truth((0, 0, -0.3), 0.2)]), ("exact", "exact")),
]
TRUTH_CASES += TRUTH_CASES_OPERATORS


# The mirror symmetries of each 3D case's true shape, read from its geometry (not from the formula
# under test): "xz" for the planes x = 0 and z = 0, ", x>=z" adding the plane x = z (a shape of
# revolution about Y). The nearest point of a set symmetric under a reflection group to a point of
# the group's closed chamber lies in that chamber, so the truth is the distance from the query
# folded into the chamber to the samples there (within delta of it): the same distance, found among
# a fraction of the samples. Without this a query near a shape's axis is equally far from whole
# rings of samples and the k-d tree visits most of them.
CHAMBERS = {
    "ellipsoid": "xyz", "ellipsoid flat": "xyz", "octahedron": "xyz", "rounded_box": "xyz", "box_frame": "xyz",
    "capped_cone": "xz, x>=z", "capped_cone wider top": "xz, x>=z", "cone": "xz, x>=z",
    "round_cone": "xz, x>=z", "round_cone growing": "xz, x>=z", "round_cone ball inside": "xyz, x>=z",
    "hex_prism": "xyz", "tri_prism": "xz", "capped_torus": "yz", "capped_torus short": "yz", "link": "xyz",
    "pyramid": "xz, x>=z", "pyramid flat": "xz, x>=z", "solid_angle": "xz, x>=z", "solid_angle wide": "xz, x>=z",
    "rhombus 3D": "xyz", "rhombus 3D sharp": "xyz", "vertical_capsule": "xyz, x>=z",
    "round box": "xyz", "scale vector 3D": "xyz", "elongate 3D": "xyz", "elongate cone sideways": "xz", "elongate two balls": "xyz, x>=z", "repeat finite 3D": "xyz", "repeat finite one copy along x": "xyz",
    "repeat_polar 3D": "yz", "fold_x 3D": "xyz", "fold_y 3D": "xy", "fold_z 3D": "xyz",
}
_AXES = "xyz"


def distance_to_samples(surface: Sampled, queries: np.ndarray, chamber: str = "") -> np.ndarray:
    """The distance from each query to the nearest sample, found in the chamber of the true
    shape's mirror symmetries (CHAMBERS) when it has some."""
    points = np.unique(surface.points, axis=0)  # a k-d tree with many equal points degrades to a linear search
    queries = np.array(queries, dtype=np.float64, copy=True)
    mirrors, _, order = (part.strip() for part in chamber.partition(","))
    keep = np.ones(len(points), dtype=bool)
    for letter in mirrors:
        axis = _AXES.index(letter)
        queries[:, axis] = np.abs(queries[:, axis])
        keep &= points[:, axis] >= -surface.delta
    if order:
        i, j = (_AXES.index(letter) for letter in order.split(">="))
        first, second = np.maximum(queries[:, i], queries[:, j]), np.minimum(queries[:, i], queries[:, j])
        queries[:, i], queries[:, j] = first, second
        keep &= points[:, i] - points[:, j] >= -math.sqrt(2.0) * surface.delta
    # Leaves of 64 points: a query visits a few hundred samples around its nearest, in fewer nodes.
    return cKDTree(points[keep], leafsize=64).query(queries)[0]


def test_a_chamber_keeps_the_distance_to_a_symmetric_shape():
    """The fold above against the whole sample set, on a shape of revolution and a box; every
    chamber names a case."""
    assert set(CHAMBERS) <= {name for name, _, _, _ in TRUTH_CASES}
    rng = np.random.default_rng(5)
    queries = rng.uniform(-HALF_WIDTH, HALF_WIDTH, (2000, 3))
    for truth, chamber in ((revolved_curve(*cone_profile(0.3, 0.1, -0.25, 0.25)), "xz, x>=z"),
                           (rounded_box((0.25, 0.15, 0.2), 0.05), "xyz")):
        whole = distance_to_samples(truth.surface, queries)
        folded = distance_to_samples(truth.surface, queries, chamber)
        assert np.max(np.abs(whole - folded)) <= truth.surface.delta, chamber


def query_points(truth: Truth, dim: int, count: int = QUERIES, seed: int = 0) -> np.ndarray:
    """Half uniform in the cube, half near the surface (surface samples plus noise)."""
    rng = np.random.default_rng(seed)
    uniform = rng.uniform(-HALF_WIDTH, HALF_WIDTH, (count // 2, dim))
    samples = truth.surface.points
    near = samples[rng.integers(0, len(samples), count - count // 2)] + rng.normal(0.0, 0.02, (count - count // 2, dim))
    return np.clip(np.concatenate([uniform, near]), -HALF_WIDTH, HALF_WIDTH)


@pytest.mark.parametrize("name, text, build, claim", [pytest.param(n, t, b, c, id=n) for n, t, b, c in TRUTH_CASES])
def test_shape_against_its_geometry(name, text, build, claim):
    result = sdflang.compile(text, target="sdf")
    assert (result.analysis.root.inside, result.analysis.root.outside) == claim, text
    truth = build()
    scene = result.scene
    queries = query_points(truth, scene.dim)
    values = reference.distance(scene, queries)
    brute = distance_to_samples(truth.surface, queries, CHAMBERS.get(name, "") if scene.dim == 3 else "")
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


# Operators labelled overestimates: (name, scene, truth, the analysis's factor L or None for none).
OVERESTIMATE_CASES = [
    ("repeat finite off centre", "repeat(translate(circle(0.05), (0.03, 0)), 0.2, 3)",
     lambda: union_of([circle_profile(c + (0.03, 0), 0.05).truth for c in grid_centres((0.2, 0.2), (3, 3))]), 9.0),
    ("repeat finite 3D off centre", "repeat(translate(sphere(0.05), (0.03, 0, 0)), 0.2, (3, 2, 1))",
     lambda: union_of([sphere_truth(c + (0.03, 0, 0), 0.05) for c in grid_centres((0.2, 0.2, 0.2), (3, 2, 1))]), 9.0),
    ("repeat_polar off its middle line", "repeat_polar(translate(circle(0.08), (0.3, 0.05)), 6)",
     lambda: rotated_copies(circle_profile((0.3, 0.05), 0.08).truth, 6), None),
]


@pytest.mark.parametrize("name, text, build, factor", [pytest.param(*case, id=case[0]) for case in OVERESTIMATE_CASES])
def test_an_overestimate_is_one_and_stays_within_its_factor(name, text, build, factor):
    """A shape that is not mirror-symmetric in its cell (or sector): a neighbouring copy can be
    nearer than the folded one. The field does exceed the distance (the label is needed), and
    by no more than the analysis's factor L where it reports one (f / L never exceeds it)."""
    result = sdflang.compile(text, target="sdf")
    assert (result.analysis.root.inside, result.analysis.root.outside) == ("overestimate", "overestimate")
    truth = build()
    queries = query_points(truth, result.scene.dim)
    values = reference.distance(result.scene, queries)
    brute = distance_to_samples(truth.surface, queries)
    assert np.max(np.abs(values) - brute) > 10 * truth.surface.delta, text
    if factor is None:
        assert not np.isfinite(result.analysis.lipschitz), text
    else:
        assert result.analysis.lipschitz == pytest.approx(factor, rel=1e-6)
        assert np.max(np.abs(values) - factor * brute) <= ROUNDING, text


@pytest.mark.parametrize("text, build, side", [
    # The balls' nearest points to the cut plane's points are off it: 0.2 at the origin, against 0.25.
    ("elongate(union(translate(sphere(0.1), (0, 0.3, 0)), translate(sphere(0.1), (0, -0.3, 0))), (0, 0.05, 0))",
     lambda: union_of([sphere_truth((0, 0.35, 0), 0.1), sphere_truth((0, -0.35, 0), 0.1)]), "outside"),
    # Pulled along X, the rectangle's centre is 0.2 deep; f reads it at the origin, 0.1 deep.
    ("elongate(rect((0.1, 0.3)), (0.1, 0))", lambda: rect_profile((0, 0), (0.2, 0.3)).truth, "inside"),
])
def test_where_elongate_is_only_a_bound(text, build, side):
    """The sides elongate's rule calls a bound: the field falls short of the distance there."""
    result = sdflang.compile(text, target="sdf")
    assert getattr(result.analysis.root, side) == "bound"
    truth = build()
    queries = query_points(truth, result.scene.dim)
    values = reference.distance(result.scene, queries)
    inside = truth.inside(queries)
    where = inside if side == "inside" else ~inside
    short = distance_to_samples(truth.surface, queries[where]) - np.abs(values[where])
    assert np.max(short) > 10 * truth.surface.delta, text


def _new_entry_examples() -> list[str]:
    """The examples of the entries these cases cover (one L check per entry)."""
    from sdflang.catalogue import ENTRIES

    covered = {id(sdflang.compile(t, target="sdf").scene.root.entry) for _, t, _, _ in TRUTH_CASES}
    return [e.example for e in ENTRIES if id(e) in covered or e.name == "bend"]


# Scenes composing the new operators, whose L is checked too.
COMPOSED = [
    "repeat_polar(translate(rect((0.1, 0.1)), (0.12, 0)), 6)",
    "scale(repeat_polar(translate(circle(0.08), (0.3, 0)), 6), (1, 2))",
    "bend(union(box((0.3, 0.05, 0.1)), translate(sphere(0.1), (0.3, 0, 0))), 2)",
    "elongate(fold_x(translate(box(0.1), (0.2, 0, 0))), (0, 0.1, 0))",
    "repeat(box((0.2, 0.03, 0.03)), 0.1, (1, 3, 1))",
]


@pytest.mark.parametrize("text", _new_entry_examples() + COMPOSED)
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


def test_only_a_primitive_is_declared_convex():
    """Elongate reads convexity off its operand's entry; an operator cannot claim it."""
    from dataclasses import replace

    from sdflang import rules
    from sdflang.catalogue import variants

    operator = variants("elongate")[0]
    with pytest.raises(rules.CatalogueError, match="only a primitive is declared convex"):
        rules.check_entry(replace(operator, rules=replace(operator.rules, convex=True)))
