"""The documented conventions (issue 2), tested by where features end up.

Each test puts a small feature (a disc, a ball, a bar) somewhere, applies an operator
and probes the scene at the place the convention says the feature must be, and at
the place the opposite convention would put it. Every probe runs through the
float64 reference evaluator and through the generated GLSL on real GL.

* An angle a turns the shape by +a from the first named axis towards the second:
  ``rotXY`` from +X towards +Y, ``rotYZ`` +Y towards +Z, ``rotXZ`` +X towards +Z;
  2D ``rotate`` counter-clockwise. ``rotXY(s, a)`` at p is s at R(-a) p.
* ``twist(s, k)``: the cross-section at height y is s's turned by k*y from +X towards +Z.
* ``mirror(s, normal)`` reflects across the line/plane through the origin with that
  normal; ``mirror(s, a, b)`` across the line through a and b.
* ``plane(normal, offset)`` is solid on the side opposite the normal, its surface at
  signed distance offset along the normal, and the normal is normalized.
* ``scale(s, k)`` with k < 0 scales by |k| and mirrors through the origin.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import sdflang
from sdflang import gl, reference
from sdflang.compiler import generate_sdf

TOLERANCE = 1e-5  # float32 GL results; the reference meets it with room to spare


def both(text: str, points, time: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The scene's distance at the points: (reference, GL)."""
    result = sdflang.compile(text, target="sdf")
    points = np.asarray(points, dtype=np.float64)
    swizzle = "xy" if result.scene.dim == 2 else "xyz"
    # The field as written (no Lipschitz correction: that scales values, not positions).
    raw = generate_sdf(result.scene, result.analysis, policy="global")
    on_gl = gl.evaluate_points(raw, f"sceneSDF(q.{swizzle})", points, time=time)
    return reference.distance(result.scene, points, time), on_gl.astype(np.float64)


def assert_values(text: str, points, expected, time: float = 0.0) -> None:
    for name, values in zip(("reference", "GL"), both(text, points, time)):
        np.testing.assert_allclose(values, expected, atol=TOLERANCE, err_msg=f"{name}: {text}")


def assert_outside(text: str, points, at_least: float) -> None:
    for name, values in zip(("reference", "GL"), both(text, points)):
        assert np.all(values > at_least), f"{name}: {text} has material at {points}: {values}"


# --- rotations -------------------------------------------------------------------------------

ROTATIONS = [
    # (operator, axis the feature starts on, axis it must reach at +pi/2)
    ("rotXY", 0, 1),
    ("rotYZ", 1, 2),
    ("rotXZ", 0, 2),
]


@pytest.mark.parametrize("name, first, second", ROTATIONS)
def test_quarter_turn_takes_the_first_axis_to_the_second(name, first, second):
    start = [0.0, 0.0, 0.0]
    start[first] = 0.3
    text = f"{name}(translate(sphere(0.05), ({start[0]}, {start[1]}, {start[2]})), pi / 2)"
    target, opposite = np.zeros(3), np.zeros(3)
    target[second], opposite[second] = 0.3, -0.3
    assert_values(text, [target], [-0.05])  # the ball's centre: depth 0.05
    assert_outside(text, [opposite, start], 0.2)


@pytest.mark.parametrize("name, first, second", ROTATIONS)
def test_small_angle_turns_towards_the_second_axis(name, first, second):
    angle = 0.3
    start = [0.0, 0.0, 0.0]
    start[first] = 0.3
    text = f"{name}(translate(sphere(0.05), ({start[0]}, {start[1]}, {start[2]})), {angle})"
    target, wrong = np.zeros(3), np.zeros(3)
    target[first], target[second] = 0.3 * math.cos(angle), 0.3 * math.sin(angle)
    wrong[first], wrong[second] = 0.3 * math.cos(angle), -0.3 * math.sin(angle)
    assert_values(text, [target], [-0.05])
    assert_outside(text, [wrong], 0.1)


def test_rotate_2d_is_counter_clockwise():
    text = "rotate(translate(circle(0.05), (0.3, 0)), pi / 2)"
    assert_values(text, [(0.0, 0.3)], [-0.05])
    assert_outside(text, [(0.0, -0.3), (0.3, 0.0)], 0.2)
    text = "rotate(translate(circle(0.05), (0.3, 0)), 0.3)"
    assert_values(text, [(0.3 * math.cos(0.3), 0.3 * math.sin(0.3))], [-0.05])


def _turn(first: int, second: int, angle: float, dim: int = 3) -> np.ndarray:
    """R(angle): +first towards +second (columns are the images of the axes)."""
    m = np.eye(dim)
    c, s = math.cos(angle), math.sin(angle)
    m[first, first], m[second, first], m[first, second], m[second, second] = c, s, -s, c
    return m


@pytest.mark.parametrize("name, first, second", ROTATIONS)
def test_rotation_reads_the_operand_at_the_inverse_rotation(name, first, second):
    """rotXY(s, a) at p equals s at R(-a) p, for an asymmetric s and a time-dependent angle."""
    operand = "translate(box((0.2, 0.1, 0.05)), (0.3, 0.1, -0.1))"
    time = 0.9
    points = np.random.default_rng(3).uniform(-0.6, 0.6, (2000, 3))
    pulled_back = points @ _turn(first, second, -(0.5 + time)).T
    rotated_ref, rotated_gl = both(f"{name}({operand}, 0.5 + time)", points, time)
    operand_ref, operand_gl = both(operand, pulled_back)
    np.testing.assert_allclose(rotated_ref, operand_ref, atol=1e-12)
    np.testing.assert_allclose(rotated_gl, operand_gl, atol=TOLERANCE)


def test_rotate_2d_reads_the_operand_at_the_inverse_rotation():
    operand = "translate(rect((0.2, 0.05)), (0.3, 0.1))"
    points = np.random.default_rng(4).uniform(-0.6, 0.6, (2000, 2))
    pulled_back = points @ _turn(0, 1, -0.7, dim=2).T
    rotated_ref, rotated_gl = both(f"rotate({operand}, 0.7)", points)
    operand_ref, operand_gl = both(operand, pulled_back)
    np.testing.assert_allclose(rotated_ref, operand_ref, atol=1e-12)
    np.testing.assert_allclose(rotated_gl, operand_gl, atol=TOLERANCE)


# --- twist -------------------------------------------------------------------------------------


@pytest.mark.parametrize("k", [2.0, -1.5])
def test_twist_turns_each_section_by_k_y_from_x_towards_z(k):
    """A vertical bar at +X, twisted: at height y its section's centre is at angle k*y."""
    text = f"twist(translate(box((0.04, 1, 0.04)), (0.3, 0, 0)), {k})"
    heights = np.array([-0.4, -0.1, 0.0, 0.2, 0.4])
    angles = k * heights
    centres = np.stack([0.3 * np.cos(angles), heights, 0.3 * np.sin(angles)], axis=-1)
    mirrored = np.stack([0.3 * np.cos(angles), heights, -0.3 * np.sin(angles)], axis=-1)
    assert_values(text, centres, np.full(len(heights), -0.04))
    moved = np.abs(np.sin(angles)) > 0.2  # where the wrong direction lands far from the bar
    assert_outside(text, mirrored[moved], 0.05)


# --- mirrors -------------------------------------------------------------------------------------


def test_mirror_line_through_two_points():
    # Across the horizontal line y = 0.2: a disc at (0.3, 0.4) lands at (0.3, 0).
    text = "mirror(translate(circle(0.05), (0.3, 0.4)), (-1, 0.2), (1, 0.2))"
    assert_values(text, [(0.3, 0.0)], [-0.05])
    assert_outside(text, [(0.3, 0.4)], 0.2)
    # Across the diagonal through (0.1, 0) and (0.2, 0.1) (y = x - 0.1): (0.3, 0) lands at (0.1, 0.2).
    text = "mirror(translate(circle(0.05), (0.3, 0)), (0.1, 0), (0.2, 0.1))"
    assert_values(text, [(0.1, 0.2)], [-0.05])
    assert_outside(text, [(0.3, 0.0)], 0.15)


def test_mirror_through_the_origin_with_a_normal():
    text = "mirror(translate(circle(0.05), (0.3, 0.1)), (2, 0))"  # across the Y axis
    assert_values(text, [(-0.3, 0.1)], [-0.05])
    assert_outside(text, [(0.3, 0.1)], 0.5)
    text = "mirror(translate(sphere(0.05), (0.3, 0.1, 0.2)), (0, 0, -3))"  # across the XY plane
    assert_values(text, [(0.3, 0.1, -0.2)], [-0.05])
    assert_outside(text, [(0.3, 0.1, 0.2)], 0.3)
    text = "mirror(translate(sphere(0.05), (0.3, 0, 0)), (1, 1, 0))"  # (0.3, 0, 0) -> (0, -0.3, 0)
    assert_values(text, [(0.0, -0.3, 0.0)], [-0.05])


# --- plane ----------------------------------------------------------------------------------------


def test_plane_is_solid_opposite_its_normal_at_its_offset():
    points = [(0.1, 0.5, -0.2), (0.3, 0.2, 0.0), (0.0, -0.4, 0.1)]
    # Normal +Y, offset 0.2: the surface is y = 0.2, solid below it; the distance is y - 0.2.
    assert_values("plane((0, 1, 0), 0.2)", points, [0.3, 0.0, -0.6])
    # The normal is normalized: (0, 3, 0) is the same plane, not 3 y - 0.2.
    assert_values("plane((0, 3, 0), 0.2)", points, [0.3, 0.0, -0.6])
    # Normal -Y, offset 0.2: the surface is y = -0.2, solid above it.
    assert_values("plane((0, -1, 0), 0.2)", points, [-0.7, -0.4, 0.2])
    # Default offset 0 and a slanted normal: the distance is dot(p, n / |n|).
    n = np.array([1.0, 2.0, -2.0]) / 3.0
    assert_values("plane((1, 2, -2))", points, np.asarray(points) @ n)


# --- scale ------------------------------------------------------------------------------------------


def test_negative_scale_mirrors_through_the_origin():
    text = "scale(translate(circle(0.05), (0.3, 0.1)), -2)"
    assert_values(text, [(-0.6, -0.2)], [-0.1])  # the disc doubled (radius 0.1) at -2 * (0.3, 0.1)
    assert_outside(text, [(0.6, 0.2), (0.3, 0.1)], 0.2)
    text = "scale(translate(sphere(0.05), (0.3, 0.1, -0.1)), -1.5)"
    assert_values(text, [(-0.45, -0.15, 0.15)], [-0.075])


def test_positive_scale_keeps_the_side():
    text = "scale(translate(circle(0.05), (0.3, 0.1)), 0.5)"
    assert_values(text, [(0.15, 0.05)], [-0.025])
