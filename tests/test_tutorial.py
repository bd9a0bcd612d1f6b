"""docs/tutorial.md: nine steps from a first sphere to a lit, shadowed, textured, moving scene.

Every ``sdf`` block of the tutorial is compiled by sdflang for both targets and must give
no diagnostic at all; each step shows the picture ``scripts/render_docs.py`` renders from
its block, and the committed picture is that render (as the README's rendering section is
checked: the mean difference under 1 of 255, GPU rounding aside).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import sdflang
from sdflang.diagnostics import CompileError

from project_scripts import load_script

ROOT = Path(__file__).resolve().parent.parent
TUTORIAL = ROOT / "docs" / "tutorial.md"


render_docs = load_script("render_docs")
STEPS = render_docs.tutorial_steps()
TOPICS = ("sphere", "combining", "transforms", "smooth", "materials", "lights", "soft shadows", "texture", "moving",
          "functions")


def compile_step(scene: str) -> list:
    """Both targets' diagnostics of a tutorial block; a broken block raises CompileError."""
    diagnostics = []
    for target in ("shadertoy", "sdf"):
        diagnostics += sdflang.compile(scene, target=target, filename="scene.sdf").diagnostics
    return diagnostics


def _step_id(step) -> str:
    return f"{step.number:02d}-{step.title}"


def test_the_steps_are_numbered_in_order_and_cover_the_topics():
    assert [s.number for s in STEPS] == list(range(1, len(TOPICS) + 1))
    for step, topic in zip(STEPS, TOPICS):
        assert topic in step.title.lower(), (step.title, topic)


@pytest.mark.parametrize("step", STEPS, ids=_step_id)
def test_every_block_compiles_without_a_diagnostic(step):
    assert compile_step(step.scene) == []


def test_a_broken_block_fails_the_check():
    text = TUTORIAL.read_text(encoding="utf-8")
    broken = text.replace("sphere(0.2)\n", "sphere(raduis)\n", 1)
    assert broken != text
    with pytest.raises(CompileError):
        compile_step(render_docs.tutorial_steps(broken)[0].scene)


@pytest.mark.parametrize("step", STEPS, ids=_step_id)
def test_every_step_shows_its_own_picture(step):
    relative = step.image.relative_to(TUTORIAL.parent).as_posix()
    assert f"]({relative})" in step.text, f"step {step.number} does not show {relative}"
    with Image.open(step.image) as image:
        shown = np.asarray(image.convert("RGB")).astype(int)
    drawn = render_docs.render_scene(step.scene, render_docs.STEP_SIZE, "scene.sdf")[..., :3].astype(int)
    assert shown.shape == drawn.shape
    assert np.mean(np.abs(shown - drawn)) < 1.0, f"{step.image.name} is stale: run python scripts/render_docs.py"


def test_the_last_scene_is_lit_shadowed_textured_and_moving():
    last = STEPS[-1].scene
    settings = sdflang.compile(last).scene.settings
    assert settings.lights and any(light.shadow == "soft" for light in settings.lights)
    assert any(m.texture is not None for m in settings.materials)
    assert settings.camera.eye != (0.0, 0.0, -1.0)
    still = render_docs.render_scene(last, (96, 54), "scene.sdf")
    from sdflang import render

    result = sdflang.compile(last)
    images = render_docs.channel_images(last)
    later = render.render_result(result, size=(96, 54), time=2.5,
                                 channels=[render.load_image(str(images[0])), None, None, None])
    assert np.abs(still.astype(int) - later.astype(int)).max() > 50  # time moves the geometry


def test_the_script_check_mode_sees_every_picture():
    assert render_docs.main(["--check"]) == 0
