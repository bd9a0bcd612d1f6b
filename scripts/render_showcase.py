#!/usr/bin/env python3
"""Render the showcase (examples/showcase/) into docs/showcase/ and write docs/showcase.md.

Each still scene becomes ``docs/showcase/NAME.jpg`` at 1280x720 (JPEG, to keep the folder
small; the scenes state their own anti-aliasing); each scene with a header line
``// animation: --duration S --fps F`` becomes ``docs/showcase/NAME.gif`` at 288x162 through
``sdflang render --duration`` (:mod:`sdflang.frame_export`). The page lists them in file
order with each scene's first comment line as its caption.

Usage::

    python scripts/render_showcase.py                 # render everything, rewrite the page
    python scripts/render_showcase.py --size 320x180  # smaller stills (a quick look)
    python scripts/render_showcase.py --page          # only rewrite docs/showcase.md
"""

from __future__ import annotations

import argparse
import io
import re
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SHOWCASE = ROOT / "examples" / "showcase"
OUT = ROOT / "docs" / "showcase"
PAGE = ROOT / "docs" / "showcase.md"
STILL_SIZE = (1280, 720)
ANIMATION_SIZE = (288, 162)
JPEG_QUALITY = 88
ANIMATION_LINE = re.compile(r"^//\s*animation:\s*--duration\s+(\S+)\s+--fps\s+(\S+)\s*$")


@dataclass(frozen=True)
class Scene:
    path: Path

    @property
    def name(self) -> str:
        return self.path.stem

    @property
    def caption(self) -> str:
        first = self.path.read_text(encoding="utf-8").splitlines()[0]
        return re.sub(r"^//\s*(Showcase( animation)?:\s*)?", "", first).strip()

    @property
    def animation(self):
        """(duration, fps) from the scene's ``// animation:`` line, or None for a still."""
        for line in self.path.read_text(encoding="utf-8").splitlines():
            match = ANIMATION_LINE.match(line)
            if match:
                return float(match.group(1)), float(match.group(2))
        return None

    @property
    def image(self) -> Path:
        return OUT / (self.name + (".gif" if self.animation else ".jpg"))


def scenes() -> list[Scene]:
    return [Scene(path) for path in sorted(SHOWCASE.glob("*.sdf"))]


def compiled(scene: Scene):
    import sdflang

    return sdflang.compile(scene.path.read_text(encoding="utf-8"), filename=f"examples/showcase/{scene.path.name}")


def still_pixels(scene: Scene, size=STILL_SIZE, time: float = 0.0):
    from sdflang.render import render_result

    return render_result(compiled(scene), size=size, time=time)


def jpeg_bytes(pixels) -> bytes:
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(pixels[..., :3]).save(buffer, format="JPEG", quality=JPEG_QUALITY, optimize=True)
    return buffer.getvalue()


def gif_bytes(scene: Scene, size=ANIMATION_SIZE) -> bytes:
    from sdflang import frame_export
    from sdflang.render import render_frames

    duration, fps = scene.animation
    animation = frame_export.animation(0.0, duration, fps)
    frames = render_frames(compiled(scene), size, animation.times())
    return frame_export.gif_bytes(frames, fps)


def page(items: list[Scene]) -> str:
    lines = [
        "# Showcase",
        "",
        "Scenes written in sdflang to show what the default modern look and the `look(...)` effects",
        "give: anti-aliasing (`look(aa: 2)`), ambient occlusion (`look(ao: on)`), soft shadows, fog",
        "and sky, filtered ground patterns, highlights of their own colour, the clean 2D view, and",
        "cameras and lights that move with time. Each picture links to its scene; every scene compiles",
        "without warnings and passes glslang and WebGL2 (tests/test_showcase.py).",
        "",
        "Regenerate with `python scripts/render_showcase.py` (stills at 1280x720, animations as GIFs",
        "through `sdflang render SCENE --duration S --fps F -o OUT.gif`).",
        "",
    ]
    for scene in items:
        source = f"../examples/showcase/{scene.path.name}"
        image = f"showcase/{scene.image.name}"
        kind = "animation" if scene.animation else "still"
        lines += [f"## {scene.name.replace('_', ' ')}", "",
                  f"[![{scene.caption}]({image})]({source})", "",
                  f"*{scene.caption}* ({kind}; [`examples/showcase/{scene.path.name}`]({source}))", ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--size", default="1280x720", help="the stills' WIDTHxHEIGHT (default 1280x720)")
    parser.add_argument("--page", action="store_true", help="only rewrite docs/showcase.md")
    parser.add_argument("names", nargs="*", help="only these scenes (file names without .sdf)")
    args = parser.parse_args(argv)
    width, height = (int(v) for v in args.size.lower().split("x"))
    items = scenes()
    if not args.page:
        OUT.mkdir(parents=True, exist_ok=True)
        for scene in items:
            if args.names and scene.name not in args.names:
                continue
            data = gif_bytes(scene) if scene.animation else jpeg_bytes(still_pixels(scene, (width, height)))
            scene.image.write_bytes(data)
            print(f"{scene.path.relative_to(ROOT)} -> {scene.image.relative_to(ROOT)} ({len(data)} bytes)")
    PAGE.write_text(page(items), encoding="utf-8")
    print(f"wrote {PAGE.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
