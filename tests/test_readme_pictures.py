"""The README's pictures show what they are for.

* The hero, its first picture, is ``examples/hero.sdf`` as ``sdflang render`` draws it: a
  scene with a floor, stated camera, lights with soft shadows, several materials, a
  texture and a background that is not black, with the background and the floor in view.
* The design card is the syntax example: the README shows the file and its ``sceneSDF``
  as the compiler writes them, and both of its shapes are seen (the sphere of id 1 is red).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from PIL import Image

import sdflang
from sdflang import cli
from sdflang.render import render_result

from project_scripts import load_script

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
DESIGN_CARD = ROOT / "examples" / "design_card.sdf"


render_docs = load_script("render_docs")


def test_the_readmes_first_picture_is_the_hero():
    first = re.search(r"!\[[^\]]*\]\(([^)]+)\)", README.read_text(encoding="utf-8"))
    assert first[1] == "docs/images/hero.png"


def test_the_hero_picture_is_the_hero_scenes_render():
    scene = render_docs.HERO_SCENE.read_text(encoding="utf-8")
    with Image.open(render_docs.HERO_IMAGE) as image:
        shown = np.asarray(image.convert("RGB")).astype(int)
    drawn = render_docs.render_scene(scene, render_docs.HERO_SIZE, "examples/hero.sdf", render_docs.HERO_SCENE.parent)
    assert shown.shape == drawn[..., :3].shape
    assert np.mean(np.abs(shown - drawn[..., :3].astype(int))) < 1.0, "run python scripts/render_docs.py"


def test_the_hero_scene_uses_what_the_renderer_offers():
    result = sdflang.compile(render_docs.HERO_SCENE.read_text(encoding="utf-8"))
    assert result.diagnostics == ()
    settings = result.scene.settings
    assert any(light.shadow == "soft" for light in settings.lights) and len(settings.lights) >= 2
    assert len(settings.materials) >= 4 and any(m.texture is not None for m in settings.materials)
    assert settings.camera.eye != (0.0, 0.0, -1.0)
    background = np.asarray(settings.marcher.background)
    assert background.max() > 0.3
    with Image.open(render_docs.HERO_IMAGE) as image:
        pixels = np.asarray(image.convert("RGB")).astype(int)
    sky = np.all(np.abs(pixels - np.round(background * 255)) <= 1, axis=-1)
    assert 0.02 < sky.mean() < 0.5  # the background is in view, and the scene fills most of the frame
    colours = np.unique(pixels.reshape(-1, 3) // 16, axis=0)
    assert len(colours) > 40  # shading, shadows and several materials, not a flat shape


def readme_blocks(kind: str) -> list[str]:
    return re.findall(rf"^```{kind}\n(.*?)^```$", README.read_text(encoding="utf-8"), re.M | re.S)


def test_the_readme_shows_the_design_card_and_its_scene_sdf_as_compiled(tmp_path, monkeypatch):
    assert readme_blocks("sdf")[0] == DESIGN_CARD.read_text(encoding="utf-8")
    monkeypatch.chdir(ROOT)
    output = tmp_path / "card.glsl"
    assert cli.main(["compile", "--target", "sdf", "examples/design_card.sdf", "-o", str(output)]) == 0
    assert readme_blocks("glsl")[0] in output.read_text(encoding="utf-8")


def test_the_design_card_is_one_scene_line():
    lines = [line for line in DESIGN_CARD.read_text(encoding="utf-8").splitlines() if not line.startswith("//")]
    assert len(lines) == 1


def test_both_shapes_of_the_design_card_are_seen():
    pixels = render_result(sdflang.compile(DESIGN_CARD.read_text(encoding="utf-8")), size=(160, 90))
    rgb = pixels[..., :3].astype(int)
    red = (rgb[..., 0] > 3 * rgb[..., 1]) & (rgb[..., 0] > 3 * rgb[..., 2])  # id 1's default red, shaded
    grey = (rgb.min(axis=-1) > 20) & (rgb.max(axis=-1) - rgb.min(axis=-1) < 6)  # id 0's white, shaded
    assert red.sum() > 300, f"the sphere shows on {red.sum()} pixels"
    assert grey.sum() > 300, f"the box shows on {grey.sum()} pixels"
