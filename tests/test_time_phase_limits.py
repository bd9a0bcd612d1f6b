"""Angles linear in time are reduced modulo their period only where the period is a usable float32."""

import numpy as np

import sdflang
from sdflang import gl, reference


def test_a_tiny_rate_of_turn_compiles_and_matches_the_reference():
    # Found by the random-scene test: 2 pi / 3.092e-252 overflowed float32 in the period split.
    text = "rotXY(translate(sphere(0.1), (0.3, 0, 0)), 3.092e-252 * time)"
    result = sdflang.compile(text, target="sdf")
    assert "inf" not in result.glsl
    points = np.random.default_rng(3).uniform(-0.5, 0.5, (512, 3))
    on_gl = gl.evaluate_points(result.glsl, "sceneSDF(q.xyz)", points, time=1e5)
    expected = reference.distance(result.scene, points, time=1e5)
    assert np.max(np.abs(on_gl - expected)) < 1e-5


def test_an_ordinary_rate_is_still_reduced():
    result = sdflang.compile("rotXY(box(0.2), 3 * time)", target="sdf")
    assert "timePhase(" in result.glsl
