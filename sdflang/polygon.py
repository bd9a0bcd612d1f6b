"""``polygon(points...)``: the exact signed distance to a polygon given by its vertices, in order.

The polygon is the closed chain v1 v2 ... vN v1, in either orientation, convex or not; a chain
that crosses itself is filled by the even-odd rule. Its distance is derived from two facts:

* |d(p)| is the distance from p to the nearest point of the boundary, which is the union of
  the N edges: the minimum over the edges of the distance to a segment (the point minus the
  edge at its clamped projection parameter);
* p is inside where a ray from p crosses the boundary an odd number of times (the crossing
  number). The ray runs towards +x: edge a -> b crosses it where it straddles p's height,
  ``a.y <= p.y < b.y`` (going up) or ``b.y <= p.y < a.y`` (going down), half-open so that a
  vertex at p's height counts once, and where the crossing's x lies beyond p.x. With
  e = b - a and w = p - a the crossing is at x = a.x + (p.y - a.y) e.x / e.y, beyond p.x when
  w.y e.x / e.y - w.x > 0: for an upward edge (e.y > 0) when e.x w.y - e.y w.x > 0, for a
  downward one when it is < 0. No division, so horizontal edges need no special case.

Every point of an edge separates a region of odd crossing parity from one of even parity
(even where the chain crosses itself), so the sign flips exactly across the boundary and
the field is the exact signed distance (1-Lipschitz). In the IR the points are one vector of
their coordinates, x1, y1, x2, y2, ... (``points``); :func:`prepare` adds them as the
vectors v1 ... vN that the GLSL helper and the reference take, one helper per vertex count.
"""

from __future__ import annotations

import numpy as np

from .expr import Vec

MINIMUM_POINTS = 3


def vertex_names(count: int) -> tuple[str, ...]:
    return tuple(f"v{i}" for i in range(1, count + 1))


def flatten(points: list[Vec]) -> Vec:
    """The points (vec2 each) as one vector of their coordinates, x1, y1, x2, y2, ..."""
    return Vec(tuple(item for point in points for item in point.items))


def vertices(points: Vec) -> list[Vec]:
    """The points of a flattened vector, each a vec2."""
    items = points.items
    return [Vec(items[i:i + 2]) for i in range(0, len(items), 2)]


def prepare(args: dict) -> dict:
    return {**args, **dict(zip(vertex_names(len(args["points"].items) // 2), vertices(args["points"])))}


def glsl_source(count: int) -> str:
    parameters = ", ".join(f"vec2 {name}" for name in vertex_names(count))
    listed = ", ".join(vertex_names(count))
    return f"""// Polygon with {count} vertices in order, either orientation, convex or not (a chain that crosses
// itself: the even-odd rule). Exact: the distance to the nearest edge, negative where a ray from
// p towards +x crosses the edges an odd number of times (edge a -> b straddling p.y, p left of it).
float sdPolygon{count}(vec2 p, {parameters}) {{
    vec2 v[{count}] = vec2[{count}]({listed});
    float nearest = dot(p - v1, p - v1);
    bool inside = false;
    for (int i = 0; i < {count}; i++) {{
        vec2 a = v[i], b = v[(i + 1) % {count}];
        vec2 e = b - a, w = p - a;
        vec2 off = w - e * segmentParameter(w, e);
        nearest = min(nearest, dot(off, off));
        float side = e.x * w.y - e.y * w.x;
        bool up = a.y <= p.y && p.y < b.y, down = b.y <= p.y && p.y < a.y;
        if ((up && side > 0.0) || (down && side < 0.0)) inside = !inside;
    }}
    return inside ? -sqrt(nearest) : sqrt(nearest);
}}"""


def distance(p: np.ndarray, corners) -> np.ndarray:
    """The float64 signed distance at points p (..., 2) to the polygon with vertices ``corners`` (N, 2)."""
    corners = np.asarray(corners, dtype=np.float64)
    p = np.asarray(p, dtype=np.float64)
    nearest = np.full(p.shape[:-1], np.inf)
    inside = np.zeros(p.shape[:-1], dtype=bool)
    for a, b in zip(corners, np.roll(corners, -1, axis=0)):
        e = b - a
        w = p - a
        t = np.clip((w @ e) / max(float(e @ e), 1e-30), 0.0, 1.0)
        off = w - t[..., None] * e
        nearest = np.minimum(nearest, np.sum(off * off, axis=-1))
        side = e[0] * w[..., 1] - e[1] * w[..., 0]
        up = (a[1] <= p[..., 1]) & (p[..., 1] < b[1])
        down = (b[1] <= p[..., 1]) & (p[..., 1] < a[1])
        inside ^= (up & (side > 0)) | (down & (side < 0))
    return np.where(inside, -1.0, 1.0) * np.sqrt(nearest)


def reference(p: np.ndarray, **named) -> np.ndarray:
    """:func:`distance` with the vertices as the prepared arguments v1 ... vN."""
    return distance(p, [named[name] for name in vertex_names(len(named))])
