#!/usr/bin/env python3
"""Render every example scene into docs/gallery/ and regenerate the gallery pages.

For each ``examples/**/*.sdf`` this renders one PNG (``docs/gallery/<same path>.png``)
through the same pipeline as ``sdflang render`` (the shadertoy target, run headlessly on
moderngl), then writes ``docs/gallery.md`` (a table of the pictures, each linked to its
scene file) and the README's gallery section, between the marker comments
``<!-- gallery:start -->`` and ``<!-- gallery:end -->`` (appended when absent).

Usage::

    python scripts/render_gallery.py            # render everything, rewrite the pages
    python scripts/render_gallery.py --pages    # only rewrite the pages from the PNGs there
    python scripts/render_gallery.py --check    # exit 1 if the pages are not up to date

Renders are deterministic for a given GL driver: fixed size, time and textures. A scene
that needs particular images names them in a header line of its own,
``// render: --channel0 textures/black.png`` (paths relative to the scene file, the
options of ``sdflang render``); every other textured scene gets ``sdflang render``'s
default textures.
"""

from __future__ import annotations

import argparse
import io
import re
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
GALLERY = ROOT / "docs" / "gallery"
PAGE = ROOT / "docs" / "gallery.md"
README = ROOT / "README.md"
START, END = "<!-- gallery:start -->", "<!-- gallery:end -->"
RENDER_LINE = re.compile(r"^\s*//\s*render:\s*(.*)$")
CHANNEL_OPTION = re.compile(r"--channel[0-3]")

SIZE = (320, 180)
TIME = 1.0  # for the animated examples
COLUMNS = 3
MAX_PNG_BYTES = 100_000
# The README shows these (the rest is one click away, in docs/gallery.md).
README_PICKS = (
    "thesis/fig05_13_subtraction.sdf",
    "thesis/fig05_27_twist.sdf",
    "thesis/fig07_01_materials.sdf",
)


@dataclass(frozen=True)
class Example:
    source: Path  # relative to the repository root

    @property
    def key(self) -> str:
        return self.source.relative_to("examples").as_posix()

    @property
    def image(self) -> Path:
        return (GALLERY / self.key).with_suffix(".png").relative_to(ROOT)

    @property
    def title(self) -> str:
        """The first sentence of the file's header comment (its leading ``//`` lines)."""
        words = []
        for line in (ROOT / self.source).read_text(encoding="utf-8").splitlines():
            text = line.strip()
            if not text.startswith("//"):
                break
            words.append(text.lstrip("/").strip())
        header = " ".join(w for w in words if w)
        sentence = re.split(r"(?<=\.)\s", header, maxsplit=1)[0] if header else ""
        return sentence or self.source.stem


def examples() -> list[Example]:
    return [Example(path.relative_to(ROOT)) for path in sorted(EXAMPLES.rglob("*.sdf"))]


def render_options(path: Path) -> dict[int, Path]:
    """The images named by the scene's ``// render: --channelN IMAGE`` lines: channel -> path."""
    channels = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        match = RENDER_LINE.match(line)
        if not match:
            continue
        words = match.group(1).split()
        if len(words) % 2 or any(not CHANNEL_OPTION.fullmatch(w) for w in words[::2]):
            raise ValueError(f"{path}: a render line takes --channelN IMAGE pairs, got {match.group(1)!r}")
        for option, image in zip(words[::2], words[1::2]):
            channels[int(option[-1])] = path.parent / image
    return channels


def render_pixels(path: Path, size=SIZE, time: float = TIME):
    """The scene file drawn as ``sdflang render`` draws it: (H, W, 4) uint8, top row first."""
    import sdflang
    from sdflang import render

    result = sdflang.compile(path.read_text(encoding="utf-8"), filename=str(path))  # imports beside it
    images = render_options(path)
    channels = [render.load_image(str(images[i])) if i in images else None for i in range(4)]
    return render.render_result(result, size=size, time=time, channels=channels)


def render_png(example: Example) -> bytes:
    """The example rendered through sdflang's render pipeline, as PNG bytes."""
    from PIL import Image

    pixels = render_pixels(ROOT / example.source)
    buffer = io.BytesIO()
    Image.fromarray(pixels[..., :3]).save(buffer, format="PNG", optimize=True)
    return buffer.getvalue()


def _cell(example: Example, page_folder: Path) -> str:
    image = Path(_relative(ROOT / example.image, page_folder))
    source = Path(_relative(ROOT / example.source, page_folder))
    name = example.source.name
    return f'[![{name}]({image.as_posix()})]({source.as_posix()})<br>[`{name}`]({source.as_posix()}): {_escape(example.title)}'


def _relative(path: Path, folder: Path) -> str:
    import os

    return os.path.relpath(path, folder)


def _escape(text: str) -> str:
    return text.replace("|", "\\|")


def table(items: list[Example], page_folder: Path) -> str:
    rows = [items[i:i + COLUMNS] for i in range(0, len(items), COLUMNS)]
    header = "| " + " | ".join([" "] * COLUMNS) + " |\n|" + "---|" * COLUMNS + "\n"
    body = ""
    for row in rows:
        cells = [_cell(example, page_folder) for example in row] + [" "] * (COLUMNS - len(row))
        body += "| " + " | ".join(cells) + " |\n"
    return header + body


def gallery_page(items: list[Example]) -> str:
    thesis = [e for e in items if e.key.startswith("thesis/")]
    others = [e for e in items if not e.key.startswith("thesis/")]
    text = (
        "# Gallery\n\n"
        "<!-- Generated by scripts/render_gallery.py from examples/; do not edit by hand. -->\n\n"
        f"Every example scene, rendered by `sdflang render` at {SIZE[0]}x{SIZE[1]}. "
        "Click a picture for its scene file.\n\n"
    )
    if thesis:
        text += (
            "## The thesis, figure by figure\n\n"
            "One scene per figure of the thesis *Funciones de distancia con signo* (\"Signed distance functions\"; "
            "Lukas Häring García, Universidad de Granada, 2019-2020), chapters 1 and 3 to 7; "
            "each file's header comment names the figure, what it shows, the thesis's parameters, and where "
            "the thesis's own listing is wrong.\n\n" + table(thesis, PAGE.parent) + "\n"
        )
    if others:
        text += "## Other examples\n\n" + table(others, PAGE.parent)
    return text


def readme_section(items: list[Example]) -> str:
    by_key = {e.key: e for e in items}
    picks = [by_key[key] for key in README_PICKS if key in by_key] or items[:COLUMNS]
    return (
        f"{START}\n## Gallery\n\n"
        f"{len(items)} example scenes, among them the figures of the thesis, rendered by "
        "`sdflang render`: see [docs/gallery.md](docs/gallery.md). A few of them:\n\n"
        + table(picks, ROOT)
        + f"\n{END}"
    )


def with_readme_section(readme: str, section: str) -> str:
    if START in readme and END in readme:
        before, rest = readme.split(START, 1)
        _, after = rest.split(END, 1)
        return before + section + after
    return readme.rstrip("\n") + "\n\n" + section + "\n"


def pages(items: list[Example]) -> dict[Path, str]:
    return {
        PAGE: gallery_page(items),
        README: with_readme_section(README.read_text(encoding="utf-8"), readme_section(items)),
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--pages", action="store_true", help="only rewrite docs/gallery.md and the README section")
    mode.add_argument("--check", action="store_true", help="exit 1 if the pages or pictures are missing or stale")
    args = parser.parse_args(argv)
    items = examples()
    if args.check:
        stale = [str(path.relative_to(ROOT)) for path, text in pages(items).items()
                 if not path.exists() or path.read_text(encoding="utf-8") != text]
        stale += [str(e.image) for e in items if not (ROOT / e.image).exists()]
        for name in stale:
            print(f"render_gallery: out of date: {name}", file=sys.stderr)
        return 1 if stale else 0
    if not args.pages:
        for example in items:
            data = render_png(example)
            if len(data) > MAX_PNG_BYTES:
                print(f"render_gallery: {example.image} is {len(data)} bytes (> {MAX_PNG_BYTES})", file=sys.stderr)
                return 1
            target = ROOT / example.image
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(data)
            print(f"{example.source} -> {example.image} ({len(data)} bytes)")
    for path, text in pages(items).items():
        path.write_text(text, encoding="utf-8")
        print(f"wrote {path.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
