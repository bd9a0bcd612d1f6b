"""look(ao: on) against an independent truth: cosine-weighted hemisphere ray casting on the float64 field."""

from __future__ import annotations

import numpy as np

import sdflang
from sdflang.reference import distance
from sdflang.render import render_result

W, H = 64, 48
EYE, TARGET, FOV = (0.7, 0.75, -0.9), (-0.2, 0.1, 0.25), 60.0
RADIUS = 0.2

# A box in a corner: the floor y = 0, walls at x = -0.5 and z = 0.5, a box 0.05 from each wall.
# Thesis style, ambient 1, no light: each pixel is the occlusion term itself.
SCENE = f"""look(style: thesis, ao: on, ao_radius: {RADIUS})
material 0 = material(color: (1, 1, 1), ambient: 1, diffuse: 0)
light directional(direction: (0, 1, 0), intensity: 0)
camera(eye: {EYE}, target: {TARGET}, fov: {FOV})
union(plane((0, 1, 0)), plane((1, 0, 0), -0.5), plane((0, 0, -1), -0.5), translate(box(0.15), (-0.3, 0.15, 0.3)))
"""


def _normalize(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _primary_rays():
    """Pixel centres (top row first) through a look-at camera: the screen at 0.5 / tan(fov / 2)."""
    forward = _normalize(np.subtract(TARGET, EYE).astype(float))
    right = _normalize(np.cross([0.0, 1.0, 0.0], forward))
    up = np.cross(forward, right)
    x, y = np.meshgrid(np.arange(W) + 0.5, np.arange(H)[::-1] + 0.5)
    u, v = (x - W / 2) / min(W, H), (y - H / 2) / min(W, H)
    focal = 0.5 / np.tan(np.radians(FOV) / 2)
    return _normalize(u[..., None] * right + v[..., None] * up + focal * forward)


def _trace(field, origins, directions, limit, steps=200, tolerance=1e-7):
    """Sphere tracing on the exact float64 field: distance to the first hit, inf beyond ``limit``."""
    t = np.zeros(len(origins))
    done = np.zeros(len(origins), dtype=bool)
    for _ in range(steps):
        d = field(origins + directions * t[:, None])
        done |= d < tolerance
        t = np.where(done, t, t + d)
        if np.all(done | (t > limit)):
            break
    return np.where(done & (t <= limit), t, np.inf)


def _hemisphere(count=64, seed=3):
    """Cosine-weighted directions about +Z, stratified."""
    rng = np.random.default_rng(seed)
    side = int(np.sqrt(count))
    i, j = np.meshgrid(np.arange(side), np.arange(side))
    u1 = ((i + rng.random(i.shape)) / side).ravel()
    u2 = ((j + rng.random(j.shape)) / side).ravel()
    r, phi = np.sqrt(u1), 2 * np.pi * u2
    return np.stack([r * np.cos(phi), r * np.sin(phi), np.sqrt(1 - u1)], axis=-1)


def _reference_occlusion(scene, points, normals):
    """1 - the cosine-weighted share of the hemisphere above each point hidden within RADIUS."""
    field = lambda p: distance(scene, p)
    local = _hemisphere()
    helper = np.where(np.abs(normals[:, 1:2]) < 0.9, [[0.0, 1.0, 0.0]], [[1.0, 0.0, 0.0]])
    tangent = _normalize(np.cross(helper, normals))
    bitangent = np.cross(normals, tangent)
    hidden = np.zeros(len(points))
    for direction in local:
        rays = direction[0] * tangent + direction[1] * bitangent + direction[2] * normals
        hidden += _trace(field, points + normals * 1e-4, rays, RADIUS, steps=40, tolerance=1e-4) < np.inf
    return 1.0 - hidden / len(local)


def test_occlusion_of_a_box_in_a_corner_correlates_with_hemisphere_ray_casting():
    result = sdflang.compile(SCENE)
    scene = result.scene
    image = render_result(result, size=(W, H))[..., 0].astype(float) / 255.0
    directions = _primary_rays().reshape(-1, 3)
    origins = np.broadcast_to(np.asarray(EYE, dtype=float), directions.shape)
    t = _trace(lambda p: distance(scene, p), origins, directions, 20.0)
    hit = np.isfinite(t)
    points = origins[hit] + directions[hit] * t[hit, None]
    e = 1e-5
    normals = _normalize(np.stack([distance(scene, points + e * axis) - distance(scene, points - e * axis)
                                   for axis in np.eye(3)], axis=-1))
    truth = np.full(W * H, np.nan)
    truth[hit] = _reference_occlusion(scene, points, normals)
    # Pixels next to a depth jump (silhouettes) are left out: there one pixel's ray can hit either side.
    depth = np.where(hit, t, 100.0).reshape(H, W)
    jump = np.zeros((H, W), dtype=bool)
    jump[:, 1:] |= np.abs(np.diff(depth, axis=1)) > 0.05
    jump[:, :-1] |= np.abs(np.diff(depth, axis=1)) > 0.05
    jump[1:, :] |= np.abs(np.diff(depth, axis=0)) > 0.05
    jump[:-1, :] |= np.abs(np.diff(depth, axis=0)) > 0.05
    usable = hit & ~jump.ravel()
    assert usable.sum() > 1500
    ours, reference = image.ravel()[usable], truth[usable]
    assert reference.min() < 0.6 and reference.max() > 0.99  # the scene has open and occluded places
    correlation = np.corrcoef(ours, reference)[0, 1]
    print(f"AO correlation with hemisphere ray casting: {correlation:.3f} over {usable.sum()} pixels")
    assert correlation >= 0.9, correlation


def test_no_occlusion_code_unless_asked():
    plain = sdflang.compile("sphere(0.2)").glsl
    assert "occlusion" not in plain
    asked = sdflang.compile("look(ao: on)\nsphere(0.2)").glsl
    assert "float occlusion(vec3 p, vec3 n)" in asked and "* occlusion(p, n)" in asked
    assert sdflang.compile("look(ao: off)\nsphere(0.2)").glsl == sdflang.compile("look(style: modern)\nsphere(0.2)").glsl


def test_a_corrected_field_measures_its_slope_before_reading_occlusion():
    corrected = sdflang.compile("look(ao: on)\ntwist(box(0.2), 4)").glsl
    assert "float slope = clamp(" in corrected
    assert "slope" not in sdflang.compile("look(ao: on)\nbox(0.2)").glsl
