"""Per thesis figure, the fact the figure shows, checked against an independent truth.

The thesis draws its 2D figures in a field view (section 5.1): red where the distance is
negative, blue where it is positive, white where |d| < 0.01. Each 2D check samples the
compiled scene at the centres of the pixels of a small picture, with the thesis's
camera model uv = (fragCoord - resolution / 2) / min(resolution), and compares the
class of every pixel with the figure's geometry computed here from first principles
(polygon and disc tests, reflections done with complex numbers, brute-force distances
to densely sampled curves). Pixels closer than a margin to the truth's boundary are not
judged.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np
import pytest

import sdflang
from sdflang import gl
from sdflang.compiler import generate_sdf

from project_scripts import load_script

THESIS = Path(__file__).parent.parent / "examples" / "thesis"
SIZE = (96, 72)
MARGIN = 0.02
ON_CURVE = 0.01  # the field view's white band: |d| < 0.01


def pixel_uvs(size: tuple[int, int]) -> np.ndarray:
    """(H, W, 2): the thesis's uv at each pixel's centre, top row first (as images are stored)."""
    width, height = size
    columns = np.arange(width) + 0.5
    rows = height - 1 - np.arange(height) + 0.5  # fragCoord.y counts from the bottom
    x, y = np.meshgrid(columns, rows)
    scale = min(width, height)
    return np.stack([(x - width / 2) / scale, (y - height / 2) / scale], axis=-1)


def field_at_pixels(name: str, size=SIZE) -> tuple[np.ndarray, np.ndarray]:
    """The compiled scene's distance at every pixel centre, on real GL, and the uv grid."""
    path = THESIS / name
    result = sdflang.compile(path.read_text(), target="sdf", filename=path.name)
    assert result.scene.dim == 2
    uv = pixel_uvs(size)
    values = gl.evaluate_points(result.glsl, "sceneSDF(q.xy)", uv.reshape(-1, 2))
    return values.reshape(uv.shape[:2]), uv


def robust(truth, uv: np.ndarray, margin: float = MARGIN) -> np.ndarray:
    """Where ``truth`` is the same at uv and at every point ``margin`` away (16 directions)."""
    centre = truth(uv)
    same = np.ones(centre.shape, dtype=bool)
    for angle in np.linspace(0.0, 2 * math.pi, 16, endpoint=False):
        offset = margin * np.array([math.cos(angle), math.sin(angle)])
        same &= truth(uv + offset) == centre
    return same


def field_view(name: str, size=SIZE) -> np.ndarray:
    """The rendered field view's class per pixel: 1 red (inside), -1 blue (outside), 0 white, 9 other."""
    from sdflang.render import render_result

    path = THESIS / name
    pixels = render_result(sdflang.compile(path.read_text(), filename=path.name), size=size)[..., :3].astype(int)
    r, g, b = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    classes = np.full(r.shape, 9)
    classes[(r >= 127) & (g == 0) & (b == 0)] = 1
    classes[(b >= 127) & (r == 0) & (g == 0)] = -1
    classes[(r == 255) & (g == 255) & (b == 255)] = 0
    return classes


def check_region(name: str, inside) -> None:
    """Negative exactly where ``inside`` holds, away from the boundary: in the compiled field
    and in the rendered field view (red there, blue elsewhere)."""
    field, uv = field_at_pixels(name)
    sure = robust(inside, uv)
    expected = inside(uv)
    assert sure.sum() > 0.8 * sure.size
    assert np.all((field < 0)[sure] == expected[sure])
    assert expected[sure].any() and (~expected[sure]).any()
    classes = field_view(name)
    assert np.all(classes[sure & expected] == 1) and np.all(classes[sure & ~expected] == -1)


# --- independent geometry ------------------------------------------------------------------

def disc(centre, r):
    return lambda p: np.hypot(p[..., 0] - centre[0], p[..., 1] - centre[1]) < r


def diamond(r):
    """The square of half-size r/sqrt(2) turned by 45 degrees: the L1 ball of radius r."""
    return lambda p: np.abs(p[..., 0]) + np.abs(p[..., 1]) < r


def distance_to_polyline(p: np.ndarray, a, b, samples: int = 4001) -> np.ndarray:
    """Brute force: the distance from p to the segment a-b sampled at many points."""
    t = np.linspace(0.0, 1.0, samples)
    points = np.asarray(a)[None, :] + t[:, None] * (np.asarray(b) - np.asarray(a))[None, :]
    flat = p.reshape(-1, 2)
    best = np.full(len(flat), np.inf)
    for chunk in range(0, len(points), 500):
        block = points[chunk:chunk + 500]
        d = np.hypot(flat[:, None, 0] - block[None, :, 0], flat[:, None, 1] - block[None, :, 1]).min(axis=1)
        best = np.minimum(best, d)
    return best.reshape(p.shape[:-1])


def reflect_across_line(z: complex, a: complex, b: complex) -> complex:
    """Reflection of z across the line through a and b, with complex conjugation."""
    u = (b - a) / abs(b - a)
    return a + u * u * (z - a).conjugate()


SQRT2 = math.sqrt(2.0)


# --- chapter 5, 2D ---------------------------------------------------------------------------

def test_fig05_01_circle_is_negative_exactly_inside_radius_0_3():
    check_region("fig05_01_circle.sdf", disc((0, 0), 0.3))


def test_fig05_03_rectangle_is_negative_inside_half_size_0_4_by_0_2():
    check_region("fig05_03_rectangle.sdf", lambda p: (np.abs(p[..., 0]) < 0.4) & (np.abs(p[..., 1]) < 0.2))


def test_fig05_05_line_is_unsigned_and_zero_along_the_line():
    field, uv = field_at_pixels("fig05_05_line.sdf")
    a, b = np.array([0.2, 0.2]), np.array([0.0, 0.1])
    direction = b - a
    # distance to the infinite line by the cross product (not by projection)
    true = np.abs(direction[0] * (uv[..., 1] - a[1]) - direction[1] * (uv[..., 0] - a[0])) / np.hypot(*direction)
    assert np.all(field > -1e-6)
    assert np.allclose(field, true, atol=1e-4)
    assert np.all(np.abs(field[true < 0.003]) < ON_CURVE)
    assert (true < 0.003).sum() > 20  # the line crosses the whole picture
    classes = field_view("fig05_05_line.sdf")
    assert np.all(classes[true < 0.006] == 0) and np.all(classes[true > 0.015] == -1)  # white on it, no red


def test_fig05_06_segment_distance_is_the_distance_to_the_segment():
    field, uv = field_at_pixels("fig05_06_segment.sdf")
    true = distance_to_polyline(uv, (-0.2, -0.2), (0.3, 0.4))
    assert np.allclose(field, true, atol=2e-3)  # brute force sampled every 0.0002
    # beyond the end b the distance is the distance to b (the clamp the text's formula lacks)
    beyond = np.array([[0.3, 0.4]]) + np.array([[0.3, 0.4]]) / 0.5 * 0.2
    result = sdflang.compile((THESIS / "fig05_06_segment.sdf").read_text(), target="sdf")
    assert abs(gl.evaluate_points(result.glsl, "sceneSDF(q.xy)", beyond)[0] - 0.2) < 1e-5


def test_fig05_07_translated_circle_is_centred_at_0_1_0_2():
    check_region("fig05_07_translation.sdf", disc((0.1, 0.2), 0.3))


def test_fig05_08_rotated_square_is_a_diamond_with_corners_on_the_axes():
    check_region("fig05_08_rotation.sdf", diamond(0.3 * SQRT2))


def test_fig05_09_mirrored_segment_lies_at_the_reflected_endpoints():
    field, uv = field_at_pixels("fig05_09_mirror.sdf")
    a, b = complex(0.2, 0.2), complex(0.0, 0.1)
    ends = [reflect_across_line(z, a, b) for z in (complex(-0.2, -0.2), complex(0.3, 0.4))]
    true = distance_to_polyline(uv, (ends[0].real, ends[0].imag), (ends[1].real, ends[1].imag))
    assert np.allclose(field, true, atol=2e-3)
    original = distance_to_polyline(uv, (-0.2, -0.2), (0.3, 0.4))
    assert np.abs(field - original).max() > 0.1  # it is not the unreflected segment


def test_fig05_10_union_is_negative_inside_either_shape():
    square, circle = diamond(0.3 * SQRT2), disc((0.4, 0.15), 0.3)
    check_region("fig05_10_union.sdf", lambda p: square(p) | circle(p))


def test_fig05_11_intersection_is_negative_inside_both_shapes():
    square, circle = diamond(0.3 * SQRT2), disc((0.4, 0.15), 0.3)
    check_region("fig05_11_intersection.sdf", lambda p: square(p) & circle(p))


def test_fig05_12_inverted_circle_is_positive_inside_the_circle():
    check_region("fig05_12_inversion.sdf", lambda p: ~disc((0, 0), 0.3)(p))


def test_fig05_13_subtraction_is_negative_inside_the_square_outside_the_circle():
    square, circle = diamond(0.3 * SQRT2), disc((0.4, 0.15), 0.3)
    check_region("fig05_13_subtraction.sdf", lambda p: square(p) & ~circle(p))


def test_fig05_14_scaled_subtraction_is_the_figure_halved_and_still_a_distance():
    square, circle = diamond(0.15 * SQRT2), disc((0.2, 0.075), 0.15)
    check_region("fig05_14_scale.sdf", lambda p: square(p) & ~circle(p))
    # outside, left of the diamond, the nearest boundary is the diamond's left edges:
    # the corrected scale keeps the Euclidean distance to them
    field, uv = field_at_pixels("fig05_14_scale.sdf")
    corner = 0.15 * SQRT2
    left = distance_to_polyline(uv, (-corner, 0.0), (0.0, corner))
    left = np.minimum(left, distance_to_polyline(uv, (-corner, 0.0), (0.0, -corner)))
    region = (uv[..., 0] < -0.25) & (np.abs(uv[..., 1]) < 0.2)
    assert region.sum() > 20
    assert np.allclose(field[region], left[region], atol=2e-3)


def test_fig05_15_deformation_is_red_where_the_warped_point_is_in_the_circle():
    def warped_inside(p):
        gx, gy = p[..., 0] * np.cos(np.pi * p[..., 1]), p[..., 1] * np.sin(np.pi * p[..., 1])
        return np.hypot(gx, gy) < 0.1
    check_region("fig05_15_deformation.sdf", warped_inside)
    # the picture shows the raw field's bands, not only the white line
    classes = field_view("fig05_15_deformation.sdf")
    assert (classes == -1).mean() > 0.8


def test_fig05_15_deformation_is_not_a_distance():
    field, uv = field_at_pixels("fig05_15_deformation.sdf", size=(192, 144))
    # the zero set, found independently: points of the picture where |g(p)| is within
    # 0.002 of the radius 0.1, g(x, y) = (x cos(pi y), y sin(pi y))
    fine = pixel_uvs((960, 720)).reshape(-1, 2)
    g = np.stack([fine[:, 0] * np.cos(np.pi * fine[:, 1]), fine[:, 1] * np.sin(np.pi * fine[:, 1])], axis=-1)
    curve = fine[np.abs(np.hypot(g[:, 0], g[:, 1]) - 0.1) < 0.002]
    assert len(curve) > 50
    probes = np.array([[0.0, 0.45], [0.0, -0.45], [0.4, 0.0]])
    true = np.hypot(probes[:, None, 0] - curve[None, :, 0], probes[:, None, 1] - curve[None, :, 1]).min(axis=1)
    result = sdflang.compile((THESIS / "fig05_15_deformation.sdf").read_text(), target="sdf")
    raw = generate_sdf(result.scene, result.analysis, policy="global")  # without the local correction
    values = gl.evaluate_points(raw, "sceneSDF(q.xy)", probes)
    # above and below the shape the field overestimates the distance: not exact
    assert values[0] > true[0] + 0.03 and values[1] > true[1] + 0.03
    # the analysis's local correction makes it a bound
    corrected = gl.evaluate_points(result.glsl, "sceneSDF(q.xy)", probes)
    assert np.all(np.abs(corrected) <= true + 0.002)
    # inside is where |g(p)| < 0.1, a region taller than it is wide
    inside = field < 0
    assert inside.any()
    heights = np.abs(uv[..., 1][inside]).max()
    widths = np.abs(uv[..., 0][inside]).max()
    assert heights > widths


# --- 3D figures: pictures against brute-force ray casting ---------------------------------------
#
# The truth for a 3D figure is its solid written out from the thesis's definitions
# (inside tests in numpy), intersected with the thesis's camera rays by sampling each ray
# densely (every 0.004 along it, then bisected): the first sample inside is the first hit. A pixel is
# judged only where the verdict is the same for rays through four points 0.35 pixel
# around its centre (pixels on a silhouette are not). The marcher's answer comes from the
# shader's depth debug view (distance along the ray, hit flag) or from the colour.

from render_truth import plane_hit, segment_blocked_by_sphere, sphere_hit, thesis_rays  # noqa: E402

from sdflang.render import render_result  # noqa: E402

W3, H3 = 80, 60
T_NEAR, T_FAR, T_STEP = 0.4, 1.8, 0.004
SUBPIXEL = 0.35


def rays(size=(W3, H3), offset=(0.0, 0.0)):
    """The thesis's rays through pixel centres shifted by ``offset`` pixels (x right, y up)."""
    width, height = size
    eye, directions = thesis_rays(width, height)
    scale = min(width, height)
    target = directions / directions[..., 2:3]  # the point on the screen z = 0, seen from z = -1
    target = target + np.array([offset[0] / scale, offset[1] / scale, 0.0])
    shifted = target / np.linalg.norm(target, axis=-1, keepdims=True)
    return eye, shifted


def first_hit(inside, eye, directions) -> np.ndarray:
    """Distance along each ray to the solid: the first of samples every T_STEP that is inside,
    refined by bisection against the sample before it; inf where no sample is inside."""
    ts = np.arange(T_NEAR, T_FAR, T_STEP)
    flat = directions.reshape(-1, 3)
    result = np.full(len(flat), np.inf)
    for start in range(0, len(flat), 512):
        block = flat[start:start + 512]
        points = eye[None, None, :] + block[:, None, :] * ts[None, :, None]
        hit = inside(points)
        rows = np.nonzero(hit.any(axis=1))[0]
        first = np.argmax(hit[rows], axis=1)
        low, high = ts[np.maximum(first - 1, 0)], ts[first]
        for _ in range(10):
            middle = 0.5 * (low + high)
            inner = inside(eye + block[rows] * middle[:, None])
            high, low = np.where(inner, middle, high), np.where(inner, low, middle)
        result[start + rows] = high
    return result.reshape(directions.shape[:-1])


def truth_hits(inside, size=(W3, H3)):
    """(hit, t, sure): the brute-force verdict per pixel and where it is unambiguous."""
    eye, directions = rays(size)
    t = first_hit(inside, eye, directions)
    hit = t < np.inf
    sure = np.ones(hit.shape, dtype=bool)
    for offset in ((SUBPIXEL, 0), (-SUBPIXEL, 0), (0, SUBPIXEL), (0, -SUBPIXEL)):
        other = first_hit(inside, *rays(size, offset))
        sure &= (other < np.inf) == hit
        jump = np.full(t.shape, np.inf)
        np.subtract(other, t, out=jump, where=hit & (other < np.inf))
        sure &= ~hit | (np.abs(jump) < 0.02)  # no depth jump inside the pixel either
    return hit, t, sure


def depth_view(name: str, size=(W3, H3), text: str | None = None):
    """(hit, t) of the marcher at each pixel, from the shader's raw depth view."""
    path = THESIS / name
    result = sdflang.compile(text if text is not None else path.read_text(), filename=path.name, view="depth")
    values = render_result(result, size=size, raw=True)
    return values[..., 1] > 0.5, values[..., 0]


def _gallery_script():
    """scripts/render_gallery.py, whose render_pixels is the gallery's (and sdflang render's) path."""
    return load_script("render_gallery")


def colour(name: str, size=(W3, H3)) -> np.ndarray:
    """The figure as the gallery renders it (with the images its ``// render:`` line names)."""
    return _gallery_script().render_pixels(THESIS / name, size=size)[..., :3].astype(int)


def check_silhouette_and_depth(name: str, inside, size=(W3, H3)) -> None:
    """The marcher hits exactly the rays that meet the solid, at the brute-force distance."""
    hit, t, sure = truth_hits(inside, size)
    drawn, depth = depth_view(name, size)
    assert (hit & sure).sum() > 30 and (~hit & sure).sum() > 30
    assert np.array_equal(drawn[sure], hit[sure])
    both = sure & hit & drawn
    # the marcher stops once |d| < epsilon, up to about 0.001 / cos(incidence) short of the surface
    assert np.abs(depth[both] - t[both]).max() < 0.01


def rotation(axis_a: int, axis_b: int, angle: float):
    """The point map of a turn by ``angle`` from +axis_a towards +axis_b (a rotation matrix)."""
    def turn(p):
        c, s = math.cos(angle), math.sin(angle)
        q = p.copy()
        q[..., axis_a] = c * p[..., axis_a] - s * p[..., axis_b]
        q[..., axis_b] = s * p[..., axis_a] + c * p[..., axis_b]
        return q
    return turn


def turned(inside, axis_a: int, axis_b: int, angle: float):
    """The solid turned by ``angle`` from +axis_a towards +axis_b: p is inside iff R(-angle) p is."""
    back = rotation(axis_a, axis_b, -angle)
    return lambda p: inside(back(p))


def ball(centre, r):
    centre = np.asarray(centre, dtype=np.float64)
    return lambda p: np.sum((p - centre) ** 2, axis=-1) < r * r


def slab_box(half):
    return lambda p: np.all(np.abs(p) < half, axis=-1)


X, Y, Z = 0, 1, 2


def twisted_cube(p):
    """Figure 5.27 from the thesis's listing: turn the point by pi/4 (p.yz * rot), twist it by 10 y, box 0.2."""
    ry = rotation(Y, Z, math.pi / 4)(p)  # p.yz * rot(pi/4) = (c y - s z, s y + c z)
    a = 10.0 * ry[..., 1]
    q = ry.copy()
    q[..., 0] = ry[..., 0] * np.cos(a) + ry[..., 2] * np.sin(a)
    q[..., 2] = -ry[..., 0] * np.sin(a) + ry[..., 2] * np.cos(a)
    return np.all(np.abs(q) < 0.2, axis=-1)


def test_fig03_03_hello_sphere_is_white_exactly_on_the_analytic_disc():
    eye, directions = thesis_rays(W3, H3)
    inside = sphere_hit(eye, directions, (0, 0, 0), 0.2) < np.inf
    hit, t, sure = truth_hits(ball((0, 0, 0), 0.2))
    assert np.array_equal(hit[sure], inside[sure])  # the brute force agrees with the analytic disc
    image = colour("fig03_03_hello_sphere.sdf")
    assert np.all(image[inside & sure] == 255) and np.all(image[~inside & sure] == 0)


def test_fig04_01_ambient_is_0_2_everywhere_on_the_sphere():
    eye, directions = thesis_rays(W3, H3)
    inside = sphere_hit(eye, directions, (0, 0, 0), 0.2) < np.inf
    _, _, sure = truth_hits(ball((0, 0, 0), 0.2))
    image = colour("fig04_01_ambient.sdf")
    assert np.all(np.abs(image[inside & sure] - 0.2 * 255) <= 1)
    assert np.all(image[~inside & sure] == 0)


THESIS_LIGHTS = (("point", (3.0, 3.0, 1.0)), ("directional", (-1.0, 0.0, 0.0)))


def phong_on_sphere(ambient, diffuse, specular, exponent, size=(160, 120), specular_kinds=("point", "directional")):
    """Chapter 4 on the sphere of radius 0.2 with the thesis's two lights, from analytic hits;
    only the lights of ``specular_kinds`` add a specular term."""
    eye, directions = thesis_rays(*size)
    t = sphere_hit(eye, directions, (0, 0, 0), 0.2)
    inside = t < np.inf
    points = eye + directions * np.where(inside, t, 0.0)[..., None]
    normals = points / 0.2
    view = -directions
    intensity = np.full(inside.shape, ambient)
    for kind, vector in THESIS_LIGHTS:
        to_light = np.asarray(vector) - points if kind == "point" else np.broadcast_to(np.asarray(vector), points.shape)
        l = to_light / np.linalg.norm(to_light, axis=-1, keepdims=True)
        n_dot_l = np.sum(normals * l, axis=-1)
        reflected = 2.0 * n_dot_l[..., None] * normals - l  # reflect(-l, n)
        intensity = intensity + diffuse * np.maximum(n_dot_l, 0.0)
        if kind in specular_kinds:
            intensity = intensity + specular * np.maximum(np.sum(reflected * view, axis=-1), 0.0) ** exponent
    facing = inside & (np.sum(normals * view, axis=-1) > 0.3)  # away from the silhouette
    return np.clip(intensity, 0.0, 1.0), facing


# as in the thesis's listings, only the point light has a specular term (specular: off on the directional one)
@pytest.mark.parametrize("name, ambient, diffuse, specular", [
    ("fig04_02_diffuse.sdf", 0.0, 1.0, 0.0),
    ("fig04_03_specular.sdf", 0.0, 0.0, 1.0),
    ("fig04_04_phong.sdf", 0.2, 1.0, 1.0),
])
def test_fig04_phong_terms_match_chapter_4_on_the_sphere(name, ambient, diffuse, specular):
    expected, facing = phong_on_sphere(ambient, diffuse, specular, 8.0, specular_kinds=("point",))
    image = colour(name, size=(160, 120))[..., 0] / 255.0
    assert facing.sum() > 1000
    # each pixel lies within the truth's range over its 3 x 3 neighbourhood (the highlight
    # of x^8 changes by up to 0.15 from one pixel to the next), give or take 3/255
    padded = np.pad(expected, 1, mode="edge")
    windows = np.stack([padded[i:i + expected.shape[0], j:j + expected.shape[1]] for i in range(3) for j in range(3)])
    low, high = windows.min(axis=0) - 3 / 255, windows.max(axis=0) + 3 / 255
    assert np.all((image[facing] >= low[facing]) & (image[facing] <= high[facing]))
    # the term shows: the intensity varies over the sphere by more than half the range
    assert image[facing].max() - image[facing].min() > 0.5


def test_fig04_05_shadow_falls_where_the_geometry_puts_it():
    size = (160, 120)
    eye, directions = thesis_rays(*size)
    t_plane = plane_hit(eye, directions, (0, 1, 0), -0.3)
    t_sphere = sphere_hit(eye, directions, (0, 0, 0), 0.2)
    floor = (t_plane < 6.0) & (t_plane < t_sphere) & (sphere_hit(eye, directions, (0, 0, 0), 0.21) == np.inf)
    points = eye + directions * np.where(floor, t_plane, 0.0)[..., None]
    light = (3.0, 3.0, 1.0)
    blocked = segment_blocked_by_sphere(points, light, (0, 0, 0), 0.2)
    sure = (segment_blocked_by_sphere(points, light, (0, 0, 0), 0.19)
            == segment_blocked_by_sphere(points, light, (0, 0, 0), 0.21))
    umbra, lit = floor & blocked & sure, floor & ~blocked & sure
    assert umbra.sum() > 100 and lit.sum() > 1000
    image = colour("fig04_05_shadows.sdf", size=size)[..., 0]
    # in the umbra only the ambient 0.2 remains (the directional light lies along the floor:
    # the finite-difference normal's tiny tilt gives it at most a few thousandths)
    assert np.all(np.abs(image[umbra] - 0.2 * 255) <= 3)
    # where the point light reaches the floor, its diffuse term adds at least 0.1
    to_light = np.asarray(light) - points
    diffuse = to_light[..., 1] / np.linalg.norm(to_light, axis=-1)
    assert np.all(diffuse[lit] > 0.1)
    assert np.all(image[lit] > (0.2 + 0.1) * 255 - 2)


def test_fig05_16_box_silhouette_and_depth():
    check_silhouette_and_depth("fig05_16_box.sdf", turned(slab_box(0.15), Y, Z, math.pi / 4))


def test_fig05_17_plane_is_the_floor_y_below_minus_1():
    size = (W3, H3)
    eye, directions = thesis_rays(*size)
    t = plane_hit(eye, directions, (0, 1, 0), -1.0)
    drawn, depth = depth_view("fig05_17_plane.sdf", size)
    near = t < 8.0
    assert near.sum() > 200
    assert np.all(drawn[near])
    # grazing rays stop once d < epsilon t, short of the floor; compare the nearer floor
    close = t < 3.0
    assert np.abs(depth[close] - t[close]).max() < 0.02
    assert not drawn[directions[..., 1] > 0].any()


def test_fig05_18_line_and_segment_are_drawn_along_the_x_axis():
    size = (320, 180)  # the gallery's size: the rows nearest y = 0 pass 0.003 from the axis
    eye, directions = thesis_rays(*size)
    for name, ends in (("fig05_18a_line.sdf", None), ("fig05_18b_segment.sdf", (0.0, 0.5))):
        drawn, depth = depth_view(name, size)
        # the ray's closest approach to the X axis: |y| / sqrt(y^2 + z^2) of the direction, from the eye at distance 1
        clearance = np.abs(directions[..., 1]) / np.hypot(directions[..., 1], directions[..., 2])
        # x of the closest approach, where the ray crosses z ~ 0
        x_at_axis = directions[..., 0] / directions[..., 2]
        assert not drawn[clearance > 0.012].any()
        centre_rows = clearance < 0.003
        if ends is None:
            assert np.all(drawn[centre_rows])
        else:
            inner = centre_rows & (x_at_axis > ends[0] + 0.02) & (x_at_axis < ends[1] - 0.02)
            outer = centre_rows & ((x_at_axis < ends[0] - 0.03) | (x_at_axis > ends[1] + 0.03))
            assert inner.sum() > 50 and np.all(drawn[inner]) and not drawn[outer].any()
        # the ray meets the axis (at z = 0) about where it crosses the screen: sqrt(1 + x^2) from the eye
        assert np.abs(depth[drawn] - np.hypot(1.0, x_at_axis[drawn])).max() < 0.03


def test_fig05_19_capsule_silhouette_and_depth():
    def capsule(p):
        x = np.clip(p[..., 0], 0.0, 0.5)
        return (p[..., 0] - x) ** 2 + p[..., 1] ** 2 + p[..., 2] ** 2 < 0.1 ** 2
    check_silhouette_and_depth("fig05_19_capsule.sdf", capsule)


def test_fig05_21_torus_silhouette_and_depth():
    def torus(p):
        ring = np.hypot(p[..., 0], p[..., 2]) - 0.3
        return ring ** 2 + p[..., 1] ** 2 < 0.05 ** 2
    check_silhouette_and_depth("fig05_21_torus.sdf", turned(torus, Y, Z, -math.pi / 4))


def test_fig05_23_cylinders_by_extrusion():
    check_silhouette_and_depth("fig05_23a_cylinder_infinite.sdf",
                               lambda p: p[..., 1] ** 2 + p[..., 2] ** 2 < 0.2 ** 2)
    # the capped one: axis (-sin, 0, cos)(2 pi / 3) after the turn, radius 0.2, half-length 0.3
    angle = math.pi / 2 + math.pi / 6
    axis = np.array([-math.sin(angle), 0.0, math.cos(angle)])

    def capped(p):
        along = p @ axis
        radial = np.sum(p * p, axis=-1) - along ** 2
        return (np.abs(along) < 0.3) & (radial < 0.2 ** 2)
    check_silhouette_and_depth("fig05_23b_cylinder_capped.sdf", capped)


def test_fig05_24_union_of_two_spheres():
    a, b = ball((0, 0, 0), 0.3), ball((0.3, 0, 0), 0.3)
    check_silhouette_and_depth("fig05_24_union.sdf", lambda p: a(p) | b(p))


def test_fig05_25_section_keeps_the_cut_face_on_the_right():
    def shape(p):
        return ball((0, 0, 0), 0.3)(p) & (p[..., 2] < 0.15)
    solid = turned(shape, X, Z, -0.6 * math.pi)
    check_silhouette_and_depth("fig05_25_section.sdf", solid)
    # the cut removes the right side of the disc: rays through the sphere's silhouette on
    # the left all hit, some on the right miss
    hit, _, sure = truth_hits(solid)
    eye, directions = thesis_rays(W3, H3)
    disc = sphere_hit(eye, directions, (0, 0, 0), 0.3) < np.inf
    x = directions[..., 0]
    assert np.all(hit[disc & sure & (x < -0.05)])
    assert (~hit & disc & sure & (x > 0.1)).sum() > 10


def test_fig05_26_subtraction_shows_the_hollow_to_the_camera():
    centre_b = rotation(X, Z, -math.pi / 4)(np.array([0.3, 0.0, 0.0]))
    a, b = ball((0, 0, 0), 0.3), ball(centre_b, 0.3)
    solid = lambda p: a(p) & ~b(p)  # noqa: E731
    check_silhouette_and_depth("fig05_26_subtraction.sdf", solid)
    assert centre_b[2] < 0  # the carved sphere sits on the camera's side
    # rays into the hollow stop on its wall, behind the front of the uncut sphere
    eye, directions = thesis_rays(W3, H3)
    front = sphere_hit(eye, directions, (0, 0, 0), 0.3)
    drawn, depth = depth_view("fig05_26_subtraction.sdf")
    hollow = drawn & (depth > front + 0.05)
    assert hollow.sum() > 30


@functools.lru_cache(maxsize=None)
def twisted_cube_truth():
    return truth_hits(twisted_cube)


def holes_and_interior_stops(name: str, text: str | None = None):
    """Pixels the twisted cube covers that the marcher misses, and hits that stopped inside it."""
    hit, t, sure = twisted_cube_truth()
    drawn, depth = depth_view(name, text=text)
    eye, directions = thesis_rays(W3, H3)
    stops = eye + directions * np.where(drawn, depth, 0.0)[..., None]
    deep = np.ones(drawn.shape, dtype=bool)
    for axis in range(3):
        for sign in (-1.0, 1.0):
            shift = np.zeros(3)
            shift[axis] = sign * 0.01
            deep &= twisted_cube(stops + shift)
    holes = sure & hit & ~drawn
    return holes, drawn & deep, sure & hit


def test_fig06_02_signed_hit_test_stops_inside_and_the_fixed_one_never_does():
    _, interior_signed, covered = holes_and_interior_stops("fig06_02a_marcher_signed_hit.sdf")
    _, interior_fixed, _ = holes_and_interior_stops("fig06_02b_marcher_abs_hit.sdf")
    assert covered.sum() > 500
    assert interior_signed.sum() > 10  # the speckles of (A): rays stopped 0.01 or more inside
    assert not interior_fixed.any()


def test_fig06_03_smaller_step_factors_never_add_misses():
    names = ("fig06_03a_step_factor_1.sdf", "fig06_03b_step_factor_0_75.sdf", "fig06_03c_step_factor_0_5.sdf")
    results = [holes_and_interior_stops(name) for name in names]
    for (holes_big, _, _), (holes_small, _, _) in zip(results, results[1:]):
        assert not (holes_small & ~holes_big).any()
    assert results[0][0].sum() > results[-1][0].sum()  # k = 1 has holes that k = 0.5 closes
    assert not any(interior.any() for _, interior, _ in results)


def test_fig05_27_twisted_cube_with_the_computed_correction_has_no_holes():
    pytest.importorskip("sdflang.analysis", reason="the Lipschitz correction (issue 3) is not on main yet")
    holes, interior, covered = holes_and_interior_stops("fig05_27_twist.sdf")
    assert covered.sum() > 500
    assert not holes.any() and not interior.any()


def test_fig06_03_half_steps_close_every_hole_of_the_twisted_cube():
    holes, interior, covered = holes_and_interior_stops("fig06_03c_step_factor_0_5.sdf")
    assert covered.sum() > 500 and not holes.any()


def tilted_ring(p):
    """Figure 7.1's ring: the torus (0.3, 0.05) turned by -pi/4 in YZ, only its part with z >= 0."""
    q = rotation(Y, Z, math.pi / 4)(p)
    ring = np.hypot(q[..., 0], q[..., 2]) - 0.3
    return (ring ** 2 + q[..., 1] ** 2 < 0.05 ** 2) & (p[..., 2] >= 0.0)


def ring_and_sphere_pixels():
    ring_hit, ring_t, ring_sure = truth_hits(tilted_ring)
    eye, directions = thesis_rays(W3, H3)
    sphere_t = sphere_hit(eye, directions, (0, 0, 0), 0.2)
    _, _, sphere_sure = truth_hits(ball((0, 0, 0), 0.2))
    gap = np.ones(ring_t.shape)
    np.subtract(ring_t, sphere_t, out=gap, where=ring_hit & (sphere_t < np.inf))
    sure = ring_sure & sphere_sure & (np.abs(gap) > 0.02)
    ring = sure & ring_hit & (ring_t < sphere_t)
    sphere = sure & (sphere_t < np.inf) & ~ring
    background = sure & ~ring_hit & (sphere_t == np.inf)
    return ring, sphere, background, sphere_t


def test_fig07_01_torus_is_red_and_sphere_blue():
    ring, sphere, background, _ = ring_and_sphere_pixels()
    assert ring.sum() > 30 and sphere.sum() > 300
    image = colour("fig07_01_materials.sdf")
    assert np.all(image[ring][:, 0] >= 0.2 * 255 - 1) and np.all(image[ring][:, 1:] == 0)
    assert np.all(image[sphere][:, 2] >= 0.2 * 255 - 1) and np.all(image[sphere][:, :2] == 0)
    assert np.all(image[background] == 0)


def test_fig07_02_sphere_shows_the_blend_with_the_mask_scaled_and_gained():
    from sdflang.render import default_texture

    ring, sphere, _, sphere_t = ring_and_sphere_pixels()
    image = colour("fig07_02_texture.sdf")
    assert np.all(image[ring][:, 1:] == 0)
    # the thesis's spherical projection of the hit, and the mask texel there (GL's rows count from the bottom);
    # the example turns the thesis's set-up half a turn about Y (its seam behind): the hit, in the
    # thesis's frame here, is at (-x, y, -z) in the scene's
    eye, directions = thesis_rays(W3, H3)
    n = (eye + directions * np.where(sphere, sphere_t, 0.0)[..., None]) / 0.2 * np.array([-1.0, 1.0, -1.0])
    u = np.arctan2(n[..., 0], n[..., 2]) / (2 * math.pi) + 0.5
    v = n[..., 1] * 0.5 + 0.5
    mask_image = default_texture(2)[..., 0] / 255.0
    size = mask_image.shape[0]

    def mask_at(u, v):
        column = np.clip((u * size).astype(int), 0, size - 1)
        row = size - 1 - np.clip((v * size).astype(int), 0, size - 1)
        return mask_image[row, column]

    # the thesis's mascara = min(texture(iChannel2, uv * .25).r * 2., 1.), then h(x) = x^8
    shaped = np.minimum(mask_at(u * 0.25, v * 0.25) * 2.0, 1.0) ** 8
    unscaled = mask_at(u, v)
    red, blue = image[..., 0], image[..., 2]
    # where the shaped mask is below 0.01 the colour is texture 0's (orange or cream: more red than blue) ...
    texture0 = sphere & (shaped < 0.01)
    assert texture0.sum() > 30 and np.all(red[texture0] > blue[texture0])
    # ... where it is 1 (the gain saturates it), texture 1's (teal or pale blue: more blue than red),
    # also where the mask read at the unscaled uv, without the gain, would have given texture 0
    texture1 = sphere & (shaped == 1.0)
    assert texture1.sum() > 30 and np.all(blue[texture1] > red[texture1])
    assert (texture1 & (unscaled ** 8 < 0.01)).sum() > 10


@pytest.mark.parametrize("path", [THESIS / "fig07_02_texture.sdf", THESIS.parent / "fig7_2_texture_blend.sdf"],
                         ids=lambda p: p.name)
def test_fig07_02_texture_seam_faces_away_from_the_camera(path):
    """The spherical projection's seam, the half meridian n = (0, sin a, -cos a) where
    atan(n.x, n.z) jumps, has no point that faces the scene's stated eye."""
    scene = sdflang.compile(path.read_text()).scene
    eye = np.asarray(scene.settings.camera.eye, dtype=np.float64)
    angles = np.linspace(-math.pi / 2, math.pi / 2, 181)
    seam = np.stack([np.zeros_like(angles), np.sin(angles), -np.cos(angles)], axis=-1)  # sphere r 0.2 at 0
    facing = np.sum(seam * (eye - 0.2 * seam), axis=-1)
    assert facing.max() < 0, f"the seam faces the camera at {eye} (up to {facing.max():.3f})"


def panels(name: str, count: int, spacing: float, half: float, size=(200, 100)):
    """The colours of ``count`` textured panels ``spacing`` apart, at the same texture point,
    and each one's range over its 3 x 3 pixel neighbourhood: (values, low, high) per panel."""
    width, height = size
    pixels = colour(name, size=size).astype(np.float64) / 255.0
    padded = np.pad(pixels, ((1, 1), (1, 1), (0, 0)), mode="edge")
    windows = np.stack([padded[i:i + height, j:j + width] for i in range(3) for j in range(3)])
    low, high = windows.min(axis=0), windows.max(axis=0)
    uv = pixel_uvs(size)
    shift = int(round(spacing * height))
    assert abs(shift - spacing * height) < 1e-9
    first = -spacing * (count - 1) / 2
    region = (np.abs(uv[..., 0] - first) < half - 0.03) & (np.abs(uv[..., 1]) < half - 0.03)
    rows, columns = np.nonzero(region)
    picked = [(pixels[rows, columns + k * shift], low[rows, columns + k * shift], high[rows, columns + k * shift])
              for k in range(count)]
    return picked, uv[rows, columns]


def test_fig01_02_right_half_is_the_left_half_to_the_power_8():
    ((left, left_low, left_high), (right, _, _)), _ = panels("fig01_02_homeomorphism.sdf", 2, 0.87, 0.415)
    assert len(left) > 1000
    grey = left[:, 0]
    assert np.allclose(left, grey[:, None]) and grey.min() < 0.2 and grey.max() > 0.8  # a grey image
    # x^8 of the left image at that point: within the range of the left's 3 x 3 neighbourhood
    # to the power 8 (a texture lookup moves by a fraction of a pixel), give or take 3/255
    assert np.all(right[:, 0] >= left_low[:, 0] ** 8 - 3 / 255)
    assert np.all(right[:, 0] <= left_high[:, 0] ** 8 + 3 / 255)
    assert np.abs(right[:, 0] - grey ** 8).mean() < 2 / 255
    dark = grey < 0.6
    assert dark.sum() > 100 and right[dark, 0].max() < 0.6 ** 8 + 5 / 255  # values below 0.6 fall near 0


def test_fig01_04_blends_follow_x_x2_x8_of_one_mask():
    from sdflang.render import default_texture

    picked, uv = panels("fig01_04_blend.sdf", 3, 0.58, 0.27)
    colours = [values for values, _, _ in picked]
    # the textures' texels at this point (planar projection, 1/0.58 repetitions per unit;
    # GL's rows count from the bottom); keep points well inside a checker cell of both
    texture_uv = (uv + np.array([-0.58, 0.0])) / 0.58 % 1.0
    first, second = default_texture(0) / 255.0, default_texture(1) / 255.0
    size = first.shape[0]
    column = (texture_uv[:, 0] * size).astype(int)
    row = size - 1 - (texture_uv[:, 1] * size).astype(int)
    inner = np.ones(len(row), dtype=bool)
    for dr in (-3, 0, 3):
        for dc in (-3, 0, 3):
            r, c = (row + dr) % size, (column + dc) % size
            inner &= np.all(first[r, c] == first[row, column], axis=-1)
            inner &= np.all(second[r, c] == second[row, column], axis=-1)
    a, b = first[row, column][inner], second[row, column][inner]
    assert inner.sum() > 500
    # each panel is mix(a, b, s): recover s by projecting onto b - a
    span = b - a
    s = [np.sum((c[inner] - a) * span, axis=-1) / np.sum(span * span, axis=-1) for c in colours]
    # within the 8-bit rounding of the colours and sub-pixel shifts of the lookups; x^2 and x^8
    # differ from x and from each other by up to 0.25 and 0.6 over the mask's range
    assert np.abs(s[1] - s[0] ** 2).max() < 0.07
    assert np.abs(s[2] - s[0] ** 8).max() < 0.07
    assert np.abs(s[2] - s[0] ** 8).mean() < 0.01
    assert s[0].max() > 0.8 and s[0].min() < 0.2  # the mask spans its range here
