"""The scene function's linear form (sdflang.emit_sdf): what a line holds, on real GL against the
float64 reference."""

from __future__ import annotations

import numpy as np
import pytest

import sdflang
from sdflang import gl, reference

TIME = 0.7


def _scene_function(glsl: str) -> str:
    body = glsl[glsl.index("\nfloat sceneSDF(") + 1:]
    return body[: body.index("\n}\n")]


@pytest.mark.parametrize("offset, written", [
    ("(0.1, -0.2, 0.3)", " - vec3(0.1, -0.2, 0.3)"),
    ("(sin(time) + 1, 0, 0) * 0.5", " - vec3((sin("),
    ("(0, cos(time), 0) - (0.1, 0, 0)", " - vec3(-0.1, cos("),
])
def test_a_translate_is_the_point_less_its_offset(offset, written):
    """translate's helper is p - t: written as that operator (no call to inline), and the field
    the float64 reference's."""
    source = f"union(translate(sphere(0.2), {offset}), rotXZ(translate(box(0.1), {offset}), 0.3))"
    result = sdflang.compile(source, target="sdf")
    body = _scene_function(result.glsl)
    assert "pTranslate3(" not in result.glsl and body.count(written) == 2, body
    points = np.random.default_rng(3).uniform(-0.8, 0.8, (20_000, 3))
    on_gl = gl.evaluate_points(result.glsl, "sceneSDF(q.xyz)", points, time=TIME)
    truth = reference.distance(result.scene, points, TIME)
    assert np.max(np.abs(on_gl - truth)) <= 1e-5


@pytest.mark.parametrize("operand, written", [
    ("p1", "p1"), ("iTime", "iTime"), ("vec3(f(x), 1.0)", "vec3(f(x), 1.0)"),
    ("a + b", "(a + b)"), ("f(a) - g(b)", "(f(a) - g(b))"), ("-0.5", "(-0.5)"),
])
def test_an_operand_of_a_builtin_operator_is_parenthesized_unless_one_term(operand, written):
    from sdflang.emit_sdf import _atom

    assert _atom(operand) == written


def test_one_line_per_operand_and_one_accumulator():
    source = "union(" + ", ".join(f"translate(sphere(0.05), ({i * 0.1:.1f}, 0, 0))" for i in range(12)) + ")"
    body = _scene_function(sdflang.compile(source, target="sdf").glsl)
    lines = body.split("\n")[1:-1]
    assert len(lines) == 12 and lines[0].lstrip().startswith("float d1 = sdSphere(p - vec3(")
    assert all(line.lstrip().startswith("d1 = min(d1, sdSphere(p - vec3(") for line in lines[1:])
