#!/usr/bin/env python3
"""Render the pictures of the hand-written docs: the README's hero and the tutorial's steps.

* ``docs/images/hero.png``: ``examples/hero.sdf`` at 640x360, the README's first picture;
* ``docs/images/tutorial/NN.png``: the ``sdf`` block of step NN of ``docs/tutorial.md``
  (steps are its ``## N. Title`` sections, one scene each), at 480x270;
* ``examples/textures/stone.png``: the cobblestone texture the docs bind to ``iChannel0``,
  drawn here from a fixed seed (``--texture`` rewrites it).

Every picture goes through ``sdflang render``'s own pipeline (the shadertoy target, headless
moderngl) at iTime = 1. A tutorial block can name images as the gallery's scenes do, with a
line ``// render: --channel0 examples/textures/stone.png`` (paths from the repository root).

Usage::

    python scripts/render_docs.py              # render the hero and every tutorial step
    python scripts/render_docs.py 3 7          # only tutorial steps 3 and 7
    python scripts/render_docs.py --check      # exit 1 if a picture is missing
    python scripts/render_docs.py --texture    # rewrite examples/textures/stone.png
"""

from __future__ import annotations

import argparse
import io
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
TUTORIAL = ROOT / "docs" / "tutorial.md"
TUTORIAL_IMAGES = ROOT / "docs" / "images" / "tutorial"
HERO_SCENE = ROOT / "examples" / "hero.sdf"
HERO_IMAGE = ROOT / "docs" / "images" / "hero.png"
STONE = ROOT / "examples" / "textures" / "stone.png"

HERO_SIZE = (640, 360)
STEP_SIZE = (480, 270)
TIME = 1.0
STEP_HEADING = re.compile(r"^## (\d+)\. (.+)$", re.M)
SDF_BLOCK = re.compile(r"^```sdf\n(.*?)^```$", re.M | re.S)
RENDER_LINE = re.compile(r"^\s*//\s*render:\s*(.*)$", re.M)


@dataclass(frozen=True)
class Step:
    number: int
    title: str
    scene: str  # the step's sdf block
    text: str  # the whole section, heading included

    @property
    def image(self) -> Path:
        return TUTORIAL_IMAGES / f"{self.number:02d}.png"


def tutorial_steps(text: str | None = None) -> list[Step]:
    """The tutorial's ``## N. Title`` sections, each with its one ``sdf`` block."""
    text = TUTORIAL.read_text(encoding="utf-8") if text is None else text
    headings = list(STEP_HEADING.finditer(text))
    steps = []
    for heading, following in zip(headings, headings[1:] + [None]):
        section = text[heading.start():following.start() if following else len(text)]
        blocks = SDF_BLOCK.findall(section)
        if len(blocks) != 1:
            raise ValueError(f"tutorial step {heading[1]} has {len(blocks)} sdf blocks; each step has one")
        steps.append(Step(int(heading[1]), heading[2].strip(), blocks[0], section))
    return steps


def channel_images(scene: str, base: Path = ROOT) -> dict[int, Path]:
    """The images a scene's ``// render: --channelN IMAGE`` lines name, from ``base``: the
    repository root for the tutorial's blocks, the scene's folder for a scene file."""
    images = {}
    for options in RENDER_LINE.findall(scene):
        words = options.split()
        if len(words) % 2 or not all(re.fullmatch(r"--channel[0-3]", w) for w in words[::2]):
            raise ValueError(f"a render line takes --channelN IMAGE pairs, got {options!r}")
        images.update({int(option[-1]): base / image for option, image in zip(words[::2], words[1::2])})
    return images


def render_scene(scene: str, size: tuple[int, int], filename: str, base: Path = ROOT) -> np.ndarray:
    """The scene as ``sdflang render`` draws it at iTime = TIME: (H, W, 4) uint8, top row first."""
    import sdflang
    from sdflang import render

    result = sdflang.compile(scene, filename=filename)
    images = channel_images(scene, base)
    channels = [render.load_image(str(images[i])) if i in images else None for i in range(4)]
    return render.render_result(result, size=size, time=TIME, channels=channels)


def png_bytes(pixels: np.ndarray) -> bytes:
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(pixels[..., :3]).save(buffer, format="PNG", optimize=True)
    return buffer.getvalue()


def stone_texture(size: int = 128, cells: int = 14, seed: int = 7) -> np.ndarray:
    """Grey cobblestones: Voronoi cells of a torus (so the texture tiles), each stone its own
    shade, darker mortar between them. (size, size, 3) uint8."""
    rng = np.random.default_rng(seed)
    centres = rng.uniform(0, size, (cells, 2))
    shades = rng.uniform(0.45, 0.75, cells)
    tints = rng.uniform(-0.04, 0.04, (cells, 1)) * np.array([1.0, 0.3, -0.8])
    rows, columns = np.mgrid[0:size, 0:size].astype(np.float64)
    offsets = np.stack([rows[..., None] - centres[:, 0], columns[..., None] - centres[:, 1]], axis=-1)
    offsets = (offsets + size / 2) % size - size / 2  # the nearest copy of each centre on the torus
    distances = np.linalg.norm(offsets, axis=-1)
    order = np.argsort(distances, axis=-1)
    nearest = np.take_along_axis(distances, order[..., :1], axis=-1)[..., 0]
    second = np.take_along_axis(distances, order[..., 1:2], axis=-1)[..., 0]
    stone = order[..., 0]
    edge = np.clip((second - nearest) / 4.0, 0.0, 1.0)  # 0 at the mortar line, 1 well inside a stone
    colour = (shades[stone][..., None] + tints[stone]) * (0.35 + 0.65 * np.sqrt(edge))[..., None]
    colour *= 1.0 - 0.25 * (nearest / (nearest + second))[..., None]  # stones rounder in the middle
    return np.round(np.clip(colour, 0.0, 1.0) * 255).astype(np.uint8)


def write(path: Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)
    print(f"wrote {path.relative_to(ROOT)} ({len(data)} bytes)")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("steps", nargs="*", type=int, help="only these tutorial steps (default: all, and the hero)")
    parser.add_argument("--check", action="store_true", help="exit 1 if a picture is missing")
    parser.add_argument("--texture", action="store_true", help="rewrite examples/textures/stone.png")
    args = parser.parse_args(argv)
    if args.texture:
        write(STONE, png_bytes(stone_texture()))
        return 0
    steps = tutorial_steps()
    if args.check:
        missing = [p for p in [HERO_IMAGE, STONE, *(s.image for s in steps)] if not p.exists()]
        for path in missing:
            print(f"render_docs: missing {path.relative_to(ROOT)}", file=sys.stderr)
        return 1 if missing else 0
    if not args.steps:
        hero = render_scene(HERO_SCENE.read_text(encoding="utf-8"), HERO_SIZE, "examples/hero.sdf", HERO_SCENE.parent)
        write(HERO_IMAGE, png_bytes(hero))
    for step in steps:
        if not args.steps or step.number in args.steps:
            write(step.image, png_bytes(render_scene(step.scene, STEP_SIZE, f"tutorial-{step.number}.sdf")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
