"""The reference evaluator against independent geometric truth.

The truth never uses an SDF formula. Each case samples the true surface (or curve)
of its shape from a parametrization of the geometry — box faces, circle arcs, the
torus's (u, v) surface, a capsule's tube and hemispheres, a revolved or extruded
profile, a transformed copy of another surface — and knows from the geometry which
points are inside (barycentric coordinates for a triangle, coordinate bounds for a
box, ...). The distance to the sampled set is found by brute force (a k-d tree).

Tolerances follow from the sampling. Every sample lies on the true surface, and
every surface point lies within ``delta`` of a sample (``delta`` is computed from
the parameter steps: half the diagonal of a grid cell, half an arc step, ...). So
for a query point q with true distance D and brute-force distance B:
``D <= B <= D + delta``. An exact SDF f must therefore satisfy
``|f| <= B`` (up to rounding, 1e-9) and ``|f - sign * B| <= delta``; a bound must
satisfy ``|f| <= B`` and have the right sign. With ``delta`` 1e-4 for 2D curves
and 1e-3 to 2.4e-3 for 3D surfaces (4e-3 for a lattice of spheres), on shapes of
size 0.1-0.5, a wrong formula (the thesis's listed mistakes: a segment clamp that
always gives 1, a 3D "line" that is a segment, a capped cylinder with its terms or
parameters swapped, a rotation in the wrong direction) misses by far more: :func:`test_truth_catches_the_thesis_mistakes`
checks that it would.

Shapes with an inexact result (twist, deform) have no case here; smooth
combinators are checked as bounds of the distance to their own zero set.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np
import pytest
from scipy.spatial import cKDTree

import sdflang
from sdflang import reference

ROUNDING = 1e-9
STEP2 = 2e-4  # sampling step of 2D curves
STEP3 = 2e-3  # sampling step of 3D surfaces
HALF_WIDTH = 0.6  # queries lie in the cube [-HALF_WIDTH, HALF_WIDTH]^dim
QUERIES = 3000


# --- sampled geometry ----------------------------------------------------------------------


@dataclass(frozen=True)
class Sampled:
    """Points on a true surface or curve; every point of it lies within ``delta`` of one."""

    points: np.ndarray
    delta: float

    def __add__(self, other: "Sampled") -> "Sampled":
        return Sampled(np.concatenate([self.points, other.points]), max(self.delta, other.delta))

    def nearest(self, queries: np.ndarray) -> np.ndarray:
        return cKDTree(self.points).query(queries)[0]


@dataclass(frozen=True)
class Truth:
    """A shape known from its geometry: its sampled boundary and, for solids, an inside test."""

    surface: Sampled
    inside: Optional[Callable[[np.ndarray], np.ndarray]]  # None: a curve, the distance is unsigned


def _steps(a: float, b: float, step: float) -> np.ndarray:
    """Points from a to b (both included) at most ``step`` apart."""
    return np.linspace(a, b, max(int(math.ceil((b - a) / step)), 1) + 1)


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


def _frame(axis) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """An orthonormal frame (e1, e2, w) whose third vector is the given axis."""
    w = _unit(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(w[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = _unit(np.cross(w, helper))
    return e1, np.cross(w, e1), w


def polyline(vertices, step: float, closed: bool = False) -> Sampled:
    vertices = np.asarray(vertices, dtype=np.float64)
    pairs = list(zip(vertices[:-1], vertices[1:])) + ([(vertices[-1], vertices[0])] if closed else [])
    parts = []
    for a, b in pairs:
        t = _steps(0.0, 1.0, step / max(np.linalg.norm(b - a), 1e-30))
        parts.append(a + t[:, None] * (b - a))
    return Sampled(np.concatenate(parts), step / 2)


def arc(center, r: float, start: float, stop: float, step: float) -> Sampled:
    """A circle arc in 2D (arc length steps <= step; a chord is shorter than its arc)."""
    angles = _steps(start, stop, step / max(r, 1e-30))
    return Sampled(np.asarray(center) + r * np.stack([np.cos(angles), np.sin(angles)], axis=-1), step / 2)


def parallelogram(origin, u, v, step: float) -> Sampled:
    origin, u, v = (np.asarray(x, dtype=np.float64) for x in (origin, u, v))
    s = _steps(0.0, 1.0, step / max(np.linalg.norm(u), 1e-30))
    t = _steps(0.0, 1.0, step / max(np.linalg.norm(v), 1e-30))
    points = origin + s[:, None, None] * u + t[None, :, None] * v
    return Sampled(points.reshape(-1, 3), step * math.sqrt(2) / 2)


def box_faces(center, half, step: float) -> Sampled:
    center, half = np.asarray(center, dtype=np.float64), np.asarray(half, dtype=np.float64)
    result = None
    for axis in range(3):
        i, j = [k for k in range(3) if k != axis]
        for sign in (-1.0, 1.0):
            origin = center - half
            origin[axis] = center[axis] + sign * half[axis]
            u, v = np.zeros(3), np.zeros(3)
            u[i], v[j] = 2 * half[i], 2 * half[j]
            face = parallelogram(origin, u, v, step)
            result = face if result is None else result + face
    return result


def surface_of_revolution(profile_points: np.ndarray, profile_delta: float, step: float, center=(0, 0, 0), axis=(0, 1, 0)) -> Sampled:
    """The 2D points (distance from the axis, height) turned about an axis through center.

    Angle steps keep arcs <= step at the largest radius, so (triangle inequality) a surface
    point is within the profile's delta plus half an arc step of a sample.
    """
    e1, e2, w = _frame(axis)
    radius = float(np.max(np.abs(profile_points[:, 0])))
    count = max(int(math.ceil(2 * math.pi * radius / step)), 3)
    angles = np.linspace(0.0, 2 * math.pi, count, endpoint=False)
    rho, height = profile_points[:, 0][:, None], profile_points[:, 1][:, None]
    points = (
        np.asarray(center, dtype=np.float64)
        + (rho * np.cos(angles))[..., None] * e1
        + (rho * np.sin(angles))[..., None] * e2
        + (height * np.ones_like(angles))[..., None] * w
    )
    return Sampled(points.reshape(-1, 3), profile_delta + step / 2)


def sphere_surface(center, r: float, step: float, hemisphere_axis=None) -> Sampled:
    """A sphere (or, with an axis, the hemisphere on that axis's side), by latitude circles."""
    top = math.pi / 2 if hemisphere_axis is not None else math.pi
    theta = _steps(0.0, top, step / max(r, 1e-30))
    profile = np.stack([r * np.sin(theta), r * np.cos(theta)], axis=-1)
    return surface_of_revolution(profile, step / 2, step, center, hemisphere_axis if hemisphere_axis is not None else (0, 1, 0))


def tube(a, b, r: float, step: float) -> Sampled:
    """The lateral surface of the cylinder of radius r around the segment a-b."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    length = np.linalg.norm(b - a)
    heights = _steps(0.0, length, step)
    profile = np.stack([np.full_like(heights, r), heights], axis=-1)
    return surface_of_revolution(profile, step / 2, step, a, b - a)


def disk(center, normal, r: float, step: float) -> Sampled:
    radii = _steps(0.0, r, step)
    profile = np.stack([radii, np.zeros_like(radii)], axis=-1)
    return surface_of_revolution(profile, step / 2, step, center, normal)


def _query_points(truth: Truth, dim: int, seed: int = 0) -> np.ndarray:
    """Half uniform in the cube, half near the surface (surface samples plus noise)."""
    rng = np.random.default_rng(seed)
    uniform = rng.uniform(-HALF_WIDTH, HALF_WIDTH, (QUERIES // 2, dim))
    samples = truth.surface.points
    near = samples[rng.integers(0, len(samples), QUERIES - QUERIES // 2)]
    near = near + rng.normal(0.0, 0.03, near.shape)
    return np.clip(np.concatenate([uniform, near]), -HALF_WIDTH, HALF_WIDTH)


# --- 2D profiles: boundary and inside test from the geometry ----------------------------------


@dataclass(frozen=True)
class Profile:
    boundary: Sampled
    inside: Callable[[np.ndarray], np.ndarray]
    low: tuple[float, float]
    high: tuple[float, float]

    @property
    def truth(self) -> Truth:
        return Truth(self.boundary, self.inside)

    def area(self, step: float) -> Sampled:
        """Points filling the region (a grid inside it, plus the boundary samples)."""
        xs, ys = _steps(self.low[0], self.high[0], step), _steps(self.low[1], self.high[1], step)
        grid = np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1).reshape(-1, 2)
        inner = grid[self.inside(grid)]
        # A region point is within half a cell diagonal of a grid point; if that one is
        # outside, the boundary lies between them, within the boundary's delta of a sample.
        return Sampled(np.concatenate([inner, self.boundary.points]), step * math.sqrt(2) / 2 + self.boundary.delta)


def circle_profile(center, r: float, step: float = STEP2) -> Profile:
    center = np.asarray(center, dtype=np.float64)
    return Profile(
        arc(center, r, 0.0, 2 * math.pi, step),
        lambda q: np.hypot(q[:, 0] - center[0], q[:, 1] - center[1]) <= r,
        tuple(center - r), tuple(center + r),
    )


def rect_profile(center, half, step: float = STEP2) -> Profile:
    c, h = np.asarray(center, dtype=np.float64), np.asarray(half, dtype=np.float64)
    corners = [c + h * s for s in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    return Profile(
        polyline(corners, step, closed=True),
        lambda q: np.all(np.abs(q - c) <= h, axis=-1),
        tuple(c - h), tuple(c + h),
    )


def triangle_profile(a, b, c, step: float = STEP2) -> Profile:
    vertices = np.asarray([a, b, c], dtype=np.float64)
    # Barycentric coordinates: q = a + s (b - a) + t (c - a); inside when s, t >= 0 and s + t <= 1.
    edges = np.stack([vertices[1] - vertices[0], vertices[2] - vertices[0]], axis=-1)
    inverse = np.linalg.inv(edges)

    def inside(q):
        st = (q - vertices[0]) @ inverse.T
        return (st[:, 0] >= 0) & (st[:, 1] >= 0) & (st[:, 0] + st[:, 1] <= 1)

    return Profile(polyline(vertices, step, closed=True), inside, tuple(vertices.min(axis=0)), tuple(vertices.max(axis=0)))


def rounded_rect(half, r: float, step: float = STEP2) -> Truth:
    """The rectangle of half-size ``half`` grown by r: four edges and four quarter circles."""
    hx, hy = half
    edges = (
        polyline([(hx + r, -hy), (hx + r, hy)], step) + polyline([(-hx - r, -hy), (-hx - r, hy)], step)
        + polyline([(-hx, hy + r), (hx, hy + r)], step) + polyline([(-hx, -hy - r), (hx, -hy - r)], step)
    )
    corners = None
    for k, (sx, sy) in enumerate(((1, 1), (-1, 1), (-1, -1), (1, -1))):
        quarter = arc((sx * hx, sy * hy), r, k * math.pi / 2, (k + 1) * math.pi / 2, step)
        corners = quarter if corners is None else corners + quarter
    half = np.asarray(half, dtype=np.float64)
    return Truth(edges + corners, lambda q: np.linalg.norm(q - np.clip(q, -half, half), axis=-1) <= r)


def rounded_box(half, r: float, step: float = STEP3) -> Truth:
    """The box grown by r: for each sign pattern of the 26 neighbour regions, the box's face,
    edge or corner moved out along the unit normals of that region (a face, a quarter
    cylinder, an octant of a sphere)."""
    half = np.asarray(half, dtype=np.float64)
    parts = []
    deltas = []
    for pattern in np.ndindex(3, 3, 3):
        signs = np.array(pattern) - 1
        if not signs.any():
            continue
        free = [i for i in range(3) if signs[i] == 0]
        fixed = [i for i in range(3) if signs[i] != 0]
        ranges = [_steps(-half[i], half[i], step) for i in free]
        if len(fixed) == 1:
            normals = [np.eye(3)[fixed[0]] * signs[fixed[0]]]
        else:
            angles = _steps(0.0, math.pi / 2, step / r)
            if len(fixed) == 2:
                normals = [sum(v * np.eye(3)[i] * signs[i] for v, i in zip((math.cos(a), math.sin(a)), fixed)) for a in angles]
            else:
                normals = []
                for polar in angles:
                    for azimuth in _steps(0.0, math.pi / 2, step / r):
                        v = (math.sin(polar) * math.cos(azimuth), math.sin(polar) * math.sin(azimuth), math.cos(polar))
                        normals.append(np.array(v) * signs)
        base = np.stack(np.meshgrid(*ranges, indexing="ij"), axis=-1).reshape(-1, len(free)) if free else np.zeros((1, 0))
        for n in normals:
            points = np.zeros((len(base), 3))
            points[:, free] = base
            points[:, fixed] = signs[fixed] * half[fixed]
            parts.append(points + r * n)
        deltas.append(step * math.sqrt(2) / 2)
    return Truth(
        Sampled(np.concatenate(parts), max(deltas)),
        lambda q: np.linalg.norm(q - np.clip(q, -half, half), axis=-1) <= r,
    )


# --- 3D shapes from the geometry ---------------------------------------------------------------


def box_truth(center, half, step: float = STEP3) -> Truth:
    c, h = np.asarray(center, dtype=np.float64), np.asarray(half, dtype=np.float64)
    return Truth(box_faces(c, h, step), lambda q: np.all(np.abs(q - c) <= h, axis=-1))


def sphere_truth(center, r: float, step: float = STEP3) -> Truth:
    c = np.asarray(center, dtype=np.float64)
    return Truth(sphere_surface(c, r, step), lambda q: np.linalg.norm(q - c, axis=-1) <= r)


def torus_truth(major: float, minor: float, step: float = STEP3) -> Truth:
    """The torus surface ((R + r cos v) cos u, r sin v, (R + r cos v) sin u)."""
    u = np.linspace(0.0, 2 * math.pi, max(int(math.ceil(2 * math.pi * (major + minor) / step)), 3), endpoint=False)
    v = np.linspace(0.0, 2 * math.pi, max(int(math.ceil(2 * math.pi * minor / step)), 3), endpoint=False)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    ring = major + minor * np.cos(vv)
    points = np.stack([ring * np.cos(uu), minor * np.sin(vv), ring * np.sin(uu)], axis=-1).reshape(-1, 3)

    def inside(q):
        # Inside when the point is within minor of the ring's centre circle (nearest point
        # of the circle: the circle's point in the direction of q's projection on XZ).
        rho = np.hypot(q[:, 0], q[:, 2])
        return (rho - major) ** 2 + q[:, 1] ** 2 <= minor ** 2

    return Truth(Sampled(points, step * math.sqrt(2) / 2), inside)


def spindle_torus_truth(major: float, minor: float, step: float = STEP3) -> Truth:
    """The outer surface of a self-intersecting torus: the torus's (u, v) points that are not
    strictly inside another tube ball (the solid is the union of balls of radius minor on the ring)."""
    torus = torus_truth(major, minor, step)
    points = torus.surface.points
    rho = np.hypot(points[:, 0], points[:, 2])
    keep = (rho - major) ** 2 + points[:, 1] ** 2 >= minor ** 2 - 1e-12
    return Truth(Sampled(points[keep], torus.surface.delta), torus.inside)


def capsule_truth(a, b, r: float, step: float = STEP3) -> Truth:
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if np.allclose(a, b):
        return sphere_truth(a, r, step)
    surface = tube(a, b, r, step) + sphere_surface(a, r, step, a - b) + sphere_surface(b, r, step, b - a)
    axis_points = polyline([a, b], step / 10).points

    def inside(q):
        return cKDTree(axis_points).query(q)[0] <= r  # within r of the axis, up to step / 20

    return Truth(Sampled(surface.points, surface.delta + step / 20), inside)


def capped_cylinder_truth(r: float, h: float, axis: int = 1, step: float = STEP3) -> Truth:
    w = np.eye(3)[axis]
    surface = tube(-h * w, h * w, r, step) + disk(h * w, w, r, step) + disk(-h * w, w, r, step)
    others = [i for i in range(3) if i != axis]
    return Truth(surface, lambda q: (np.hypot(q[:, others[0]], q[:, others[1]]) <= r) & (np.abs(q[:, axis]) <= h))


def infinite_cylinder_truth(r: float, step: float = STEP3) -> Truth:
    # The nearest point of an infinite cylinder has the query's height: a section of the
    # queries' height range is enough.
    surface = tube((0, -HALF_WIDTH, 0), (0, HALF_WIDTH, 0), r, step)
    return Truth(surface, lambda q: np.hypot(q[:, 0], q[:, 2]) <= r)


def plane_truth(normal, offset: float, step: float = STEP3) -> Truth:
    """The plane at signed distance offset along the unit normal; solid opposite the normal."""
    n = np.asarray(normal, dtype=np.float64)
    e1, e2, w = _frame(n)
    foot = offset * w
    extent = HALF_WIDTH * math.sqrt(3) + 0.1  # covers the projection of every query
    patch = parallelogram(foot - extent * (e1 + e2), 2 * extent * e1, 2 * extent * e2, 1.5 * step)
    return Truth(patch, lambda q: (q - foot) @ n < 0)


def line_truth(a, b, step: float) -> Truth:
    """A long stretch of the line through a and b: long enough to hold every query's projection."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    direction = _unit(b - a)
    centre = a - ((a @ direction) * direction)  # the point of the line closest to the origin
    extent = HALF_WIDTH * math.sqrt(len(a)) + 0.1
    return Truth(polyline([centre - extent * direction, centre + extent * direction], step), None)


def segment_truth(a, b, step: float) -> Truth:
    return Truth(polyline([a, b], step), None)


def revolved(profile: Profile, offset: float, step: float = STEP3) -> Truth:
    """A 2D profile in (distance from Y - offset, height), turned about Y (profile at u + offset > 0)."""
    points = profile.boundary.points + np.array([offset, 0.0])
    assert np.all(points[:, 0] > 0)
    surface = surface_of_revolution(points, profile.boundary.delta, step)
    return Truth(surface, lambda q: profile.inside(np.stack([np.hypot(q[:, 0], q[:, 2]) - offset, q[:, 1]], axis=-1)))


def extruded(profile: Profile, half_height: Optional[float], step: float = STEP3) -> Truth:
    """The profile's prism along Z: walls (and caps at z = +-half_height when finite)."""
    top = HALF_WIDTH if half_height is None else half_height
    boundary = profile.boundary.points
    zs = _steps(-top, top, step)
    walls = np.concatenate([np.column_stack([boundary, np.full(len(boundary), z)]) for z in zs])
    # A wall point is within the profile's delta across and half a step along Z of a sample.
    surface = Sampled(walls, math.hypot(profile.boundary.delta, step / 2))
    if half_height is None:
        return Truth(surface, lambda q: profile.inside(q[:, :2]))
    cap = profile.area(step)
    for z in (-half_height, half_height):
        surface = surface + Sampled(np.column_stack([cap.points, np.full(len(cap.points), z)]), cap.delta)
    return Truth(surface, lambda q: profile.inside(q[:, :2]) & (np.abs(q[:, 2]) <= half_height))


# --- transformations of a truth (samples moved forward, queries pulled back) -------------------


def affine(truth: Truth, matrix, offset=None) -> Truth:
    """The shape x -> M x + t: samples mapped forward, the inside test read at the inverse."""
    m = np.asarray(matrix, dtype=np.float64)
    t = np.zeros(len(m)) if offset is None else np.asarray(offset, dtype=np.float64)
    inverse = np.linalg.inv(m)
    stretch = float(np.linalg.norm(m, 2))
    surface = Sampled(truth.surface.points @ m.T + t, truth.surface.delta * stretch)
    inside = None if truth.inside is None else (lambda q: truth.inside((q - t) @ inverse.T))
    return Truth(surface, inside)


def rotation(dim: int, first: int, second: int, angle: float) -> np.ndarray:
    """The rotation taking +first towards +second: its columns are the images of the axes."""
    m = np.eye(dim)
    m[first, first], m[second, first] = math.cos(angle), math.sin(angle)  # e_first -> (c, s)
    m[first, second], m[second, second] = -math.sin(angle), math.cos(angle)  # e_second -> (-s, c)
    return m


def reflection_normal(normal) -> np.ndarray:
    n = np.asarray(normal, dtype=np.float64)
    return np.eye(len(n)) - 2.0 * np.outer(n, n) / (n @ n)


def reflection_line(a, b):
    """Reflection across the line through a and b: q -> 2 (foot of q on the line) - q."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    d = (b - a) / np.linalg.norm(b - a)
    m = 2.0 * np.outer(d, d) - np.eye(2)
    return m, a - m @ a


def translated(truth: Truth, v) -> Truth:
    return affine(truth, np.eye(len(v)), v)


def inverted(truth: Truth) -> Truth:
    return Truth(truth.surface, lambda q: ~truth.inside(q))


def lattice(truth_at: Callable[[np.ndarray], Truth], period) -> Truth:
    """Copies of a shape centred at every lattice point near the query cube."""
    period = np.asarray(period, dtype=np.float64)
    # A query's nearest copy is the one of its own cell (the copies used here are symmetric).
    ranges = [np.arange(-math.ceil(HALF_WIDTH / c), math.ceil(HALF_WIDTH / c) + 1) * c for c in period]
    centres = np.stack(np.meshgrid(*ranges, indexing="ij"), axis=-1).reshape(-1, len(period))
    copies = [truth_at(c) for c in centres]
    surface = copies[0].surface
    for copy in copies[1:]:
        surface = surface + copy.surface
    return Truth(surface, lambda q: np.any([c.inside(q) for c in copies], axis=0))


# --- the comparison -------------------------------------------------------------------------------


@dataclass(frozen=True)
class Comparison:
    over: float  # max(|f| - B): > 0 means f claims more distance than the surface allows
    error: float  # max |f - sign * B|: within delta for an exact distance
    wrong_sign: int  # points where f's sign contradicts the geometry
    delta: float

    @property
    def exact(self) -> bool:
        return self.over <= ROUNDING and self.error <= self.delta + ROUNDING and self.wrong_sign == 0

    @property
    def bound(self) -> bool:
        return self.over <= ROUNDING and self.wrong_sign == 0


def compare(values: np.ndarray, truth: Truth, queries: np.ndarray, where: Optional[np.ndarray] = None) -> Comparison:
    brute = truth.surface.nearest(queries)
    if truth.inside is None:
        signed = brute
        wrong_sign = int(np.sum(values < 0))
    else:
        inside = truth.inside(queries)
        signed = np.where(inside, -brute, brute)
        # Only where f is clearly nonzero: on the surface both signs are right.
        wrong_sign = int(np.sum((values < -ROUNDING) & ~inside) + np.sum((values > ROUNDING) & inside))
    mask = np.ones(len(queries), dtype=bool) if where is None else where
    if not mask.any():
        return Comparison(0.0, 0.0, 0, truth.surface.delta)
    return Comparison(
        float(np.max(np.abs(values[mask]) - brute[mask])),
        float(np.max(np.abs(values[mask] - signed[mask]))),
        wrong_sign,
        truth.surface.delta,
    )


def reference_values(text: str, queries: np.ndarray) -> np.ndarray:
    return reference.distance(sdflang.compile(text, target="sdf").scene, queries)


# --- exact cases ---------------------------------------------------------------------------------

_TRIANGLE = ((-0.3, -0.2), (0.3, -0.2), (0.0, 0.3))
_BOX = (0.2, 0.1, 0.05)


_ARROW = ((-0.4, 0.1), (0.1, 0.1), (0.1, 0.3), (0.45, 0.0), (0.1, -0.3), (0.1, -0.1), (-0.4, -0.1))


def polygon_truth(vertices, step: float = STEP2) -> Truth:
    """The closed chain sampled; inside by matplotlib's point-in-polygon test."""
    from matplotlib.path import Path as PlanePath

    return Truth(polyline(vertices, step, closed=True), PlanePath(np.asarray(vertices)).contains_points)


def _tri() -> Truth:
    return triangle_profile(*_TRIANGLE).truth


def _box_off() -> Truth:
    return box_truth((0.3, 0.1, 0.0), _BOX)


def _rect_off() -> Truth:
    return rect_profile((0.3, 0.1), (0.2, 0.05)).truth


# (name, scene, a function that builds the truth: sampling runs in the test, not at collection)
def _exact_cases():
    return [
        # 2D primitives
        ("circle", "circle(0.3)", lambda: circle_profile((0, 0), 0.3).truth),
        ("rect vec2", "rect((0.3, 0.1))", lambda: rect_profile((0, 0), (0.3, 0.1)).truth),
        ("rect number", "rect(0.2)", lambda: rect_profile((0, 0), (0.2, 0.2)).truth),
        ("triangle ccw", "triangle((-0.3, -0.2), (0.3, -0.2), (0, 0.3))", lambda: _tri()),
        ("triangle cw", "triangle((0, 0.3), (0.3, -0.2), (-0.3, -0.2))", lambda: _tri()),
        ("triangle obtuse", "triangle((-0.5, 0), (0.4, 0.05), (0.5, 0.3))", lambda: triangle_profile((-0.5, 0), (0.4, 0.05), (0.5, 0.3)).truth),
        ("line 2D", "line((0.1, -0.2), (0.4, 0.3))", lambda: line_truth((0.1, -0.2), (0.4, 0.3), STEP2)),
        ("segment 2D", "segment((-0.3, -0.2), (0.4, 0.3))", lambda: segment_truth((-0.3, -0.2), (0.4, 0.3), STEP2)),
        ("segment 2D point", "segment((0.1, 0.1), (0.1, 0.1))", lambda: segment_truth((0.1, 0.1), (0.1, 0.1), STEP2)),
        ("polygon not convex", f"polygon{_ARROW}", lambda: polygon_truth(_ARROW)),  # 10^5 points: tests/test_polygon.py
        # 3D primitives
        ("sphere", "sphere(0.3)", lambda: sphere_truth((0, 0, 0), 0.3)),
        ("box vec3", "box((0.3, 0.2, 0.1))", lambda: box_truth((0, 0, 0), (0.3, 0.2, 0.1))),
        ("box number", "box(0.25)", lambda: box_truth((0, 0, 0), (0.25, 0.25, 0.25))),
        ("plane", "plane((0, 1, 0), -0.3)", lambda: plane_truth((0, 1, 0), -0.3)),
        ("plane unnormalized", "plane((1, 2, -2), 0.1)", lambda: plane_truth((1, 2, -2), 0.1)),
        ("line 3D", "line((0.1, -0.2, 0.3), (0.4, 0.3, -0.1))", lambda: line_truth((0.1, -0.2, 0.3), (0.4, 0.3, -0.1), STEP3)),
        ("segment 3D", "segment((-0.3, -0.2, 0.1), (0.4, 0.3, -0.2))", lambda: segment_truth((-0.3, -0.2, 0.1), (0.4, 0.3, -0.2), STEP3)),
        ("capsule", "capsule((-0.2, 0.1, 0), (0.3, -0.2, 0.2), 0.1)", lambda: capsule_truth((-0.2, 0.1, 0), (0.3, -0.2, 0.2), 0.1)),
        ("capsule a == b", "capsule((0.1, 0.1, 0), (0.1, 0.1, 0), 0.2)", lambda: sphere_truth((0.1, 0.1, 0), 0.2)),
        ("torus", "torus(0.3, 0.05)", lambda: torus_truth(0.3, 0.05)),
        ("torus fat", "torus(0.25, 0.15)", lambda: torus_truth(0.25, 0.15)),
        ("cylinder", "cylinder(0.2)", lambda: infinite_cylinder_truth(0.2)),
        ("capped cylinder tall", "cylinder(0.1, 0.3)", lambda: capped_cylinder_truth(0.1, 0.3)),
        ("capped cylinder flat", "cylinder(0.3, 0.1)", lambda: capped_cylinder_truth(0.3, 0.1)),
        # isometries and scale of exact shapes
        ("translate 2D", "translate(triangle((-0.3, -0.2), (0.3, -0.2), (0, 0.3)), (0.2, -0.1))", lambda: translated(_tri(), (0.2, -0.1))),
        ("translate 3D", "translate(box((0.2, 0.1, 0.05)), (0.3, 0.1, 0))", lambda: _box_off()),
        ("rotate", "rotate(translate(rect((0.2, 0.05)), (0.3, 0.1)), 0.4)", lambda: affine(_rect_off(), rotation(2, 0, 1, 0.4))),
        ("rotXY", "rotXY(translate(box((0.2, 0.1, 0.05)), (0.3, 0.1, 0)), 0.4)", lambda: affine(_box_off(), rotation(3, 0, 1, 0.4))),
        ("rotYZ", "rotYZ(translate(box((0.05, 0.2, 0.1)), (0, 0.3, 0.1)), 0.4)",
         lambda: affine(box_truth((0, 0.3, 0.1), (0.05, 0.2, 0.1)), rotation(3, 1, 2, 0.4))),
        ("rotXZ", "rotXZ(translate(box((0.2, 0.1, 0.05)), (0.3, 0.1, 0)), 0.4)", lambda: affine(_box_off(), rotation(3, 0, 2, 0.4))),
        ("mirror 2D normal", "mirror(translate(triangle((-0.3, -0.2), (0.3, -0.2), (0, 0.3)), (0.2, 0.1)), (1, 1))",
         lambda: affine(translated(_tri(), (0.2, 0.1)), reflection_normal((1, 1)))),
        ("mirror 3D normal", "mirror(translate(box((0.2, 0.1, 0.05)), (0.3, 0.1, 0)), (1, 2, 3))",
         lambda: affine(_box_off(), reflection_normal((1, 2, 3)))),
        ("mirror line", "mirror(translate(rect((0.2, 0.05)), (0.3, 0.1)), (0, 0.2), (0.3, -0.1))",
         lambda: affine(_rect_off(), *reflection_line((0, 0.2), (0.3, -0.1)))),
        ("scale 2D", "scale(translate(triangle((-0.3, -0.2), (0.3, -0.2), (0, 0.3)), (0.1, 0)), 0.5)",
         lambda: affine(translated(_tri(), (0.1, 0)), 0.5 * np.eye(2))),
        ("scale 2D negative", "scale(translate(rect((0.1, 0.05)), (0.2, 0.1)), -2)",
         lambda: affine(rect_profile((0.2, 0.1), (0.1, 0.05), STEP2 / 2).truth, -2 * np.eye(2))),
        ("scale 3D negative", "scale(translate(box((0.2, 0.1, 0.05)), (0.3, 0.1, 0)), -1.5)",
         lambda: affine(box_truth((0.3, 0.1, 0.0), _BOX, STEP3 / 1.5), -1.5 * np.eye(3))),
        ("scale 3D torus", "scale(torus(0.2, 0.05), 1.5)", lambda: affine(torus_truth(0.2, 0.05, STEP3 / 1.5), 1.5 * np.eye(3))),
        ("repeat 2D", "repeat(rect((0.1, 0.05)), (0.5, 0.3))",
         lambda: lattice(lambda c: rect_profile(c, (0.1, 0.05)).truth, (0.5, 0.3))),
        ("repeat 3D", "repeat(sphere(0.1), (0.5, 0.3, 0.4))",
         lambda: lattice(lambda c: sphere_truth(c, 0.1, 2 * STEP3), (0.5, 0.3, 0.4))),
        # revolution and extrusion of exact profiles
        ("revolve circle = torus", "revolve(circle(0.05), 0.3)", lambda: torus_truth(0.3, 0.05)),
        ("revolve rect default offset", "revolve(translate(rect((0.05, 0.1)), (0.3, 0.1)))",
         lambda: revolved(rect_profile((0.3, 0.1), (0.05, 0.1), STEP3), 0.0)),
        ("revolve rect about its centre = capped cylinder", "revolve(rect((0.2, 0.1)))", lambda: capped_cylinder_truth(0.2, 0.1)),
        ("revolve triangle", "revolve(triangle((0, 0), (0.2, 0), (0.1, 0.3)), offset: 0.1)",
         lambda: revolved(triangle_profile((0, 0), (0.2, 0), (0.1, 0.3), STEP3), 0.1)),
        ("extrude infinite rect", "extrude(rect((0.2, 0.1)))", lambda: extruded(rect_profile((0, 0), (0.2, 0.1), STEP3), None)),
        ("extrude infinite triangle", "extrude(triangle((-0.3, -0.2), (0.3, -0.2), (0, 0.3)))", lambda: extruded(triangle_profile(*_TRIANGLE, STEP3), None)),
        ("extrude rect", "extrude(rect((0.2, 0.05)), 0.1)", lambda: extruded(rect_profile((0, 0), (0.2, 0.05), STEP3), 0.1)),
        ("extrude circle = cylinder along Z", "extrude(circle(0.2), 0.3)", lambda: capped_cylinder_truth(0.2, 0.3, axis=2)),
        ("extrude triangle", "extrude(triangle((-0.3, -0.2), (0.3, -0.2), (0, 0.3)), 0.2)", lambda: extruded(triangle_profile(*_TRIANGLE, STEP3), 0.2)),
        # distance operators on exact shapes (convex operands: exact on both sides)
        ("inflate rect", "inflate(rect((0.2, 0.1)), 0.05)", lambda: rounded_rect((0.2, 0.1), 0.05)),
        ("inflate box", "inflate(box((0.2, 0.1, 0.15)), 0.05)", lambda: rounded_box((0.2, 0.1, 0.15), 0.05)),
        ("inflate segment = capsule", "inflate(segment((0, 0, 0), (0.3, 0.1, 0)), 0.1)", lambda: capsule_truth((0, 0, 0), (0.3, 0.1, 0), 0.1)),
        ("onion sphere", "onion(sphere(0.3), 0.05)",
         lambda: Truth(sphere_surface((0, 0, 0), 0.25, STEP3) + sphere_surface((0, 0, 0), 0.35, STEP3),
               lambda q: np.abs(np.linalg.norm(q, axis=-1) - 0.3) <= 0.05)),
        ("invert 2D", "invert(triangle((-0.3, -0.2), (0.3, -0.2), (0, 0.3)))", lambda: inverted(_tri())),
        ("invert 3D", "invert(translate(box((0.2, 0.1, 0.05)), (0.3, 0.1, 0)))", lambda: inverted(_box_off())),
    ]


EXACT_CASES = _exact_cases()


@pytest.mark.parametrize("text, build", [pytest.param(t, tr, id=name) for name, t, tr in EXACT_CASES])
def test_exact_distance_matches_sampled_surface(text, build):
    truth = build()
    scene = sdflang.compile(text, target="sdf").scene
    queries = _query_points(truth, scene.dim)
    result = compare(reference.distance(scene, queries), truth, queries)
    assert result.exact, f"{text}: {result}"


# Exact only on one side: checked exact there, as a bound everywhere.
def _onion_rect() -> Truth:
    outer = rounded_rect((0.3, 0.2), 0.05)
    hole = rect_profile((0, 0), (0.25, 0.15))
    return Truth(outer.surface + hole.boundary, lambda q: outer.inside(q) & ~(np.all(np.abs(q) < (0.25, 0.15), axis=-1)))


def _one_sided_cases():
    return [
        # A rect's onion: exact outside the shell (beyond the outer rounded rect and inside the hole).
        ("onion rect", "onion(rect((0.3, 0.2)), 0.05)", _onion_rect, "outside"),
        # Shrinking a rect by 0.1 gives rect(0.2): exact inside, a bound outside (the corners stay sharp).
        ("inflate negative", "inflate(rect(0.3), -0.1)", lambda: rect_profile((0, 0), (0.2, 0.2)).truth, "inside"),
        # A spindle torus (minor > major): the union of balls on the ring; exact outside.
        ("spindle torus", "torus(0.1, 0.2)", lambda: spindle_torus_truth(0.1, 0.2), "outside"),
    ]


@pytest.mark.parametrize("text, build, side", [pytest.param(t, tr, s, id=n) for n, t, tr, s in _one_sided_cases()])
def test_one_sided_exact_distance(text, build, side):
    truth = build()
    scene = sdflang.compile(text, target="sdf").scene
    queries = _query_points(truth, scene.dim)
    values = reference.distance(scene, queries)
    inside = truth.inside(queries)
    assert compare(values, truth, queries).bound, text
    exact_side = compare(values, truth, queries, where=inside if side == "inside" else ~inside)
    assert exact_side.exact, f"{text} on the {side}: {exact_side}"


# --- bounds: combinators ------------------------------------------------------------------------------


def combined(parts: list[Truth], rule: str) -> Truth:
    """The boundary of a union / intersection / difference: each part's samples that lie on
    the result's boundary (outside the other parts, inside them, ...), by the inside tests."""
    points = []
    for index, part in enumerate(parts):
        samples = part.surface.points
        keep = np.ones(len(samples), dtype=bool)
        for other_index, other in enumerate(parts):
            if other_index == index:
                continue
            inside_other = other.inside(samples)
            if rule == "union":
                keep &= ~inside_other
            elif rule == "intersect":
                keep &= inside_other
            else:  # subtract: the first part outside the others, the others inside the first
                keep &= ~inside_other if (index == 0 or other_index != 0) else inside_other
        points.append(samples[keep])

    def inside(q):
        flags = [p.inside(q) for p in parts]
        if rule == "union":
            return np.any(flags, axis=0)
        if rule == "intersect":
            return np.all(flags, axis=0)
        return flags[0] & ~np.any(flags[1:], axis=0)

    return Truth(Sampled(np.concatenate(points), max(p.surface.delta for p in parts)), inside)


def _circles() -> list[Truth]:
    return [circle_profile((0, 0), 0.3).truth, circle_profile((0.3, 0), 0.2).truth, rect_profile((0, 0.25), (0.1, 0.1)).truth]


def _sphere_and_box() -> list[Truth]:
    return [sphere_truth((0, 0, 0), 0.3), box_truth((0.3, 0, 0), (0.2, 0.2, 0.2))]


def _combinator_cases():
    return [
        ("union 2D", "union(circle(0.3), translate(circle(0.2), (0.3, 0)), translate(rect(0.1), (0, 0.25)))", _circles, "union"),
        ("intersect 2D", "intersect(circle(0.3), translate(circle(0.2), (0.3, 0)))", lambda: _circles()[:2], "intersect"),
        ("subtract 2D", "subtract(circle(0.3), translate(circle(0.2), (0.3, 0)), translate(rect(0.1), (0, 0.25)))", _circles, "subtract"),
        ("union 3D", "union(sphere(0.3), translate(box(0.2), (0.3, 0, 0)))", _sphere_and_box, "union"),
        ("intersect 3D", "intersect(sphere(0.3), translate(box(0.2), (0.3, 0, 0)))", _sphere_and_box, "intersect"),
        ("subtract 3D", "subtract(sphere(0.3), translate(box(0.2), (0.3, 0, 0)))", _sphere_and_box, "subtract"),
    ]


@pytest.mark.parametrize("text, build, rule", [pytest.param(t, p, r, id=n) for n, t, p, r in _combinator_cases()])
def test_combinator_is_a_bound_and_exact_where_claimed(text, build, rule):
    """A bound with the right sign everywhere; exact outside a union and inside an
    intersection or difference, where the distance to the result is the smallest
    distance to the parts' surfaces (checked against the unfiltered samples)."""
    parts = build()
    scene = sdflang.compile(text, target="sdf").scene
    truth = combined(parts, rule)
    queries = _query_points(truth, scene.dim)
    values = reference.distance(scene, queries)
    assert compare(values, truth, queries).bound, text
    nearest_part = Truth(Sampled(np.concatenate([p.surface.points for p in parts]), truth.surface.delta), truth.inside)
    inside = truth.inside(queries)
    where = ~inside if rule == "union" else inside
    assert where.sum() > 100
    exact = compare(values, nearest_part, queries, where=where)
    assert exact.exact, f"{text}: {exact}"


# --- bounds: smooth combinators (against their own zero set) -------------------------------------------


def zero_set(function: Callable[[np.ndarray], np.ndarray], dim: int, count: int) -> Sampled:
    """Points of the zero set of ``function`` where it crosses the grid lines of a count^dim
    grid over the query cube, located by bisection to 1e-12."""
    axis = np.linspace(-HALF_WIDTH, HALF_WIDTH, count)
    found = []
    for direction in range(dim):
        grid = np.stack(np.meshgrid(*([axis] * dim), indexing="ij"), axis=-1)
        grid = np.moveaxis(grid, direction, -2)  # (..., count along direction, dim)
        values = function(grid.reshape(-1, dim)).reshape(grid.shape[:-1])
        crossing = np.sign(values[..., :-1]) != np.sign(values[..., 1:])
        low, high = grid[..., :-1, :][crossing], grid[..., 1:, :][crossing]
        low_value = values[..., :-1][crossing]
        for _ in range(40):
            middle = (low + high) / 2
            value = function(middle)
            same = np.sign(value) == np.sign(low_value)
            low = np.where(same[:, None], middle, low)
            high = np.where(same[:, None], high, middle)
            low_value = np.where(same, value, low_value)
        found.append((low + high) / 2)
    # Sampled only for the bound check: every sample is on the zero set; delta is not used.
    return Sampled(np.concatenate(found), float("inf"))


SMOOTH_CASES = [
    ("smooth_union 2D", "smooth_union(circle(0.2), translate(rect(0.1), (0.3, 0)), translate(circle(0.1), (0, 0.3)), k: 0.15)",
     [circle_profile((0, 0), 0.2).inside, rect_profile((0.3, 0), (0.1, 0.1)).inside, circle_profile((0, 0.3), 0.1).inside], "union"),
    ("smooth_intersect 2D", "smooth_intersect(circle(0.3), translate(rect(0.2), (0.2, 0)), k: 0.15)",
     [circle_profile((0, 0), 0.3).inside, rect_profile((0.2, 0), (0.2, 0.2)).inside], "intersect"),
    ("smooth_subtract 2D", "smooth_subtract(rect(0.3), circle(0.2), k: 0.15)",
     [rect_profile((0, 0), (0.3, 0.3)).inside, circle_profile((0, 0), 0.2).inside], "subtract"),
    ("smooth_union 3D", "smooth_union(sphere(0.2), translate(box(0.1), (0.3, 0, 0)), k: 0.15)",
     [sphere_truth((0, 0, 0), 0.2, 1.0).inside, box_truth((0.3, 0, 0), (0.1, 0.1, 0.1), 1.0).inside], "union"),
    ("smooth_intersect 3D", "smooth_intersect(sphere(0.3), translate(box(0.2), (0.2, 0, 0)), k: 0.15)",
     [sphere_truth((0, 0, 0), 0.3, 1.0).inside, box_truth((0.2, 0, 0), (0.2, 0.2, 0.2), 1.0).inside], "intersect"),
    ("smooth_subtract 3D", "smooth_subtract(box(0.3), sphere(0.35), k: 0.15)",
     [box_truth((0, 0, 0), (0.3, 0.3, 0.3), 1.0).inside, sphere_truth((0, 0, 0), 0.35, 1.0).inside], "subtract"),
]


# blend_union, blend_intersect, blend_subtract have smooth_*'s field (only the shader's materials differ).
SMOOTH_CASES += [(name.replace("smooth_", "blend_"), text.replace("smooth_", "blend_"), insides, rule)
                 for name, text, insides, rule in SMOOTH_CASES]


@pytest.mark.parametrize("text, insides, rule", [pytest.param(t, i, r, id=n) for n, t, i, r in SMOOTH_CASES])
def test_smooth_combinator_is_a_bound(text, insides, rule):
    """|f| never exceeds the distance to f's own zero set, and the smooth shape contains the
    union / is contained in the intersection or difference of the parts (by their geometry)."""
    scene = sdflang.compile(text, target="sdf").scene

    def f(points):
        return reference.distance(scene, points)

    surface = zero_set(f, scene.dim, 300 if scene.dim == 2 else 90)
    rng = np.random.default_rng(0)
    queries = np.concatenate([
        rng.uniform(-HALF_WIDTH, HALF_WIDTH, (QUERIES, scene.dim)),
        surface.points[rng.integers(0, len(surface.points), QUERIES)] + rng.normal(0.0, 0.03, (QUERIES, scene.dim)),
    ])
    values = f(queries)
    over = np.abs(values) - surface.nearest(queries)
    assert np.max(over) <= ROUNDING, f"{text}: |f| exceeds the distance to its zero set by {np.max(over):.3g}"
    flags = [inside(queries) for inside in insides]
    if rule == "union":
        assert np.all(values[np.any(flags, axis=0)] <= ROUNDING), "the smooth union must contain every part"
    elif rule == "intersect":
        assert np.all(np.all(flags, axis=0)[values < -ROUNDING]), "the smooth intersection must lie inside every part"
    else:
        solid = flags[0] & ~np.any(flags[1:], axis=0)
        assert np.all(solid[values < -ROUNDING]), "the smooth difference must lie inside the difference"


# --- the truth catches the thesis's mistakes ------------------------------------------------------------


def _segment_clamp_always_one(p):
    """Thesis mistake 5: max(min(h, 0), 1) instead of clamp(h, 0, 1): always the end b."""
    a, b = np.array([-0.3, -0.2]), np.array([0.4, 0.3])
    h = np.maximum(np.minimum(((p - a) @ (b - a)) / ((b - a) @ (b - a)), 0.0), 1.0)
    return np.linalg.norm(p - a - h[:, None] * (b - a), axis=-1)


def _line_3d_as_segment(p):
    """Thesis mistake 6: the 3D "line" uses the clamped projection."""
    a, b = np.array([0.1, -0.2, 0.3]), np.array([0.4, 0.3, -0.1])
    h = np.clip(((p - a) @ (b - a)) / ((b - a) @ (b - a)), 0.0, 1.0)
    return np.linalg.norm(p - a - h[:, None] * (b - a), axis=-1)


def _capped_cylinder_terms_swapped(p):
    """Thesis mistake 7 made real: the interior term computed the way the exterior one is."""
    q = np.stack([np.hypot(p[:, 0], p[:, 2]) - 0.1, np.abs(p[:, 1]) - 0.3], axis=-1)
    return np.minimum(np.linalg.norm(np.maximum(q, 0.0), axis=-1), 0.0) + np.maximum(np.max(q, axis=-1), 0.0)


def _capped_cylinder_radius_and_height_swapped(p):
    """The thesis's SDFCilindro(p, h, r) called with our (r, half_height) order."""
    q = np.stack([np.hypot(p[:, 0], p[:, 2]) - 0.3, np.abs(p[:, 1]) - 0.1], axis=-1)
    return np.linalg.norm(np.maximum(q, 0.0), axis=-1) + np.minimum(np.max(q, axis=-1), 0.0)


def _rotation_wrong_direction(p):
    """Thesis mistake 8: p * rot(a) turns the other way."""
    return reference_values("rotXY(translate(box((0.2, 0.1, 0.05)), (0.3, 0.1, 0)), -0.4)", p)


def _rotate_2d_wrong_direction(p):
    return reference_values("rotate(translate(rect((0.2, 0.05)), (0.3, 0.1)), -0.4)", p)


MISTAKES = [
    ("segment 2D", _segment_clamp_always_one),
    ("line 3D", _line_3d_as_segment),
    ("capped cylinder tall", _capped_cylinder_terms_swapped),
    ("capped cylinder tall", _capped_cylinder_radius_and_height_swapped),
    ("rotXY", _rotation_wrong_direction),
    ("rotate", _rotate_2d_wrong_direction),
]


@pytest.mark.parametrize("case, mistaken", MISTAKES, ids=lambda v: getattr(v, "__name__", v))
def test_truth_catches_the_thesis_mistakes(case, mistaken):
    """The comparison that accepts the catalogue rejects each listed mistake."""
    text, truth = next((t, build()) for name, t, build in EXACT_CASES if name == case)
    queries = _query_points(truth, truth.surface.points.shape[1])
    assert compare(reference_values(text, queries), truth, queries).exact
    result = compare(mistaken(queries), truth, queries)
    assert not result.exact, f"{mistaken.__name__} passed: {result}"
    assert max(result.over, result.error) > 10 * result.delta


def test_repeat_of_an_off_centre_operand_overestimates():
    """Why pRepeat's comment limits exactness to symmetric operands: a copy in the
    neighbour cell can be nearer than the own cell's, and the fold never sees it."""
    text = "repeat(translate(circle(0.05), (0.2, 0)), 0.5)"
    truth = lattice(lambda c: circle_profile(c + np.array([0.2, 0.0]), 0.05).truth, (0.5, 0.5))
    queries = _query_points(truth, 2)
    result = compare(reference_values(text, queries), truth, queries)
    assert result.over > 0.1, result


# Entries with no exact claim to check (their results are only approximate distances).
NOT_EXACT = {
    "3D twist(s, k)": "not an isometry: distances can be overestimated",
    "3D bend(s, k)": "not an isometry: distances can be overestimated",
    "2D deform(s, map)": "an arbitrary warp of the point: no distance guarantee",
    "3D deform(s, map)": "an arbitrary warp of the point: no distance guarantee",
}


def _key(entry) -> str:
    return f"{entry.dim}D {entry.signature}"


def test_every_entry_is_checked_against_truth_or_declared_inexact():
    """A new catalogue entry must get a ground-truth case here (as the outermost shape of a
    scene) or be declared inexact in NOT_EXACT."""
    import test_catalogue_shapes
    from sdflang.catalogue import ENTRIES

    texts = [t for _, t, _ in EXACT_CASES] + [t for _, t, _, _ in _one_sided_cases()]
    texts += [t for _, t, _, _ in _combinator_cases()] + [t for _, t, _, _ in SMOOTH_CASES]
    texts += [t for _, t, _, _ in test_catalogue_shapes.TRUTH_CASES]
    covered = {_key(sdflang.compile(text, target="sdf").scene.root.entry) for text in texts}
    keys = {_key(entry) for entry in ENTRIES}
    assert not sorted(keys - covered - set(NOT_EXACT)), "entries with neither a truth case nor a NOT_EXACT reason"
    assert not sorted(set(NOT_EXACT) - keys), "NOT_EXACT names entries that are not in the catalogue"
    assert not sorted(set(NOT_EXACT) & covered), "an entry is both checked as exact and declared inexact"


def test_every_distance_helper_states_its_exactness():
    """Each GLSL helper of a distance, point map or combinator says in its comment whether it
    is exact, a bound, an isometry or an overestimate (what the tests above check)."""
    from sdflang.catalogue import ENTRIES

    helpers = {}
    for entry in ENTRIES:
        mappings = [entry.primitive, entry.point, entry.distance, entry.combine]
        if entry.custom_point is not None:
            mappings.append(entry.custom_point(dict(sdflang.compile(entry.example, target="sdf").scene.root.prepared), "pDeform"))
        for mapping in mappings:
            if mapping is not None:
                helpers[mapping.glsl.name] = mapping.glsl.source
    assert len(helpers) > 30
    words = ("exact", "bound", "isometry", "overestimate")
    for name, source in helpers.items():
        comment = " ".join(line for line in source.splitlines() if line.startswith("//")).lower()
        assert any(word in comment for word in words), f"{name}: {comment!r}"


@pytest.mark.parametrize("name", ["smooth_union", "smooth_intersect", "smooth_subtract"])
def test_smooth_combinator_has_no_kink_where_it_blends(name):
    """The blend is C1: along lines that cross the blend region (|a -/+ b| < k) and avoid the
    circles' centres, the slope changes only as much as the curvature allows (a blend factor
    other than k/4 would leave a jump of order 1 at the tie)."""
    first, second = "circle(0.3)", "translate(circle(0.2), (0.3, 0.05))"
    scene = sdflang.compile(f"{name}({first}, {second}, k: 0.15)", target="sdf").scene
    a_scene, b_scene = (sdflang.compile(text, target="sdf").scene for text in (first, second))
    x = np.linspace(-0.6, 0.6, 24001)
    for height in (0.12, 0.17, -0.1):
        points = np.stack([x, np.full_like(x, height)], axis=-1)
        a, b = reference.distance(a_scene, points), reference.distance(b_scene, points)
        tie = np.abs(a + b) if name == "smooth_subtract" else np.abs(a - b)
        assert np.any(tie < 0.1), "the line should cross the blend region"
        slope = np.diff(reference.distance(scene, points)) / np.diff(x)
        # |f''| <= 1 / (distance to a centre) + 2 / k along these lines: well under 0.01 per step.
        assert np.max(np.abs(np.diff(slope))) < 0.01, f"{name} at y = {height}"
