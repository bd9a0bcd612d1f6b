"""Pictures checked by facts: silhouettes, shadows and colours against analytic geometry in numpy."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import sdflang
from sdflang.render import render_result
from sdflang.settings import THESIS_FOV

from render_truth import plane_hit, ray_clearance, segment_blocked_by_sphere, sphere_hit, thesis_rays

EXAMPLES = Path(__file__).parent.parent / "examples"
W, H = 160, 120


THESIS = "look(style: thesis)\n"  # these pictures are checked against the thesis's shading (chapter 4)


def render(text: str, size=(W, H), **kwargs) -> np.ndarray:
    return render_result(sdflang.compile(text if "look(" in text else THESIS + text), size=size, **kwargs)


def rgb(pixels: np.ndarray) -> np.ndarray:
    return pixels[..., :3].astype(np.float64) / 255.0


def test_design_card_renders_opaque_with_both_faces_and_background():
    pixels = render((EXAMPLES / "design_card.sdf").read_text(), size=(96, 64))
    assert np.all(pixels[..., 3] == 255)
    assert np.all(pixels[0, 0, :3] == 0)  # background corner
    assert pixels[32, 48, :3].max() > 0  # the box at the centre


def _silhouette_check(image, eye, directions, centre, radius):
    hit = sphere_hit(eye, directions, centre, radius) < np.inf
    # Rays whose closest approach to the centre is within 0.5% of the radius are on the edge.
    oc = np.asarray(centre) - np.asarray(eye)
    along = np.sum(directions * oc, axis=-1)
    closest = np.linalg.norm(oc - directions * along[..., None], axis=-1)
    edge = np.abs(closest - radius) < 0.005 * radius + 0.003 * along
    drawn = image.max(axis=-1) > 0
    assert hit.sum() > 200
    assert np.array_equal(drawn[~edge], hit[~edge])


def test_sphere_silhouette_matches_the_thesis_projection():
    image = rgb(render("sphere(0.2)"))
    eye, directions = thesis_rays(W, H)
    _silhouette_check(image, eye, directions, (0.0, 0.0, 0.0), 0.2)


def test_off_centre_sphere_silhouette_with_default_camera():
    image = rgb(render("translate(sphere(0.15), (0.3, -0.1, 0.5))"))
    eye, directions = thesis_rays(W, H)
    _silhouette_check(image, eye, directions, (0.3, -0.1, 0.5), 0.15)


def test_stated_camera_with_other_eye_and_fov_matches_its_projection():
    fov = 40.0
    image = rgb(render(f"camera(eye: (0, 0, -2), target: (0, 0, 0), fov: {fov})\nsphere(0.3)"))
    focal = 0.5 / np.tan(np.radians(fov) / 2)
    _, directions = thesis_rays(W, H, eye=(0.0, 0.0, -focal))  # the screen at z = 0, eye at -focal
    _silhouette_check(image, (0.0, 0.0, -2.0), directions, (0.0, 0.0, 0.0), 0.3)


def test_stating_the_thesis_camera_changes_nothing():
    default = render("sphere(0.2)")
    stated = render(f"camera(eye: (0, 0, -1), target: (0, 0, 0), fov: {THESIS_FOV!r})\nsphere(0.2)")
    assert np.array_equal(default, stated)


def _phong(points, normals, view, lights, color, ambient, specular, exponent):
    """Chapter 4 written out: ambient + sum of diffuse and specular, clamped, times the colour."""
    intensity = np.full(points.shape[:-1], ambient)
    for kind, vector in lights:
        if kind == "point":
            to_light = np.asarray(vector) - points
            l = to_light / np.linalg.norm(to_light, axis=-1, keepdims=True)
        else:
            l = np.broadcast_to(np.asarray(vector) / np.linalg.norm(vector), points.shape)
        n_dot_l = np.sum(normals * l, axis=-1)
        reflected = 2 * n_dot_l[..., None] * normals - l
        intensity = intensity + np.maximum(n_dot_l, 0.0)
        intensity = intensity + specular * np.maximum(np.sum(reflected * view, axis=-1), 0.0) ** exponent
    return np.clip(intensity, 0.0, 1.0)[..., None] * np.asarray(color)


def test_pixels_at_known_hits_have_colour_times_phong_intensity():
    text = ("material m = material(color: (0.8, 0.5, 0.25), specular: 0.6, shininess: 2)\n"
            "light point(position: (1, 1, -2))\nsphere(0.25) @ m")
    image = rgb(render(text))
    eye, directions = thesis_rays(W, H)
    t = sphere_hit(eye, directions, (0, 0, 0), 0.25)
    inside = t < np.inf
    points = eye + directions * np.where(inside, t, 0)[..., None]
    normals = points / 0.25
    expected = _phong(points, normals, -directions, [("point", (1, 1, -2))], (0.8, 0.5, 0.25), 0.2, 0.6, 4.0)
    # Away from the silhouette (where a pixel's normal is ill-defined) every pixel agrees.
    interior = inside & (np.sum(normals * -directions, axis=-1) > 0.3)
    assert interior.sum() > 1000
    error = np.abs(image[interior] - expected[interior])
    assert error.max() < 3.5 / 255, error.max()
    assert np.all(image[~inside & (np.abs(np.linalg.norm(points, axis=-1)) == 0)] == 0)


def test_default_light_and_ambient_are_the_thesis():
    image = rgb(render("sphere(0.2)"))
    eye, directions = thesis_rays(W, H)
    t = sphere_hit(eye, directions, (0, 0, 0), 0.2)
    inside = t < np.inf
    points = eye + directions * np.where(inside, t, 0)[..., None]
    normals = points / 0.2
    expected = _phong(points, normals, -directions, [("point", (3, 3, 1))], (1, 1, 1), 0.2, 0.0, 8.0)
    interior = inside & (np.sum(normals * -directions, axis=-1) > 0.3)
    assert np.abs(image[interior] - expected[interior]).max() < 3.5 / 255
    # Pixels facing away from the light get the ambient 0.2 exactly.
    dark = interior & (np.sum(normals * (np.array([3, 3, 1]) - points), axis=-1) < -0.05)
    assert dark.sum() > 50
    assert np.allclose(image[dark], 0.2, atol=1.5 / 255)


def test_figure_4_5_shadow_falls_where_the_geometry_puts_it():
    image = rgb(render((EXAMPLES / "fig4_5_shadows.sdf").read_text()))
    eye, directions = thesis_rays(W, H)
    t_plane = plane_hit(eye, directions, (0, 1, 0), -0.3)
    t_sphere = sphere_hit(eye, directions, (0, 0, 0), 0.2)
    # Floor pixels whose rays do not graze the sphere (a grazing ray is a silhouette pixel).
    floor = (t_plane < 10.0) & (t_plane < t_sphere) & (ray_clearance(eye, directions, (0, 0, 0)) > 0.21)
    points = eye + directions * np.where(floor, t_plane, 0)[..., None]
    light = np.array([3.0, 3.0, 1.0])
    shadowed = segment_blocked_by_sphere(points, light, (0, 0, 0), 0.2)
    # Unambiguous pixels: the verdict is the same for a slightly smaller and larger sphere.
    sure = segment_blocked_by_sphere(points, light, (0, 0, 0), 0.19) == segment_blocked_by_sphere(points, light, (0, 0, 0), 0.21)
    umbra = floor & shadowed & sure
    lit = floor & ~shadowed & sure
    assert umbra.sum() > 100 and lit.sum() > 1000
    # In the umbra only the ambient term remains (the directional light grazes the floor).
    assert np.allclose(image[umbra], 0.2, atol=1.5 / 255)
    to_light = light - points
    diffuse = to_light[..., 1] / np.linalg.norm(to_light, axis=-1)
    expected = np.clip(0.2 + diffuse, 0, 1)
    # Far away the march stops up to eps(t) = 0.001 t above the grazed floor: compare the near floor.
    near = lit & (t_plane < 4.0)
    assert np.abs(image[near][:, 0] - expected[near]).max() < 3.5 / 255


def test_soft_shadow_has_umbra_and_penumbra_between_dark_and_lit():
    text = ("light point(position: (3, 3, 1), shadow: soft, softness: 8)\n"
            "union(sphere(0.2), plane((0, 1, 0), -0.3))")
    image = rgb(render(text))[..., 0]
    hard = rgb(render(text.replace("shadow: soft, softness: 8", "shadow: hard")))[..., 0]
    eye, directions = thesis_rays(W, H)
    t_plane = plane_hit(eye, directions, (0, 1, 0), -0.3)
    floor = (t_plane < 10.0) & (ray_clearance(eye, directions, (0, 0, 0)) > 0.21)
    points = eye + directions * np.where(floor, t_plane, 0)[..., None]
    deep = floor & segment_blocked_by_sphere(points, (3, 3, 1), (0, 0, 0), 0.12)
    assert deep.sum() > 20
    assert np.allclose(image[deep], 0.2, atol=2 / 255)  # the umbra's core is ambient only
    assert np.all(np.isfinite(image))
    # Soft shadows only darken: never brighter than the unshadowed light, never below the ambient.
    unshadowed = rgb(render(text.replace(", shadow: soft, softness: 8", "")))[..., 0]
    assert np.all(image[floor] <= unshadowed[floor] + 1.5 / 255)
    assert np.all(image[floor] >= 0.2 - 1.5 / 255)
    penumbra = floor & (image > 0.2 + 0.05) & (image < unshadowed - 0.05)
    assert penumbra.sum() > np.sum(floor & (hard > 0.2 + 0.05) & (hard < unshadowed - 0.05)) + 50


def test_field_view_colours_at_points_of_known_distance():
    width, height = 128, 96
    image = rgb(render("circle(0.3)", size=(width, height)))
    columns = np.arange(width) + 0.5
    rows = np.arange(height)[::-1] + 0.5
    x, y = np.meshgrid((columns - width / 2) / height, (rows - height / 2) / height)
    d = np.hypot(x, y) - 0.3
    band = 0.5 + 0.5 * ((np.abs(d) * 10) % 1.0)
    # Skip pixels next to the white line's edge or a band's jump.
    frac = (np.abs(d) * 10) % 1.0
    clear = (np.abs(np.abs(d) - 0.01) > 0.002) & (frac > 0.02) & (frac < 0.98)
    white = (np.abs(d) < 0.01) & clear
    inside = (d < -0.01) & clear
    outside = (d > 0.01) & clear
    assert white.sum() > 10 and inside.sum() > 500 and outside.sum() > 500
    assert np.allclose(image[white], 1.0, atol=1 / 255)
    assert np.allclose(image[inside][:, 1:], 0.0) and np.allclose(image[outside][:, :2], 0.0)
    assert np.abs(image[inside][:, 0] - band[inside]).max() < 2 / 255
    assert np.abs(image[outside][:, 2] - band[outside]).max() < 2 / 255


def test_time_animates_through_itime():
    text = (EXAMPLES / "animated_box.sdf").read_text()
    assert not np.array_equal(render(text, size=(64, 48), time=0.0), render(text, size=(64, 48), time=0.7))
    still = "rotXZ(box(0.2), 0.5)"
    assert np.array_equal(render(still, size=(64, 48), time=0.0), render(still, size=(64, 48), time=0.7))


def test_orbit_camera_follows_the_mouse_and_starts_at_the_stated_eye():
    text = "camera(eye: (0, 0, -1), orbit: mouse)\nunion(sphere(0.2), translate(box(0.05), (0.3, 0, 0)))"
    still = render(text, size=(64, 48))
    fixed = render(text.replace(", orbit: mouse", ""), size=(64, 48))
    assert np.abs(still.astype(int) - fixed.astype(int)).max() <= 2
    moved = render(text, size=(64, 48), mouse=(50.0, 30.0, 50.0, 30.0))
    assert np.abs(moved.astype(int) - still.astype(int)).max() > 50


def test_normals_stay_finite_and_right_far_from_the_origin():
    # At x = 1e4 a float32 step is ~1e-3: a fixed finite-difference step of 1e-4 gives
    # zero gradients; the step follows the hit's distance and position instead.
    x = 10000.0
    text = (f"camera(eye: ({x}, 0, -3), target: ({x}, 0, 0))\nlight point(position: ({x + 3}, 3, -2))\n"
            f"translate(sphere(1), ({x}, 0, 0))")
    result = sdflang.compile(THESIS + text)
    image = rgb(render_result(result, size=(W, H)))
    step = "max(0.5 * eps, 1e-6 * length(p))"
    assert step in result.glsl
    fixed = rgb(render_result(dataclasses.replace(result, glsl=result.glsl.replace(step, "1e-4")), size=(W, H)))
    focal = 0.5 / np.tan(np.radians(THESIS_FOV) / 2)
    _, directions = thesis_rays(W, H, eye=(0.0, 0.0, -focal))
    eye = np.array([0.0, 0.0, -3.0])  # in the sphere's frame
    t = sphere_hit(eye, directions, (0, 0, 0), 1.0)
    inside = t < np.inf
    points = eye + directions * np.where(inside, t, 0)[..., None]
    expected = _phong(points, points, -directions, [("point", (3, 3, -2))], (1, 1, 1), 0.2, 0.0, 8.0)
    interior = inside & (np.sum(points * -directions, axis=-1) > 0.5)
    assert interior.sum() > 1000
    assert np.abs(image[interior] - expected[interior]).mean() < 2 / 255
    assert np.abs(image[interior] - expected[interior]).max() < 12 / 255
    # The fixed step that NUMERICS.md warns about does fail here: the check can tell.
    assert np.abs(fixed[interior] - expected[interior]).mean() > 20 / 255


def _ellipsoid_hit(origin, directions, radii):
    """Whether each ray meets the ellipsoid with these semi-axes at the origin: the sphere of
    radius 1 in the space divided by the radii (the ray's direction need not stay a unit)."""
    radii = np.asarray(radii, dtype=np.float64)
    o, d = np.asarray(origin) / radii, directions / radii
    a, b, c = np.sum(d * d, axis=-1), np.sum(d * o, axis=-1), np.sum(o * o) - 1.0
    return b * b - a * c, a


@pytest.mark.parametrize("time", [np.arcsin(0.8), np.pi + np.arcsin(0.8)])
def test_a_factor_that_turns_negative_over_time_mirrors_the_shape_and_keeps_it(time):
    """scale(s, (1, sin(time), 1)): at sin(time) = -0.8 the sphere is flattened and mirrored,
    the same ellipsoid as at +0.8 (the distance is d(p / k) * min |k|: with min(k) the field's
    sign turned and nothing was drawn)."""
    image = render("scale(sphere(0.2), (1, sin(time), 1))", time=float(time))
    eye, directions = thesis_rays(W, H)
    disc, a = _ellipsoid_hit(eye, directions, (0.2, 0.16, 0.2))
    drawn = image[..., :3].max(axis=-1) > 0  # the thesis's look: a black background
    clear = np.abs(disc) > 0.02 * a  # away from the silhouette, where the march's tolerance decides
    assert (disc > 0).sum() > 1000
    assert np.array_equal(drawn[clear], (disc > 0)[clear])
