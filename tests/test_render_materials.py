"""Materials and textures checked by facts: colours at known hits, texels at known texture coordinates."""

import numpy as np
import pytest

import sdflang
from sdflang.render import default_texture, render_result

from render_truth import sphere_hit, thesis_rays

W, H = 160, 120


THESIS = "look(style: thesis)\n"  # these pictures are checked against the thesis's shading (chapter 4)


def render(text: str, size=(W, H), **kwargs) -> np.ndarray:
    return render_result(sdflang.compile(text if "look(" in text else THESIS + text), size=size, **kwargs)[..., :3].astype(np.float64) / 255.0


def _wall_points(width=W, height=H):
    """Hit points on the wall z = 0 seen by the thesis camera: (uv, 0)."""
    eye, directions = thesis_rays(width, height)
    t = -eye[2] / directions[..., 2]
    return eye + directions * t[..., None]


def _texel(image, u, v):
    """Texel of an image (top row first) at texture coordinates (u, v), wrapped; and its distance to a cell edge."""
    size = image.shape[0]
    column = np.floor((u % 1.0) * size).astype(int)
    row_from_bottom = np.floor((v % 1.0) * size).astype(int)
    return image[size - 1 - row_from_bottom, column].astype(np.float64) / 255.0


def _clear_of_cell_edges(u, v, cell: float, margin: float):
    fu, fv = (u % cell) / cell, (v % cell) / cell
    return (fu > margin) & (fu < 1 - margin) & (fv > margin) & (fv < 1 - margin)


def test_planar_texture_shows_the_default_texture_at_the_hit_coordinates():
    text = ("material wall = material(texture: iChannel0, projection: planar, scale: 2)\n"
            "light directional(direction: (0, 0, -1))\nplane((0, 0, -1)) @ wall")
    image = render(text)
    p = _wall_points()
    u, v = p[..., 0] * 2, p[..., 1] * 2
    clear = _clear_of_cell_edges(u, v, 1 / 8, 0.1)
    expected = _texel(default_texture(0), u, v)
    assert clear.sum() > 5000
    assert np.abs(image[clear] - expected[clear]).max() < 2 / 255
    # Both colours of the checkerboard are on screen, in the right places.
    assert len({tuple(c) for c in np.round(expected[clear] * 255).astype(int)}) == 2


def test_spherical_projection_is_the_thesis_formula():
    text = "material globe = material(texture: iChannel0, projection: spherical, ambient: 1, diffuse: 0)\nsphere(0.3) @ globe"
    image = render(text)
    eye, directions = thesis_rays(W, H)
    t = sphere_hit(eye, directions, (0, 0, 0), 0.3)
    inside = t < np.inf
    n = (eye + directions * np.where(inside, t, 0)[..., None]) / 0.3
    u = np.arctan2(n[..., 0], n[..., 2]) / (2 * np.pi) + 0.5
    v = n[..., 1] * 0.5 + 0.5
    facing = inside & (np.sum(n * -directions, axis=-1) > 0.4)
    clear = facing & _clear_of_cell_edges(u, v, 1 / 8, 0.15)
    assert clear.sum() > 1000
    expected = _texel(default_texture(0), u, v)
    assert np.abs(image[clear] - expected[clear]).max() < 2 / 255


def test_blend_of_two_textures_through_a_shaped_mask():
    red = np.zeros((64, 64, 3), np.uint8)
    red[..., 0] = 255
    blue = np.zeros((64, 64, 3), np.uint8)
    blue[..., 2] = 255
    ramp = np.repeat(np.repeat(np.arange(256, dtype=np.uint8)[None, :], 256, axis=0)[..., None], 3, axis=2)
    text = ("material wall = material(texture: iChannel0, projection: planar, blend: (iChannel1, iChannel2, 2), "
            "ambient: 1, diffuse: 0)\nplane((0, 0, -1)) @ wall")
    image = render(text, channels=[red, blue, ramp])
    p = _wall_points()
    u = p[..., 0] % 1.0
    # Linear filtering of the ramp: texel j (centre (j + 0.5)/256) holds j/255.
    mask = np.clip((u * 256 - 0.5) / 255, 0, 1)
    away_from_wrap = (u > 0.01) & (u < 0.99)
    shaped = mask ** 2
    assert np.abs(image[away_from_wrap][:, 2] - shaped[away_from_wrap]).max() < 3 / 255
    assert np.abs(image[away_from_wrap][:, 0] - (1 - shaped[away_from_wrap])).max() < 3 / 255
    assert np.all(image[..., 1] < 1.5 / 255)


def _facing_part_of_sphere(eye, directions, centre, radius):
    """The analytic hit points and normals of the rays that meet the sphere, and the pixels where
    it faces the eye (at grazing angles the march stops up to eps before the surface, along the ray)."""
    t = sphere_hit(eye, directions, centre, radius)
    inside = t < np.inf
    points = eye + directions * np.where(inside, t, 0)[..., None]
    n = (points - np.asarray(centre)) / radius
    interior = inside & (np.sum(n * -directions, axis=-1) > 0.5)
    assert interior.sum() > 300
    return points, n, interior


def test_each_material_id_gets_its_colour_and_coefficients():
    text = ("material 1 = material(color: (0.9, 0.3, 0.1), ambient: 1, diffuse: 0)\n"
            "union(translate(sphere(0.15), (-0.25, 0, 0)) @ id 1, translate(sphere(0.15), (0.25, 0, 0)) @ id 2)")
    image = render(text)
    eye, directions = thesis_rays(W, H)
    for centre, check in (((-0.25, 0, 0), "flat"), ((0.25, 0, 0), "palette")):
        points, n, interior = _facing_part_of_sphere(eye, directions, centre, 0.15)
        if check == "flat":
            assert np.abs(image[interior] - (0.9, 0.3, 0.1)).max() < 1.5 / 255
        else:
            to_light = np.array([3.0, 3.0, 1.0]) - points
            l = to_light / np.linalg.norm(to_light, axis=-1, keepdims=True)
            intensity = np.clip(0.2 + np.maximum(np.sum(n * l, axis=-1), 0), 0, 1)
            expected = intensity[..., None] * np.array([0.2, 0.4, 0.9])  # the palette's colour of id 2
            assert np.abs(image[interior] - expected[interior]).max() < 3.5 / 255


def test_light_colour_intensity_and_attenuation_scale_the_diffuse_term():
    text = ("material m = material(ambient: 0)\n"
            "light point(position: (0, 0, -2), color: (1, 0.5, 0.25), intensity: 0.8, attenuation: (1, 0, 1))\n"
            "sphere(0.3) @ m")
    image = render(text)
    eye, directions = thesis_rays(W, H)
    t = sphere_hit(eye, directions, (0, 0, 0), 0.3)
    inside = t < np.inf
    points = eye + directions * np.where(inside, t, 0)[..., None]
    n = points / 0.3
    to_light = np.array([0.0, 0.0, -2.0]) - points
    dist = np.linalg.norm(to_light, axis=-1)
    diffuse = np.maximum(np.sum(n * to_light, axis=-1) / dist, 0)
    expected = np.clip(np.array([1, 0.5, 0.25]) * 0.8 * (diffuse / (1 + dist * dist))[..., None], 0, 1)
    interior = inside & (np.sum(n * -directions, axis=-1) > 0.3)
    assert np.abs(image[interior] - expected[interior]).max() < 3.5 / 255


def test_triplanar_projection_on_a_face_towards_the_eye_reads_the_xy_plane():
    text = ("material cube = material(texture: iChannel1, projection: triplanar, ambient: 1, diffuse: 0)\n"
            "box(0.3) @ cube")
    image = render(text)
    eye, directions = thesis_rays(W, H)
    t = (-0.3 - eye[2]) / directions[..., 2]
    p = eye + directions * t[..., None]
    face = (np.abs(p[..., 0]) < 0.28) & (np.abs(p[..., 1]) < 0.28)  # the front face z = -0.3, edges left out
    clear = face & _clear_of_cell_edges(p[..., 0], p[..., 1], 1 / 4, 0.1)
    assert clear.sum() > 1000
    expected = _texel(default_texture(1), p[..., 0], p[..., 1])
    assert np.abs(image[clear] - expected[clear]).max() < 2 / 255


def test_an_untagged_part_keeps_the_default_white_beside_a_named_material():
    # A named material once took id 0, the id of untagged parts, and painted them too
    # (examples/orbit_camera.sdf's box had its floor's colour).
    text = ("material ruby = material(color: (0.8, 0.1, 0.1), ambient: 1, diffuse: 0)\n"
            "union(translate(sphere(0.15), (-0.25, 0, 0)) @ ruby, translate(sphere(0.15), (0.25, 0, 0)))")
    image = render(text)
    eye, directions = thesis_rays(W, H)
    for centre, colour in (((-0.25, 0, 0), (0.8, 0.1, 0.1)), ((0.25, 0, 0), None)):
        points, n, interior = _facing_part_of_sphere(eye, directions, centre, 0.15)
        if colour is not None:
            assert np.abs(image[interior] - colour).max() < 1.5 / 255
        else:  # the thesis's Phong on the palette's white (id 0): grey, never ruby's red
            to_light = np.array([3.0, 3.0, 1.0]) - points
            l = to_light / np.linalg.norm(to_light, axis=-1, keepdims=True)
            intensity = np.clip(0.2 + np.maximum(np.sum(n * l, axis=-1), 0), 0, 1)
            assert np.abs(image[interior] - intensity[interior][..., None]).max() < 3.5 / 255
