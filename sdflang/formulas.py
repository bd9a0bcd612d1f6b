"""float64 reference implementations of the catalogue's Quilez-style shapes (issue 17).

Each function takes points ``p`` of shape (..., dim) and the prepared arguments, and returns
the signed distance the matching GLSL helper of :mod:`sdflang.catalogue` computes, step for
step, in float64: the tests compare the two on real GL, and compare these with ground truth
sampled from each shape's geometry (tests/test_catalogue_shapes.py), never with a second copy
of the same formula.

Conventions (derivations in the docstrings): 2D shapes lie in the XY plane, centred at the
origin unless said otherwise; a shape with a "pointing" direction points along +Y; folds by a
shape's mirror symmetries map the point into one chamber of its symmetry group, where the
nearest boundary point of a point of the chamber lies (for a reflection group, the orbit of
any boundary point has its nearest member to the chamber's points in the chamber itself).
"""

from __future__ import annotations

import math

import numpy as np

# Bisection steps of the ellipse's closest-point search: the GLSL's 24 reach float32's angle
# resolution near pi/2; the reference goes on to float64's.
ELLIPSE_STEPS = 56


def _length(v: np.ndarray) -> np.ndarray:
    return np.sqrt(np.sum(v * v, axis=-1))


def _arr(v) -> np.ndarray:
    return np.asarray(v, dtype=np.float64)


def segment_distance(p: np.ndarray, a, b) -> np.ndarray:
    """Distance from p to the segment a-b (a point when a == b), broadcasting a and b."""
    a, b = _arr(a), _arr(b)
    pa, ba = p - a, b - a
    h = np.clip(np.sum(pa * ba, axis=-1) / np.maximum(np.sum(ba * ba, axis=-1), 1e-30), 0.0, 1.0)
    return _length(pa - ba * h[..., None])


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def _xy(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.stack([x, y], axis=-1)


# --- 2D -----------------------------------------------------------------------------------------


def ellipse(p: np.ndarray, radii) -> np.ndarray:
    """Ellipse with semi-axes (a, b). In the first quadrant (a mirror-symmetric shape) the
    closest point is e(t) = (a cos t, b sin t), t in [0, pi/2], where g(t) = (p - e) . e'(t) =
    (a^2 - b^2) sin t cos t - a x sin t + b y cos t vanishes; g(0) = b y >= 0 and
    g(pi/2) = -a x <= 0, and the root in between where g goes from + to - is the minimum of the
    distance (one such root for a point of the open quadrant): found by bisection."""
    a, b = float(radii[0]), float(radii[1])
    x, y = np.abs(p[..., 0]), np.abs(p[..., 1])
    lo, hi = np.zeros_like(x), np.full_like(x, math.pi / 2)
    for _ in range(ELLIPSE_STEPS):
        t = 0.5 * (lo + hi)
        c, s = np.cos(t), np.sin(t)
        g = (a * a - b * b) * s * c - a * x * s + b * y * c
        lo, hi = np.where(g > 0.0, t, lo), np.where(g > 0.0, hi, t)
    t = 0.5 * (lo + hi)
    d = np.hypot(x - a * np.cos(t), y - b * np.sin(t))
    inside = (x * b) ** 2 + (y * a) ** 2 < (a * b) ** 2
    return np.where(inside, -d, d)


def rounded_rect(p: np.ndarray, half_size, r: float) -> np.ndarray:
    """The rectangle of half-size b - r inflated by r (r clamped to the smaller half side):
    a convex shape inflated, exact on both sides."""
    b = _arr(half_size)
    r = min(max(r, 0.0), float(np.min(b)))
    q = np.abs(p) - b + r
    return _length(np.maximum(q, 0.0)) + np.minimum(np.max(q, axis=-1), 0.0) - r


def regular_polygon(p: np.ndarray, r: float, n: float) -> np.ndarray:
    """Regular n-gon of circumradius r with a vertex on +Y. Folded into the chamber between a
    vertex ray and the next edge's midpoint ray, at angle phi from the midpoint ray the point is
    (u, v) = |p| (cos phi, sin phi); the half edge there is u = r cos(pi/n), 0 <= v <= r sin(pi/n),
    and points of the chamber with v beyond the vertex have u beyond the edge (outside)."""
    sector = 2.0 * math.pi / n
    theta = np.arctan2(p[..., 0], p[..., 1])
    folded = np.abs(theta - sector * np.round(theta / sector))
    phi = math.pi / n - folded
    length = _length(p)
    u, v = length * np.cos(phi), length * np.sin(phi)
    du = u - r * math.cos(math.pi / n)
    dv = np.maximum(v - r * math.sin(math.pi / n), 0.0)
    return np.hypot(du, dv) * np.sign(du)


def trapezoid(p: np.ndarray, r1: float, r2: float, half_height: float) -> np.ndarray:
    """Trapezoid with half-width r1 at y = -h and r2 at y = h. For x >= 0 (mirror fold) the
    boundary is the bottom half edge, the slanted side and the top half edge; inside below the
    top, above the bottom and left of the side (a positive cross product with the side)."""
    h = half_height
    q = _xy(np.abs(p[..., 0]), p[..., 1])
    bottom = segment_distance(q, (0.0, -h), (r1, -h))
    side = segment_distance(q, (r1, -h), (r2, h))
    top = segment_distance(q, (r2, h), (0.0, h))
    d = np.minimum(np.minimum(bottom, side), top)
    cross = (r2 - r1) * (q[..., 1] + h) - 2.0 * h * (q[..., 0] - r1)
    inside = (np.abs(q[..., 1]) < h) & (cross > 0.0)
    return np.where(inside, -d, d)


def isosceles_triangle(p: np.ndarray, half_base: float, height: float) -> np.ndarray:
    """Base from (-w, 0) to (w, 0), apex (0, h): the trapezoid (w, 0) of half-height h/2 moved up."""
    return trapezoid(p - np.array([0.0, 0.5 * height]), half_base, 0.0, 0.5 * height)


def rhombus(p: np.ndarray, half_diagonals) -> np.ndarray:
    """Rhombus with vertices (+-a, 0), (0, +-b): in the first quadrant the edge (a, 0)-(0, b);
    inside where b x + a y < a b."""
    a, b = float(half_diagonals[0]), float(half_diagonals[1])
    q = np.abs(p)
    d = segment_distance(q, (a, 0.0), (0.0, b))
    inside = b * q[..., 0] + a * q[..., 1] < a * b
    return np.where(inside, -d, d)


def star(p: np.ndarray, r: float, n: float, inner: float) -> np.ndarray:
    """n-pointed star: the polygon through the points r at angles 2 pi k / n from +Y and inner
    radius points halfway between. Folded into the chamber [0, pi/n] from a point's ray, the
    boundary is the segment A = (0, r) to B = inner (sin(pi/n), cos(pi/n)); the origin's side of
    line AB (a negative cross product) is inside."""
    sector = 2.0 * math.pi / n
    theta = np.arctan2(p[..., 0], p[..., 1])
    folded = np.abs(theta - sector * np.round(theta / sector))
    length = _length(p)
    q = _xy(length * np.sin(folded), length * np.cos(folded))
    a = np.array([0.0, r])
    b = inner * np.array([math.sin(math.pi / n), math.cos(math.pi / n)])
    d = segment_distance(q, a, b)
    inside = _cross(b - a, q - a) < 0.0
    return np.where(inside, -d, d)


def _arc_curve_distance(p: np.ndarray, r: float, angle: float) -> np.ndarray:
    """Unsigned distance to the arc of radius r within angle a of +Y (a clamped to [0, pi]):
    within the arc's angle the nearest point is radial, beyond it the nearer end (x >= 0 fold)."""
    a = min(max(angle, 0.0), math.pi)
    x, y = np.abs(p[..., 0]), p[..., 1]
    theta = np.arctan2(x, y)
    end = r * np.array([math.sin(a), math.cos(a)])
    radial = np.abs(np.hypot(x, y) - r)
    to_end = np.hypot(x - end[0], y - end[1])
    return np.where(theta < a, radial, to_end)


def arc(p: np.ndarray, r: float, angle: float, thickness: float) -> np.ndarray:
    """The arc of radius r within angle a of +Y, thickened by half-width t (round ends)."""
    return _arc_curve_distance(p, r, angle) - thickness


def pie(p: np.ndarray, r: float, angle: float) -> np.ndarray:
    """The sector of the disc of radius r within angle a of +Y: for x >= 0 its boundary is the
    radius from the origin to the end E and the arc from (0, r) to E; inside where |p| < r and
    the angle from +Y is below a."""
    a = min(max(angle, 0.0), math.pi)
    x, y = np.abs(p[..., 0]), p[..., 1]
    end = r * np.array([math.sin(a), math.cos(a)])
    q = _xy(x, y)
    d = np.minimum(segment_distance(q, (0.0, 0.0), end), _arc_curve_distance(q, r, a))
    inside = (np.hypot(x, y) < r) & (np.arctan2(x, y) < a)
    return np.where(inside, -d, d)


def vesica(p: np.ndarray, r: float, d: float) -> np.ndarray:
    """The lens where the discs of radius r centred at (-d, 0) and (d, 0) overlap (tips at
    (0, +-h), h = sqrt(r^2 - d^2)). In the first quadrant the boundary is the arc of the disc
    centred at C = (-d, 0) from (r - d, 0) to the tip T = (0, h); points beyond the ray C->T are
    nearest to T (outside), the others to the circle. d >= r: the lens is the origin alone."""
    h2 = r * r - d * d
    q = np.abs(p)
    if h2 <= 0.0:
        return _length(q)
    h = math.sqrt(h2)
    beyond = d * q[..., 1] - h * (q[..., 0] + d) > 0.0
    to_tip = np.hypot(q[..., 0], q[..., 1] - h)
    to_circle = np.hypot(q[..., 0] + d, q[..., 1]) - r
    return np.where(beyond, to_tip, to_circle)


def bezier(p: np.ndarray, a, b, c) -> np.ndarray:
    """Unsigned distance to the quadratic Bezier curve B(t) = (1-t)^2 a + 2t(1-t) b + t^2 c,
    t in [0, 1]. With u = b - a, w = a - 2b + c, e = a - p: B(t) - p = e + 2t u + t^2 w, and
    (B - p) . B'/2 = 0 is the cubic t^3 (w.w) + 3 t^2 (u.w) + t (2 u.u + e.w) + e.u = 0, solved
    in closed form (Cardano: one real root, or three by the cosine formula) and polished by two
    Newton steps on the geometric form; the ends t = 0 and t = 1 are candidates too. A straight
    curve (w = 0) is the segment a-c."""
    a, b, c = _arr(a), _arr(b), _arr(c)
    u, w = b - a, a - 2.0 * b + c
    ww = float(w @ w)
    if ww <= 1e-10 * max(float(u @ u), 1e-30):
        return segment_distance(p, a, c)
    e = a - p
    kx = float(u @ w) / ww
    ky = (2.0 * float(u @ u) + e @ w) / (3.0 * ww)
    kz = (e @ u) / ww
    p3 = ky - kx * kx
    q2 = 0.5 * (kx * (2.0 * kx * kx - 3.0 * ky) + kz)
    disc = q2 * q2 + p3 * p3 * p3
    # one real root (disc >= 0), stable form: u = s - p3 / s with s = cbrt(-q2 - sign(q2) sqrt(disc))
    root = np.sqrt(np.maximum(disc, 0.0))
    s = np.cbrt(-q2 - np.where(q2 >= 0.0, root, -root))
    one = np.where(s != 0.0, s - p3 / np.where(s != 0.0, s, 1.0), 0.0) - kx
    # three real roots (disc < 0, so p3 < 0)
    m = np.sqrt(np.maximum(-p3, 0.0))
    cos3 = np.clip(-q2 / np.maximum(m * m * m, 1e-30), -1.0, 1.0)
    phi = np.arccos(cos3) / 3.0
    three = [2.0 * m * np.cos(phi - k * 2.0 * math.pi / 3.0) - kx for k in range(3)]
    candidates = [np.where(disc >= 0.0, one, three[0]), np.where(disc >= 0.0, one, three[1]),
                  np.where(disc >= 0.0, one, three[2])]

    def distance_at(t):
        t = np.clip(t, 0.0, 1.0)
        for _ in range(2):
            point = e + (2.0 * t)[..., None] * u + (t * t)[..., None] * w
            slope = u + t[..., None] * w
            value = np.sum(point * slope, axis=-1)
            derivative = 2.0 * np.sum(slope * slope, axis=-1) + np.sum(point * w, axis=-1)
            t = np.clip(t - np.where(derivative > 0.0, value / np.where(derivative > 0.0, derivative, 1.0), 0.0), 0.0, 1.0)
        return _length(e + (2.0 * t)[..., None] * u + (t * t)[..., None] * w)

    zero = np.zeros(p.shape[:-1])
    out = np.minimum(distance_at(zero), distance_at(zero + 1.0))
    for t in candidates:
        out = np.minimum(out, distance_at(t))
    return out


# --- 3D -----------------------------------------------------------------------------------------


def _capped(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Distance from the signed pair (u, v) to the quadrant u, v <= 0 (a product of two shapes)."""
    return np.minimum(np.maximum(u, v), 0.0) + np.hypot(np.maximum(u, 0.0), np.maximum(v, 0.0))


def _rho(p: np.ndarray) -> np.ndarray:
    return np.hypot(p[..., 0], p[..., 2])


def ellipsoid(p: np.ndarray, radii) -> np.ndarray:
    """A bound: with g(p) = |p / r| (1 on the surface), g is 1/min(r)-Lipschitz, so
    (g - 1) min(r) never exceeds the distance to the surface g = 1, on either side."""
    r = _arr(radii)
    return (_length(p / r) - 1.0) * float(np.min(r))


def triangle_distance3(p: np.ndarray, a, b, c) -> np.ndarray:
    """Unsigned distance to the triangle a, b, c in 3D: the plane's distance where the point's
    projection lies inside (on the inner side of the three edges), else the nearest edge's."""
    a, b, c = _arr(a), _arr(b), _arr(c)
    n = np.cross(b - a, a - c)
    nn = float(n @ n)
    edges = np.minimum(np.minimum(segment_distance(p, a, b), segment_distance(p, b, c)), segment_distance(p, c, a))
    if nn == 0.0:
        return edges
    sides = [(p - v) @ np.cross(e, n) for v, e in ((a, b - a), (b, c - b), (c, a - c))]
    inside = (np.minimum(np.minimum(sides[0], sides[1]), sides[2]) >= 0.0) | (np.maximum(np.maximum(sides[0], sides[1]), sides[2]) <= 0.0)
    return np.where(inside, np.abs((p - a) @ n) / math.sqrt(nn), edges)


def octahedron(p: np.ndarray, r: float) -> np.ndarray:
    """|x| + |y| + |z| <= r. In the first octant (the chamber of its mirror symmetries) the
    boundary is the face with vertices r e_x, r e_y, r e_z; signed by x + y + z - r."""
    q = np.abs(p)
    d = triangle_distance3(q, (r, 0.0, 0.0), (0.0, r, 0.0), (0.0, 0.0, r))
    return np.where(np.sum(q, axis=-1) - r < 0.0, -d, d)


def rounded_box(p: np.ndarray, half_size, r: float) -> np.ndarray:
    """The box of half-size b - r inflated by r (r clamped to the smallest half side)."""
    b = _arr(half_size)
    r = min(max(r, 0.0), float(np.min(b)))
    q = np.abs(p) - b + r
    return _length(np.maximum(q, 0.0)) + np.minimum(np.max(q, axis=-1), 0.0) - r


def _box(p: np.ndarray, centre, half) -> np.ndarray:
    q = np.abs(p - _arr(centre)) - _arr(half)
    return _length(np.maximum(q, 0.0)) + np.minimum(np.max(q, axis=-1), 0.0)


def box_frame(p: np.ndarray, half_size, thickness: float) -> np.ndarray:
    """The 12 edge bars (square section of half-side e) of the box of half-size b: in the first
    octant the union of the three bars at the corner b (the other bars are their mirror images)."""
    b = _arr(half_size)
    e = min(max(thickness, 0.0), float(np.min(b)))
    q = np.abs(p)
    bars = [_box(q, (0.0, b[1] - e, b[2] - e), (b[0], e, e)),
            _box(q, (b[0] - e, 0.0, b[2] - e), (e, b[1], e)),
            _box(q, (b[0] - e, b[1] - e, 0.0), (e, e, b[2]))]
    return np.minimum(np.minimum(bars[0], bars[1]), bars[2])


def capped_cone(p: np.ndarray, r1: float, r2: float, half_height: float) -> np.ndarray:
    """The trapezoid profile (r1 at y = -h, r2 at y = h) revolved about Y: the profile is
    symmetric about the axis, so the distance in (distance from the axis, y) is the 3D one."""
    return trapezoid(_xy(_rho(p), p[..., 1]), r1, r2, half_height)


def cone(p: np.ndarray, r: float, height: float) -> np.ndarray:
    """Base disc of radius r at y = 0, apex at y = height: the capped cone (r, 0) moved up."""
    return capped_cone(p - np.array([0.0, 0.5 * height, 0.0]), r, 0.0, 0.5 * height)


def round_cone(p: np.ndarray, r1: float, r2: float, height: float) -> np.ndarray:
    """Convex hull of the balls r1 at the origin and r2 at (0, h, 0), in (rho, y): with the outer
    tangent's unit normal n = (sqrt(1 - s^2), s), s = (r1 - r2) / h (n . (C2 - C1) = r1 - r2),
    points below C1's normal line are nearest to ball 1, above C2's to ball 2, between to the
    tangent line. One ball inside the other (h <= |r1 - r2|): the bigger ball."""
    q = _xy(_rho(p), p[..., 1])
    to_first = _length(q) - r1
    to_second = _length(q - np.array([0.0, height])) - r2
    if height <= abs(r1 - r2):
        return np.minimum(to_first, to_second)
    s = (r1 - r2) / height
    c = math.sqrt(1.0 - s * s)
    along = -s * q[..., 0] + c * q[..., 1]
    middle = c * q[..., 0] + s * q[..., 1] - r1
    return np.where(along < 0.0, to_first, np.where(along > height * c, to_second, middle))


def prism(p: np.ndarray, r: float, n: float, half_height: float) -> np.ndarray:
    """The regular n-gon (vertex on +Y) in XY extruded along Z to |z| <= h: the capped pair."""
    return _capped(regular_polygon(p[..., :2], r, n), np.abs(p[..., 2]) - half_height)


def capped_torus(p: np.ndarray, major: float, minor: float, angle: float) -> np.ndarray:
    """The part of the ring (XZ plane, radius R) within angle of +X, thickened by the minor
    radius: the distance to a planar curve is sqrt(in-plane distance^2 + height^2)."""
    in_plane = _arc_curve_distance(_xy(p[..., 2], p[..., 0]), major, angle)
    return np.hypot(in_plane, p[..., 1]) - minor


def link(p: np.ndarray, half_length: float, major: float, minor: float) -> np.ndarray:
    """A chain link: the stadium curve in the XY plane (two half circles of radius R at
    y = +-le joined by straight sides), thickened by the minor radius. In the plane the distance
    to the stadium curve is | |(x, max(|y| - le, 0))| - R |."""
    y = np.maximum(np.abs(p[..., 1]) - half_length, 0.0)
    return np.hypot(np.hypot(p[..., 0], y) - major, p[..., 2]) - minor


def pyramid(p: np.ndarray, half_base: float, height: float) -> np.ndarray:
    """Square base of half-side b at y = 0, apex (0, h, 0). In the chamber 0 <= z <= x of its
    symmetry group (x -> -x, z -> -z, x <-> z) the boundary is the base's triangle (0, 0, 0),
    (b, 0, 0), (b, 0, b) and the side face's (b, 0, 0), (b, 0, b), (0, h, 0); inside above the base
    and below the side's plane h x + b y = h b."""
    b, h = half_base, height
    x, z = np.abs(p[..., 0]), np.abs(p[..., 2])
    q = np.stack([np.maximum(x, z), p[..., 1], np.minimum(x, z)], axis=-1)
    base = triangle_distance3(q, (0.0, 0.0, 0.0), (b, 0.0, 0.0), (b, 0.0, b))
    side = triangle_distance3(q, (b, 0.0, 0.0), (b, 0.0, b), (0.0, h, 0.0))
    d = np.minimum(base, side)
    inside = (q[..., 1] > 0.0) & (h * q[..., 0] + b * q[..., 1] < h * b)
    return np.where(inside, -d, d)


def solid_angle(p: np.ndarray, r: float, angle: float) -> np.ndarray:
    """The pie (sector of radius r within angle of +Y) revolved about Y: the part of the ball of
    radius r within angle of the +Y axis."""
    return pie(_xy(_rho(p), p[..., 1]), r, angle)


def rhombus3(p: np.ndarray, half_diagonals, half_height: float, r: float) -> np.ndarray:
    """The rhombus (half diagonals along X and Z) inflated by r in the XZ plane, extruded along
    Y to |y| <= h: a convex profile inflated (exact) capped by a slab."""
    return _capped(rhombus(_xy(p[..., 0], p[..., 2]), half_diagonals) - r, np.abs(p[..., 1]) - half_height)


def vertical_capsule(p: np.ndarray, half_height: float, r: float) -> np.ndarray:
    """The segment from (0, -h, 0) to (0, h, 0) inflated by r."""
    q = np.array(p, dtype=np.float64, copy=True)
    q[..., 1] -= np.clip(q[..., 1], -half_height, half_height)
    return _length(q) - r
