"""Accepted extreme values where float32 GLSL and the float64 reference part ways (issue 19,
finding 11): constant angles reduced before emission, located warnings where float32 cannot
represent a value faithfully, and pow(0, y <= 0) defined the same way in GLSL and reference.

Real GL (moderngl, EGL) evaluates the generated sceneSDF; the reference is sdflang.reference.
"""

from __future__ import annotations

import numpy as np
import pytest

import sdflang
from sdflang import gl, reference
from sdflang.expr import FUNCTIONS, Coord, Op, to_glsl


def compiled(text: str):
    return sdflang.compile(text, target="sdf")


def gl_and_reference(text: str, points: np.ndarray):
    result = compiled(text)
    root = result.analysis.scene.root
    swizzle = "xy" if root.dim == 2 else "xyz"
    on_gl = gl.evaluate_points(result.glsl, f"sceneSDF(q.{swizzle})", points)
    return on_gl, reference.distance(root, points)


def _points(dim: int, count: int = 3000, half: float = 0.6, seed: int = 5) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-half, half, size=(count, dim))


@pytest.mark.parametrize("text", [
    "rotXZ(box((0.3, 0.2, 0.1)), 1e30)",
    "rotXY(box((0.3, 0.2, 0.1)), -7.5e21)",
    "rotYZ(translate(box((0.1, 0.3, 0.05)), (0, 0.2, 0)), pi * 1e17)",
    "rotate(rect((0.4, 0.1)), 123456789.0)",
    "union(rotXZ(box(0.2), 1e12), rotXY(sphere(0.1), 2e25))",
])
def test_constant_angles_are_reduced_before_emission(text):
    points = _points(2 if text.startswith("rotate") else 3)
    on_gl, truth = gl_and_reference(text, points)
    assert np.max(np.abs(on_gl - truth)) < 1e-5, text


def test_angles_within_one_turn_are_emitted_as_written():
    assert "pRotXZ(p, 0.7853982)" in compiled("rotXZ(box(0.3), pi/4)").glsl
    assert "pRotXZ(p, -6.2)" in compiled("rotXZ(box(0.3), -6.2)").glsl


def _float32_warnings(text: str):
    return [d for d in compiled(text).analysis.diagnostics if d.message.startswith("float32:")]


@pytest.mark.parametrize("text, line, column, words", [
    ("scale(box(0.2), 1e-20)", 1, 1, "scale: its operand is read at coordinates up to"),
    ("translate(sphere(0.2), (0.1, 3e38, 0))", 1, 1, "translate: its operand is read at coordinates up to"),
    ("torus(3e38, 1e38)", 1, 1, "torus: its helper squares lengths up to"),
    ("repeat(sphere(0.1), 1e-38)", 1, 1, "repeat: period = 1e-38 is below the smallest normal float32"),
    ("intersect(sphere(0.9),\n          scale(translate(box(0.1), (0.5, 0, 0)), 1e-18))", 2, 11, "scale: its operand"),
    ("union(sphere(0.1), segment((0, 0, 0), (1e20, 0, 0)))", 1, 20, "segment: its helper squares lengths"),
    ("deform(sphere(0.2), (x * 1e20, y, z))", 1, 1, "deform: its operand is read at coordinates"),
    ("scale(circle(0.2), 1e-30)", 1, 1, "scale: its operand is read"),
    ("scale(sphere(1e30), 1e30)", 1, 1, "scale: its distance at its origin is -1e+60, beyond float32's range"),
    ("union(sphere(0.1),\n      inflate(sphere(3e38), 1e38))", 2, 7, "inflate: its distance at its origin is -4e+38"),
    ("scale(circle(1e20), 1e20)", 1, 1, "scale: its distance at its origin is -1e+40"),
    ("translate(scale(onion(sphere(1e30), 1), 1e30), (5, 0, 0))", 1, 11, "the GLSL gives inf there"),
])
def test_values_float32_cannot_hold_get_a_located_warning(text, line, column, words):
    warnings = _float32_warnings(text)
    assert len(warnings) == 1, [w.message for w in warnings]
    warning = warnings[0]
    assert (warning.span.line, warning.span.column) == (line, column) and words in warning.message
    # The warning is real: on GL the field is not the reference's at some points of the view
    # (|coordinates| up to the marcher's far plane, at least 100).
    root = compiled(text).analysis.scene.root
    on_gl, truth = gl_and_reference(text, _points(root.dim, 500, half=90.0))
    bad = ~np.isfinite(on_gl) | (np.abs(on_gl - truth) > 1e-3 * (1 + np.abs(truth)))
    assert bad.any(), text


@pytest.mark.parametrize("text", [
    "scale(box(0.2), 1e-5)", "translate(sphere(0.2), (0.1, 1e4, 0))", "torus(1e4, 1e3)",
    "repeat(sphere(0.1), 0.5)", "circle(1e-39)", "translate(sphere(0.2), (time, 0, 0))",
    "scale(sphere(0.1), 1e6)", "scale(sphere(1e18), 1e18)", "inflate(sphere(3e38), 1e37)", "plane((0, 1, 0), 1e38)",
    # A box turned with its shape overstates its reach (4.6e38 here): the sphere's is 3.3e38.
    "rotXZ(sphere(3.3e38), 1)",
])
def test_ordinary_values_get_no_float32_warning(text):
    assert _float32_warnings(text) == []


def test_check_prints_the_float32_warning_at_its_line(tmp_path):
    import subprocess
    import sys

    scene = tmp_path / "tiny.sdf"
    scene.write_text("union(sphere(0.2),\n      scale(box(0.2), 1e-20))\n", encoding="utf-8")
    process = subprocess.run([sys.executable, "-m", "sdflang", "check", str(scene)], capture_output=True, text=True)
    assert process.returncode == 0
    assert f"{scene}:2:7: warning: float32: scale: its operand is read at coordinates up to" in process.stderr


# --- pow(0, y <= 0) -----------------------------------------------------------------------------------


def test_pow_at_a_zero_base_agrees_between_gl_and_reference():
    # pow(x, y) with both non-constant: the GLSL helper and the reference's definition.
    expr = Op("pow", (Coord(0), Coord(1)))
    needs: set = set()
    text = to_glsl(expr, point="q", needs=needs)
    helpers = "\n".join(sdflang.expr.EXPRESSION_HELPERS[n] for n in sorted(needs))
    xs = np.array([0.0, -0.0, -1.0, -1e-30, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.5, 1e-20])
    ys = np.array([-1.0, -2.0, -0.5, -3.0, 0.0, 0.5, 2.0, -1e-30, 1e-30, -1.0, 0.0, 0.5])
    points = np.stack([xs, ys], axis=-1)
    on_gl = gl.evaluate_points(helpers, text, points)
    truth = FUNCTIONS["pow"].numpy(xs, ys)
    assert np.all(np.isfinite(on_gl)) and np.all(np.isfinite(truth))
    np.testing.assert_allclose(on_gl, truth.astype(np.float32), rtol=1e-6)
    # The definition: 1 at y = 0, the largest float32 (for +infinity) at y < 0, 0 at y > 0.
    assert list(truth[[0, 4, 5]]) == [3.4028234663852886e38, 1.0, 0.0]


def test_pow_with_a_positive_constant_exponent_keeps_glsl_pow():
    glsl = compiled("deform(sphere(0.2), (x, y + 0.1 * pow(x * x, 1.5), z))").glsl
    assert "pow(p.x * p.x, 1.5)" in glsl and "powDefined" not in glsl
