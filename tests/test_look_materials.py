"""Highlights of their own colour, filtered ground patterns and the clean 2D view."""

from __future__ import annotations

import numpy as np

import sdflang
from sdflang import validate
from sdflang.render import render_result

FLOOR = ("material floor = material(color: (0.9, 0.9, 0.9), pattern: checker, pattern_color: (0.1, 0.1, 0.1), "
         "pattern_scale: 4)\ncamera(eye: (0, 0.5, -2), target: (0, 0.2, 2))\nplane((0, 1, 0), -0.3) @ floor\n")


def test_a_dark_shiny_material_gets_white_highlights_in_the_modern_style():
    text = ("material black = material(color: (0.02, 0.02, 0.02), specular: 1, exponent: 32)\n"
            "light directional(direction: (0, 0, -1))\nsphere(0.3) @ black\n")
    modern = render_result(sdflang.compile(text), size=(64, 64)).astype(int)
    thesis = render_result(sdflang.compile(text + "look(style: thesis)\n"), size=(64, 64)).astype(int)
    # The highlight faces the light at the sphere's centre: near-white in the modern style, the base
    # colour's dark grey in the thesis's (its highlight multiplies the colour).
    assert modern[32, 32, :3].min() > 200 and thesis[32, 32, :3].max() < 20
    tinted = render_result(sdflang.compile(text.replace("exponent: 32", "exponent: 32, specular_color: (1, 0.2, 0.2)")),
                           size=(64, 64)).astype(int)
    assert tinted[32, 32, 0] > 180 and tinted[32, 32, 0] > tinted[32, 32, 1] + 60


def test_two_highlight_colours_become_surface_fields():
    text = ("material a = material(specular: 1, specular_color: (1, 0, 0))\n"
            "material b = material(specular: 1, specular_color: (0, 0, 1))\n"
            "union(sphere(0.2) @ a, translate(sphere(0.2), (0.5, 0, 0)) @ b)\n")
    glsl = sdflang.compile(text).glsl
    assert "float specular_r;" in glsl and "vec3(s.specular_r, s.specular_g, s.specular_b) * specularLight" in glsl


def test_the_checker_is_filtered_far_away_and_sharp_near():
    """Far rows of the floor average to the mean of the two colours (no moire); near rows are two-toned."""
    result = sdflang.compile(FLOOR)
    if validate.glslang_available():
        assert validate.validate_result(result).ok
    image = render_result(result, size=(160, 120)).astype(float)
    hit = render_result(sdflang.compile(FLOOR, view="depth"), size=(160, 120), raw=True)
    far = (hit[..., 1] > 0.5) & (hit[..., 0] > 8) & (hit[..., 0] < 9)
    near = (hit[..., 1] > 0.5) & (hit[..., 0] < 2.0)
    assert far.sum() > 50 and near.sum() > 500
    far_rows = [row for row in range(120) if far[row].sum() > 40]
    # Far away: neighbouring pixels differ little (filtered), where an unfiltered checker of 4 cells a unit
    # alternates between near-white and near-black from one pixel to the next.
    assert max(np.abs(np.diff(image[row, far[row], 0])).mean() for row in far_rows) < 12
    assert np.ptp(image[near][:, 0]) > 120
    plain = render_result(sdflang.compile(FLOOR.replace("pattern: checker, ", "pattern: none, ")), size=(16, 12))
    assert "checkerFiltered" not in sdflang.compile(FLOOR.replace("pattern: checker, ", "")).glsl
    assert plain.shape == (12, 16, 4)


def test_the_clean_2d_view_fills_the_shape_with_an_antialiased_edge_and_an_outline():
    text = "look(view: clean, fill: (0, 0, 1), background: (1, 1, 1), outline: 0.02, outline_color: (1, 0, 0))\ncircle(0.3)\n"
    result = sdflang.compile(text)
    assert "the 2D clean view" in result.glsl and "fract(abs(d) * 10.0)" not in result.glsl
    image = render_result(result, size=(200, 200)).astype(int)
    assert tuple(image[100, 100, :3]) == (0, 0, 255) and tuple(image[5, 5, :3]) == (255, 255, 255)
    assert image[100, 40, 0] > 200 and image[100, 40, 2] < 60  # on the circle at x = -0.3: the red outline
    row = image[100, :, :3]
    levels = {tuple(c) for c in row}
    assert len(levels) > 4  # edge pixels between the colours: anti-aliased
    field = sdflang.compile("circle(0.3)\n").glsl
    assert "fract(abs(d) * 10.0)" in field and "the 2D distance field view" in field
