"""``sdflang render --duration S --fps F``: an animation's frames, written as a GIF, an MP4 or PNG files.

The output's kind comes from its name: ``.gif`` (Pillow, an adaptive palette per frame,
looping), ``.mp4`` (H.264 through the optional package imageio-ffmpeg, which carries an
ffmpeg binary: ``pip install "sdflang[video]"``) or a name with a ``%d``-style field such as
``frames/%04d.png`` (one PNG per frame, numbered from 0). What is missing for the kind asked
for (the encoder, the folder) is found before any frame is rendered.

Frame ``i`` is drawn at ``iTime = start + i / fps`` and ``iFrame = i``, by one GL program
compiled once (:func:`sdflang.render.render_frames`). Every file is written by the rule of
:mod:`sdflang.output_files`.
"""

from __future__ import annotations

import io
import os
import re
import tempfile
from dataclasses import dataclass
from typing import Callable, Iterable

import numpy as np

from .output_files import write_file

GIF, MP4, PNG_SEQUENCE = "gif", "mp4", "png sequence"
_FIELD = re.compile(r"%0?\d*d")
MAX_FRAMES = 100000


class ExportError(ValueError):
    """An animation that cannot be written as asked (bad usage: exit 2), found before rendering."""


@dataclass(frozen=True)
class Animation:
    """What to render: ``count`` frames from ``start`` seconds at ``fps`` frames per second."""

    start: float
    duration: float
    fps: float

    @property
    def count(self) -> int:
        return int(round(self.duration * self.fps))

    def times(self) -> list[float]:
        return [self.start + i / self.fps for i in range(self.count)]


def animation(start: float, duration: float, fps: float) -> Animation:
    """The animation of ``--time``, ``--duration`` and ``--fps``; ExportError when it has no frame or too many."""
    if not (duration > 0 and np.isfinite(duration)):
        raise ExportError(f"--duration must be a positive number of seconds, not {duration:g}")
    if not (fps > 0 and np.isfinite(fps)):
        raise ExportError(f"--fps must be a positive number of frames per second, not {fps:g}")
    result = Animation(start, duration, fps)
    if result.count < 1:
        raise ExportError(f"--duration {duration:g} at --fps {fps:g} is less than one frame")
    if result.count > MAX_FRAMES:
        raise ExportError(f"--duration {duration:g} at --fps {fps:g} is {result.count} frames; at most {MAX_FRAMES}")
    return result


def is_numbered(path: str) -> bool:
    """Whether ``path`` has a ``%d``-style field for a frame's number (frames/%04d.png)."""
    return _FIELD.search(path) is not None


def output_kind(path: str) -> str:
    """GIF, MP4 or PNG_SEQUENCE by the name; ExportError for any other."""
    if is_numbered(path):
        if not path.lower().endswith(".png"):
            raise ExportError(f"-o {path}: a numbered sequence of frames is written as PNG files, e.g. frames/%04d.png")
        return PNG_SEQUENCE
    extension = os.path.splitext(path)[1].lower()
    if extension == ".gif":
        return GIF
    if extension == ".mp4":
        return MP4
    raise ExportError(f"-o {path}: an animation is written as out.gif, out.mp4 or frames/%04d.png "
                      "(a name with a %d field for the frame's number)")


def frame_path(pattern: str, index: int) -> str:
    return _FIELD.sub(lambda match: match.group(0) % index, pattern, count=1)


def check_encoder(kind: str) -> None:
    """ExportError when what writes ``kind`` is not installed (MP4 needs imageio-ffmpeg)."""
    if kind != MP4:
        return
    try:
        import imageio_ffmpeg
        imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError) as error:
        raise ExportError("writing MP4 needs the package imageio-ffmpeg (it carries ffmpeg): "
                          f'pip install "sdflang[video]" ({error})') from None


def gif_bytes(frames: Iterable[np.ndarray], fps: float) -> bytes:
    from PIL import Image

    images = [Image.fromarray(np.ascontiguousarray(pixels[..., :3]), "RGB").quantize(
        colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE) for pixels in frames]
    buffer = io.BytesIO()
    images[0].save(buffer, format="GIF", save_all=True, append_images=images[1:], loop=0,
                   duration=max(int(round(1000.0 / fps)), 10), disposal=1, optimize=False)
    return buffer.getvalue()


def _mp4_bytes(frames: Iterable[np.ndarray], fps: float, size: tuple[int, int]) -> bytes:
    import imageio_ffmpeg

    width, height = size
    handle, temporary = tempfile.mkstemp(suffix=".mp4")
    os.close(handle)
    try:
        # yuv420p wants even sides: ffmpeg pads an odd side by a row or column (macro_block_size=1:
        # imageio-ffmpeg's own resizing to even sides, and its warning, are off).
        writer = imageio_ffmpeg.write_frames(temporary, (width, height), fps=fps, codec="libx264", quality=8,
                                             pix_fmt_out="yuv420p", macro_block_size=1,
                                             output_params=["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
        writer.send(None)
        for pixels in frames:
            writer.send(np.ascontiguousarray(pixels[..., :3]))
        writer.close()
        with open(temporary, "rb") as video:
            return video.read()
    finally:
        os.unlink(temporary)


def export(path: str, kind: str, frames: Iterable[np.ndarray], fps: float, size: tuple[int, int],
           write_png: Callable[[str, np.ndarray], None]) -> int:
    """Write the frames to ``path`` as ``kind``; returns how many were written."""
    count = 0

    def counted(items):
        nonlocal count
        for item in items:
            count += 1
            yield item

    if kind == PNG_SEQUENCE:
        for index, pixels in enumerate(counted(frames)):
            write_png(frame_path(path, index), pixels)
    elif kind == GIF:
        write_file(path, gif_bytes(counted(frames), fps))
    else:
        write_file(path, _mp4_bytes(counted(frames), fps, size))
    return count
