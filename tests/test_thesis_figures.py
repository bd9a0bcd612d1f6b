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

import math
from pathlib import Path

import numpy as np
import pytest

import sdflang
from sdflang import gl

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


def check_region(name: str, inside) -> None:
    """Negative exactly where ``inside`` holds, away from the boundary."""
    field, uv = field_at_pixels(name)
    sure = robust(inside, uv)
    expected = inside(uv)
    assert sure.sum() > 0.8 * sure.size
    assert np.all((field < 0)[sure] == expected[sure])
    assert expected[sure].any() and (~expected[sure]).any()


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
    values = gl.evaluate_points(result.glsl, "sceneSDF(q.xy)", probes)
    # above and below the shape the field overestimates the distance: not exact
    assert values[0] > true[0] + 0.03 and values[1] > true[1] + 0.03
    # inside is where |g(p)| < 0.1, a region taller than it is wide
    inside = field < 0
    assert inside.any()
    heights = np.abs(uv[..., 1][inside]).max()
    widths = np.abs(uv[..., 0][inside]).max()
    assert heights > widths
