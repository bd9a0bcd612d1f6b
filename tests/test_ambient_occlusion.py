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


def _reference_occlusion(field, points, normals, steps=40, lift=1e-4):
    """1 - the cosine-weighted share of the hemisphere above each point hidden within RADIUS."""
    local = _hemisphere()
    helper = np.where(np.abs(normals[:, 1:2]) < 0.9, [[0.0, 1.0, 0.0]], [[1.0, 0.0, 0.0]])
    tangent = _normalize(np.cross(helper, normals))
    bitangent = np.cross(normals, tangent)
    hidden = np.zeros(len(points))
    for direction in local:
        rays = direction[0] * tangent + direction[1] * bitangent + direction[2] * normals
        hidden += _trace(field, points + normals * lift, rays, RADIUS, steps=steps, tolerance=1e-4) < np.inf
    return 1.0 - hidden / len(local)


def _against_reference(text: str, field, steps: int = 40, lift: float = 1e-4) -> tuple[float, float]:
    """Our AO term against hemisphere ray casting on ``field`` (float64), over the hit pixels away
    from silhouettes: the correlation, and the mean error where the reference is open (above
    0.95: where a field that reads short would darken what nothing hides); ``steps`` for the reference's sphere tracing, ``lift`` where its rays start
    above the surface (the field there must read more than its hit tolerance, 1e-4)."""
    result = sdflang.compile(text)
    image = render_result(result, size=(W, H))[..., 0].astype(float) / 255.0
    directions = _primary_rays().reshape(-1, 3)
    origins = np.broadcast_to(np.asarray(EYE, dtype=float), directions.shape)
    t = _trace(field, origins, directions, 20.0, steps=4 * steps)
    hit = np.isfinite(t)
    points = origins[hit] + directions[hit] * t[hit, None]
    e = 1e-5
    normals = _normalize(np.stack([field(points + e * axis) - field(points - e * axis) for axis in np.eye(3)], axis=-1))
    truth = np.full(W * H, np.nan)
    truth[hit] = _reference_occlusion(field, points, normals, steps, lift)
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
    open_error = float(np.abs(ours - reference)[reference > 0.95].mean())
    print(f"mean |AO - reference| {np.abs(ours - reference).mean():.4f}, where the reference is open: {open_error:.4f}")
    return float(np.corrcoef(ours, reference)[0, 1]), open_error


def test_occlusion_of_a_box_in_a_corner_correlates_with_hemisphere_ray_casting():
    scene = sdflang.compile(SCENE).scene
    correlation, open_error = _against_reference(SCENE, lambda p: distance(scene, p))
    print(f"AO correlation with hemisphere ray casting: {correlation:.3f}")
    assert correlation >= 0.9, correlation
    assert open_error < 1 / 255, open_error


TWISTED = SCENE.replace("translate(box(0.15), (-0.3, 0.15, 0.3))", "translate(twist(box(0.15), 3), (-0.3, 0.15, 0.3))")


def test_occlusion_of_a_twisted_box_in_a_corner_correlates_with_hemisphere_ray_casting():
    """The analysis corrects the twist (L about 1.3): the occlusion reads the field as written there.
    The reference traces the field as written divided by 2 (a safe factor above the twist's L), so
    that its rays never step through the twisted box."""
    result = sdflang.compile(TWISTED)
    assert "sceneSDFAsWritten" in result.glsl and "Lipschitz correction" in result.glsl
    scene = result.scene
    correlation, open_error = _against_reference(TWISTED, lambda p: 0.5 * distance(scene, p), steps=120, lift=5e-4)
    print(f"AO correlation with hemisphere ray casting, twisted box: {correlation:.3f}")
    assert correlation >= 0.9, correlation
    # Read through the corrected field, the open places around the twist darken by 1.5-2 grey levels.
    assert open_error < 1 / 255, open_error


def test_no_occlusion_code_unless_asked():
    plain = sdflang.compile("sphere(0.2)").glsl
    assert "occlusion" not in plain
    asked = sdflang.compile("look(ao: on)\nsphere(0.2)").glsl
    assert "float occlusion(vec3 p, vec3 n)" in asked and "* occlusion(p, n)" in asked
    assert sdflang.compile("look(ao: off)\nsphere(0.2)").glsl == sdflang.compile("look(style: modern)\nsphere(0.2)").glsl


def test_a_corrected_field_is_read_as_written_by_the_occlusion_only():
    corrected = sdflang.compile("look(ao: on)\ntwist(box(0.2), 4)").glsl
    assert "float d = sceneSDFAsWritten(p + n * h);" in corrected
    assert corrected.count("sceneSDFAsWritten(") == 2  # its definition and the occlusion's call: nothing marches on it
    assert "sceneSDFAsWritten" not in sdflang.compile("look(ao: on)\nbox(0.2)").glsl
    assert "sceneSDFAsWritten" not in sdflang.compile("twist(box(0.2), 4)").glsl
