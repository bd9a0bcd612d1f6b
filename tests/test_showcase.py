"""The showcase (examples/showcase/, docs/showcase.md): scenes that compile cleanly and run everywhere."""

from __future__ import annotations

import numpy as np
import pytest

import sdflang
from sdflang import gl, validate, webgl

from project_scripts import load_script

showcase = load_script("render_showcase")
SCENES = showcase.scenes()
SMALL = (96, 54)


def test_there_are_eight_stills_and_two_animations():
    stills = [s for s in SCENES if s.animation is None]
    animations = [s for s in SCENES if s.animation is not None]
    assert len(stills) >= 8 and len(animations) >= 2
    assert any(sdflang.compile(s.path.read_text()).scene.dim == 2 for s in stills)  # the 2D logo


@pytest.mark.parametrize("scene", SCENES, ids=lambda s: s.name)
def test_scene_compiles_without_warnings_and_passes_glslang(scene):
    result = showcase.compiled(scene)
    assert result.diagnostics == ()
    if validate.glslang_available():
        validation = validate.validate_result(result)
        assert validation.ok, validation.log


@pytest.mark.skipif(webgl.chromium_path() is None, reason="chromium is not installed")
@pytest.mark.parametrize("scene", SCENES, ids=lambda s: s.name)
def test_scene_renders_in_webgl2_as_in_moderngl(scene):
    result = showcase.compiled(scene)
    inputs = gl.ShadertoyInputs(time=1.0)
    browser = webgl.render_webgl(result.glsl, SMALL, inputs, result.source_map).pixels[..., :3].astype(int)
    native = gl.render_shadertoy(result.glsl, SMALL, inputs)[..., :3].astype(int)
    difference = np.abs(browser - native)
    assert difference.mean() < 2.0 and (difference.max(axis=-1) <= 8).mean() >= 0.98


@pytest.mark.parametrize("scene", [s for s in SCENES if s.animation is None], ids=lambda s: s.name)
def test_still_is_a_picture_not_a_flat_field(scene):
    pixels = showcase.still_pixels(scene, SMALL)
    colours = np.unique(pixels[..., :3].reshape(-1, 3) // 8, axis=0)
    assert len(colours) > 25


def test_an_animation_moves():
    scene = next(s for s in SCENES if s.animation is not None)
    first, later = (showcase.still_pixels(scene, SMALL, time).astype(int) for time in (0.0, 1.0))
    assert (np.abs(first - later).max(axis=-1) > 10).mean() > 0.02


def test_the_page_lists_every_scene_with_its_picture():
    page = showcase.PAGE.read_text(encoding="utf-8")
    assert page == showcase.page(SCENES), "run python scripts/render_showcase.py --page"
    for scene in SCENES:
        assert f"showcase/{scene.image.name}" in page and scene.image.exists(), scene.name
