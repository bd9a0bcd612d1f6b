"""Independent truth for picture tests: the thesis's camera and analytic ray casting in numpy.

Nothing here comes from sdflang's generator: rays follow the camera model of the
thesis (eye (0, 0, -1), screen z = 0, uv scaled by the shorter side), surfaces are
intersected analytically, and lighting is Phong written out from chapter 4.
"""

from __future__ import annotations

import numpy as np


def thesis_rays(width: int, height: int, eye=(0.0, 0.0, -1.0)):
    """(eye, directions (H, W, 3)) for pixel centres, top row first."""
    columns = np.arange(width) + 0.5
    rows = np.arange(height)[::-1] + 0.5  # image row 0 is the top: fragCoord.y = height - 0.5
    x, y = np.meshgrid(columns, rows)
    scale = min(width, height)
    uv = np.stack([(x - width / 2) / scale, (y - height / 2) / scale], axis=-1)
    eye = np.asarray(eye, dtype=np.float64)
    target = np.concatenate([uv, np.zeros(uv.shape[:-1] + (1,))], axis=-1)
    directions = target - eye
    return eye, directions / np.linalg.norm(directions, axis=-1, keepdims=True)


def sphere_hit(origin, directions, centre, radius):
    """Distance along each ray to the sphere, inf for a miss."""
    oc = np.asarray(origin) - np.asarray(centre)
    b = np.sum(directions * oc, axis=-1)
    c = np.sum(oc * oc, axis=-1) - radius * radius
    disc = b * b - c
    t = -b - np.sqrt(np.maximum(disc, 0.0))
    return np.where((disc >= 0) & (t > 0), t, np.inf)


def plane_hit(origin, directions, normal, offset):
    """Distance to the plane dot(p, normal) = offset along each ray (from outside), inf for a miss."""
    normal = np.asarray(normal, dtype=np.float64)
    denom = np.sum(directions * normal, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (offset - np.sum(np.asarray(origin) * normal, axis=-1)) / denom
    return np.where((denom < 0) & (t > 0), t, np.inf)


def segment_blocked_by_sphere(points, light, centre, radius):
    """Whether the segment from each point to the light passes through the sphere."""
    to_light = np.asarray(light) - points
    length = np.linalg.norm(to_light, axis=-1)
    directions = to_light / length[..., None]
    t = sphere_hit(points, directions, centre, radius)
    return t < length


def ray_clearance(origin, directions, centre):
    """Closest approach of each ray (from origin, forwards) to ``centre``."""
    oc = np.asarray(centre, dtype=np.float64) - np.asarray(origin, dtype=np.float64)
    along = np.maximum(np.sum(directions * oc, axis=-1), 0.0)
    return np.linalg.norm(oc - directions * along[..., None], axis=-1)
