"""``sdflang render``: the shadertoy target drawn headlessly, as Shadertoy would draw it.

The generated Image-tab shader is wrapped exactly the way Shadertoy wraps it
(:func:`sdflang.gl.wrap_shadertoy`) and run through moderngl (EGL; Mesa's llvmpipe
where there is no GPU), so there is one shader, not two dialects.

Textures: a scene that reads ``iChannelN`` without an image given for it gets the
documented default texture of that channel (:func:`default_texture`), generated
procedurally and identical on every run.

A GL compiler error in generated code is a bug in sdflang, never the user's: it is
reported as an internal compiler error located at the .sdf line that produced the
failing GLSL line (through the compile result's source map).
"""

from __future__ import annotations

import re
from typing import Iterator, Optional, Sequence

import numpy as np

from . import gl
from .compiler import CompileResult
from .diagnostics import Diagnostic, ERROR
from .source import UNKNOWN_SPAN

DEFAULT_TEXTURE_SIZE = 256


class InternalCompilerError(Exception):
    """The GL driver rejected generated GLSL: a bug in sdflang. ``diagnostics`` locate it in the .sdf file."""

    def __init__(self, diagnostics: Sequence[Diagnostic], log: str):
        self.diagnostics = list(diagnostics)
        self.log = log
        super().__init__(self.diagnostics[0].message if self.diagnostics else "internal compiler error")


def default_texture(channel: int, size: int = DEFAULT_TEXTURE_SIZE) -> np.ndarray:
    """The texture ``iChannel<channel>`` gets when no image is given: (size, size, 3) uint8.

    * channel 0: an 8 x 8 checkerboard of warm orange and cream;
    * channel 1: a 4 x 4 checkerboard of teal and pale blue;
    * channel 2: a mask, 0.5 + 0.5 sin(2 pi x / 64 px) sin(2 pi y / 64 px) in grey;
    * channel 3: a white grid (lines every 32 px, 2 px wide) on dark grey.
    Texel (i, j) is row i from the top, column j from the left.
    """
    rows, columns = np.mgrid[0:size, 0:size]
    image = np.zeros((size, size, 3), dtype=np.float64)
    if channel in (0, 1):
        cells = 8 if channel == 0 else 4
        cell = size // cells
        odd = ((rows // cell + columns // cell) % 2).astype(bool)
        dark, light = ((0.9, 0.45, 0.1), (1.0, 0.93, 0.8)) if channel == 0 else ((0.1, 0.55, 0.55), (0.8, 0.9, 1.0))
        image[:] = light
        image[odd] = dark
    elif channel == 2:
        period = size / 4
        value = 0.5 + 0.5 * np.sin(2 * np.pi * columns / period) * np.sin(2 * np.pi * rows / period)
        image[:] = value[..., None]
    elif channel == 3:
        line = ((rows % 32) < 2) | ((columns % 32) < 2)
        image[:] = 0.15
        image[line] = 1.0
    else:
        raise ValueError(f"there are channels 0 to 3, not {channel}")
    return np.round(image * 255).astype(np.uint8)


def channels_used(glsl: str) -> set[int]:
    return {int(n) for n in re.findall(r"\biChannel([0-3])\b", glsl)}


def locate_gl_error(log: str, result: CompileResult) -> list[Diagnostic]:
    """Internal-error diagnostics for a GL driver's log on the wrapped shader of ``result``.

    The log is parsed as :mod:`sdflang.validate` parses every GLSL compiler's, and each
    error is located at the .sdf position of the generated line through the source map.
    """
    from . import validate

    diagnostics = validate.internal_diagnostics(validate.shadertoy_problems(log, result.glsl, result.source_map))
    if diagnostics:
        return diagnostics
    return [Diagnostic(ERROR, f"internal compiler error: {validate.INTERNAL_ERROR}: the GL driver said: "
                       f"{log.strip() or '(nothing)'}", UNKNOWN_SPAN)]


def render_result(result: CompileResult, size: tuple[int, int] = (640, 360), time: float = 0.0,
                  channels: Optional[Sequence[Optional[np.ndarray]]] = None,
                  mouse: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0), raw: bool = False) -> np.ndarray:
    """Draw a shadertoy-target result: (H, W, 4) uint8, top row first.

    ``raw``: the debug view's raw values (``#define SDF_RAW``, see :mod:`sdflang.views`) as
    (H, W, 4) float32, rendered into a float framebuffer.

    Raises :class:`InternalCompilerError` if the driver rejects the generated code.
    """
    images = channel_images(result, channels)
    renderer = _renderer(result, size, raw)
    try:
        return renderer.render(gl.ShadertoyInputs(time=time, mouse=mouse, channels=images))
    finally:
        renderer.release()


def channel_images(result: CompileResult, channels: Optional[Sequence[Optional[np.ndarray]]]) -> list:
    """The four channels' images: those given, the default texture of each other channel the shader reads."""
    given = list(channels or [])
    given += [None] * (4 - len(given))
    used = channels_used(result.glsl)
    return [given[i] if given[i] is not None else (default_texture(i) if i in used else None) for i in range(4)]


def _renderer(result: CompileResult, size: tuple[int, int], raw: bool = False) -> "gl.ShadertoyRenderer":
    try:
        return gl.ShadertoyRenderer(("#define SDF_RAW\n" if raw else "") + result.glsl, size, float_output=raw)
    except gl.GLError as error:
        raise InternalCompilerError(locate_gl_error(error.log or str(error), result), error.log) from None


def render_frames(result: CompileResult, size: tuple[int, int], times: Sequence[float],
                  channels: Optional[Sequence[Optional[np.ndarray]]] = None,
                  mouse: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)) -> Iterator[np.ndarray]:
    """An animation's frames, (H, W, 4) uint8 each: frame ``i`` at ``iTime = times[i]``, ``iFrame = i``,
    from one program compiled once (before the first frame is asked for: a driver's rejection raises
    :class:`InternalCompilerError` at the call)."""
    images = channel_images(result, channels)
    renderer = _renderer(result, size)

    def frames():
        try:
            for index, time in enumerate(times):
                yield renderer.render(gl.ShadertoyInputs(time=time, frame=index, mouse=mouse, channels=images))
        finally:
            renderer.release()

    return frames()


def load_image(path: str) -> np.ndarray:
    """An image file as (H, W, 3 or 4) uint8, top row first."""
    from PIL import Image

    with Image.open(path) as image:
        mode = "RGBA" if image.mode in ("RGBA", "LA", "P") else "RGB"
        return np.asarray(image.convert(mode), dtype=np.uint8)


def npy_bytes(values: np.ndarray) -> bytes:
    """An array as the bytes of a .npy file."""
    import io

    buffer = io.BytesIO()
    np.save(buffer, np.ascontiguousarray(values))
    return buffer.getvalue()


def png_bytes(pixels: np.ndarray) -> bytes:
    """RGBA pixels (top row first) as the bytes of a PNG file."""
    import io

    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(pixels), "RGBA").save(buffer, format="PNG")
    return buffer.getvalue()


def write_png(path: str, pixels: np.ndarray) -> None:
    """Write RGBA pixels (top row first) as a PNG (by the rule of :mod:`sdflang.output_files`)."""
    from .output_files import write_file

    write_file(path, png_bytes(pixels))
