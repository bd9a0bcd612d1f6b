"""Every example under examples/ (the thesis figures included) compiles, passes glslang and renders.

Renders are small (80 x 60: the rows nearest the centre then pass within 0.01 of the
middle, which the thin line and segment of figure 5.18 need) and go through the same
path as ``sdflang render`` and scripts/render_gallery.py, with the images a scene names
on its ``// render:`` line. A float framebuffer keeps NaN visible; the byte render must
show something besides the background. The committed gallery must be up to date.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sdflang
from sdflang import gl, render, validate

from project_scripts import load_script

ROOT = Path(__file__).parent.parent
EXAMPLES = sorted((ROOT / "examples").rglob("*.sdf"))
SIZE = (80, 60)


gallery = load_script("render_gallery")


def _name(path: Path) -> str:
    return str(path.relative_to(ROOT / "examples"))


def test_examples_include_the_thesis_figures():
    assert any(path.parent.name == "thesis" for path in EXAMPLES)


@pytest.mark.parametrize("path", EXAMPLES, ids=_name)
def test_example_compiles_and_glslang_accepts_it(path):
    result = sdflang.compile(path.read_text(), filename=str(path))
    assert not [d for d in result.diagnostics if d.severity == "error"]
    validation = validate.validate_result(result)
    assert validation.ok, validation.log


@pytest.mark.parametrize("path", EXAMPLES, ids=_name)
def test_example_renders_finite_and_shows_its_scene(path):
    result = sdflang.compile(path.read_text(), filename=str(path))
    images = gallery.render_options(path)
    channels = [render.load_image(str(images[i])) if i in images else None for i in range(4)]
    used = render.channels_used(result.glsl)
    inputs = gl.ShadertoyInputs(time=gallery.TIME, channels=[
        channels[i] if channels[i] is not None else (render.default_texture(i) if i in used else None)
        for i in range(4)])
    raw = gl.render_shadertoy(result.glsl, SIZE, inputs, float_output=True)
    assert np.all(np.isfinite(raw)), f"{np.count_nonzero(~np.isfinite(raw))} non-finite channel values"
    assert np.all(raw[..., 3] == 1.0)

    pixels = gallery.render_pixels(path, size=SIZE)
    assert pixels.shape == (SIZE[1], SIZE[0], 4)
    background = np.round(np.asarray(result.scene.settings.marcher.background) * 255)
    if result.scene.dim == 2:
        assert len(np.unique(pixels[..., :3].reshape(-1, 3), axis=0)) > 2  # a field, not a flat colour
    else:
        shown = np.any(np.abs(pixels[..., :3].astype(int) - background) > 2, axis=-1)
        assert shown.sum() >= 10, "the picture is background everywhere"


def test_render_lines_name_existing_images():
    for path in EXAMPLES:
        for image in gallery.render_options(path).values():
            assert image.is_file(), f"{path.name} names {image}"


def test_gallery_pages_and_pictures_are_up_to_date():
    completed = subprocess.run([sys.executable, str(ROOT / "scripts" / "render_gallery.py"), "--check"],
                               capture_output=True, text=True)
    assert completed.returncode == 0, f"{completed.stderr}run: python scripts/render_gallery.py"


def test_gallery_page_links_every_example_and_its_small_picture():
    page = (ROOT / "docs" / "gallery.md").read_text()
    for path in EXAMPLES:
        relative = path.relative_to(ROOT / "examples")
        picture = ROOT / "docs" / "gallery" / relative.with_suffix(".png")
        assert f"(../examples/{relative.as_posix()})" in page
        assert f"(gallery/{relative.with_suffix('.png').as_posix()})" in page
        assert picture.stat().st_size < gallery.MAX_PNG_BYTES
    readme = (ROOT / "README.md").read_text()
    assert readme.count(gallery.START) == 1 and readme.count(gallery.END) == 1


@pytest.mark.parametrize("path", EXAMPLES, ids=_name)
def test_every_gallery_caption_is_a_sentence_of_its_own(path):
    """The caption is the first sentence of the scene's header comment, never the file name."""
    title = gallery.Example(path.relative_to(ROOT)).title
    assert title != path.stem, f"{_name(path)} has no header comment: its caption is its file name"
    assert title[0].isupper() and title.endswith("."), f"{_name(path)}: {title!r} is not a sentence"
    assert len(title.split()) >= 5, title


def test_the_revolved_ring_is_seen_from_above_not_edge_on():
    # revolve turns the profile about Y: the ring lies in the plane y = 0. Edge-on (the view
    # along that plane) it looks like a flat capsule; 30 degrees above it, the hole shows.
    camera = sdflang.compile((ROOT / "examples" / "revolve_extrude.sdf").read_text()).scene.settings.camera
    view = np.subtract(camera.target, camera.eye)
    elevation = np.degrees(np.arcsin(abs(view[1]) / np.linalg.norm(view)))
    assert elevation >= 30, f"the camera looks at the ring from {elevation:.1f} degrees above its plane"
