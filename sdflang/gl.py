"""Headless OpenGL through moderngl (EGL): runs generated GLSL the way Shadertoy does.

* :func:`wrap_shadertoy` puts Shadertoy's own ``#version 300 es`` header (its
  uniforms) before a shader's ``mainImage`` and a ``main`` that calls it, exactly as
  Shadertoy's WebGL2 page does, so one shader text serves the browser and this module.
* :func:`render_shadertoy` draws such a shader into an offscreen framebuffer.
* :func:`evaluate_points` runs a GLSL function at many points (one fragment each)
  and reads the float32 results back: how tests compare generated code with the
  float64 reference evaluator.

On a machine without a GPU, EGL gives Mesa's llvmpipe (a CPU rasterizer).
GL errors raise :class:`GLError` with the driver's log.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Optional, Sequence

import numpy as np

SHADERTOY_HEADER = """#version 300 es
#ifdef GL_ES
precision highp float;
precision highp int;
precision mediump sampler3D;
#endif
#define HW_PERFORMANCE 1
uniform vec3 iResolution;
uniform float iTime;
uniform float iChannelTime[4];
uniform vec4 iMouse;
uniform vec4 iDate;
uniform float iSampleRate;
uniform vec3 iChannelResolution[4];
uniform int iFrame;
uniform float iTimeDelta;
uniform float iFrameRate;
uniform sampler2D iChannel0;
uniform sampler2D iChannel1;
uniform sampler2D iChannel2;
uniform sampler2D iChannel3;
out vec4 shadertoy_out_color;
"""

SHADERTOY_FOOTER = """
void main(void) {
    vec4 color = vec4(0.0, 0.0, 0.0, 1.0);
    mainImage(color, gl_FragCoord.xy);
    shadertoy_out_color = color;
}
"""

_VERTEX_SHADER = """#version 300 es
in vec2 position;
void main() {
    gl_Position = vec4(position, 0.0, 1.0);
}
"""

_FULLSCREEN_TRIANGLES = np.array([-1, -1, 1, -1, -1, 1, -1, 1, 1, -1, 1, 1], dtype="f4")


class GLError(RuntimeError):
    """The GL driver rejected a shader or failed to render; ``log`` holds its message."""

    def __init__(self, message: str, log: str = ""):
        super().__init__(message if not log else f"{message}\n{log}")
        self.log = log


def header_line_count() -> int:
    """Lines that :func:`wrap_shadertoy` puts before the user's shader (for error line mapping)."""
    return SHADERTOY_HEADER.count("\n")


def wrap_shadertoy(image_shader: str) -> str:
    """A complete GLSL ES 3.00 fragment shader from a Shadertoy Image-tab shader."""
    return SHADERTOY_HEADER + image_shader + SHADERTOY_FOOTER


# What a machine without a usable EGL driver needs (Debian/Ubuntu package names).
EGL_PACKAGES = "libegl1 libegl-mesa0 libgl1-mesa-dri"


class GLUnavailable(RuntimeError):
    """No OpenGL context can be made on this machine: a missing system piece, not a bug in sdflang.

    Distinct from :class:`GLError` (the driver rejected a shader) so that callers that turn
    a rejected shader into an internal compiler error do not blame sdflang for a missing driver.
    """


@functools.lru_cache(maxsize=None)
def context():
    """The shared standalone EGL context (created on first use); :class:`GLUnavailable` if none can be made."""
    try:
        import moderngl
    except ImportError as error:
        raise GLUnavailable(f"rendering needs the Python package moderngl ({error}); "
                            "install it with: pip install moderngl") from None
    try:
        return moderngl.create_standalone_context(backend="egl")
    except Exception as error:  # moderngl raises plain Exceptions for a missing or unusable EGL
        raise GLUnavailable(
            f"cannot create a headless OpenGL context through EGL ({error}). Rendering needs an EGL driver: "
            f"a GPU's, or Mesa's software renderer, which works without a GPU "
            f"(Debian/Ubuntu: apt-get install {EGL_PACKAGES})") from None


def renderer_name() -> str:
    """The GL renderer string, e.g. 'llvmpipe (LLVM 15.0.6, 256 bits)' or 'NVIDIA H100 ...'."""
    return context().info["GL_RENDERER"]


def _program(fragment_shader: str):
    ctx = context()
    try:
        return ctx.program(vertex_shader=_VERTEX_SHADER, fragment_shader=fragment_shader)
    except Exception as error:
        raise GLError("the GL driver rejected the shader", str(error)) from None


@dataclass
class ShadertoyInputs:
    """Values of Shadertoy's uniforms for one frame; ``channels`` are (H, W, 3|4) uint8 images."""

    time: float = 0.0
    frame: int = 0
    mouse: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    channels: Sequence[Optional[np.ndarray]] = field(default_factory=lambda: [None] * 4)


def _set_uniform(program, name: str, value) -> None:
    if name in program:
        program[name].value = value


class ShadertoyRenderer:
    """A compiled Shadertoy shader bound to an offscreen framebuffer of a given size.

    Build once, then :meth:`render` as many frames as needed (benchmarks reuse it).
    ``float_output`` renders to RGBA32F so values outside [0, 1] survive (debug views).
    """

    def __init__(self, image_shader: str, size: tuple[int, int], float_output: bool = False):
        self.ctx = context()
        self.size = size
        self.program = _program(wrap_shadertoy(image_shader))
        buffer = self.ctx.buffer(_FULLSCREEN_TRIANGLES.tobytes())
        self.vao = self.ctx.vertex_array(self.program, [(buffer, "2f", "position")])
        dtype = "f4" if float_output else "f1"
        self.color = self.ctx.texture(size, 4, dtype=dtype)
        self.framebuffer = self.ctx.framebuffer(color_attachments=[self.color])
        self.float_output = float_output
        self._textures: list = []

    def bind_inputs(self, inputs: ShadertoyInputs) -> None:
        width, height = self.size
        _set_uniform(self.program, "iResolution", (float(width), float(height), 1.0))
        _set_uniform(self.program, "iTime", float(inputs.time))
        _set_uniform(self.program, "iFrame", int(inputs.frame))
        _set_uniform(self.program, "iMouse", tuple(float(v) for v in inputs.mouse))
        _set_uniform(self.program, "iTimeDelta", 1.0 / 60.0)
        _set_uniform(self.program, "iFrameRate", 60.0)
        for texture in self._textures:
            texture.release()
        self._textures = []
        resolutions = []
        for unit, image in enumerate(list(inputs.channels)[:4]):
            if image is None:
                resolutions.append((0.0, 0.0, 1.0))
                continue
            texture = _texture_from_image(self.ctx, image)
            texture.use(location=unit)
            self._textures.append(texture)
            _set_uniform(self.program, f"iChannel{unit}", unit)
            resolutions.append((float(image.shape[1]), float(image.shape[0]), 1.0))
        while len(resolutions) < 4:
            resolutions.append((0.0, 0.0, 1.0))
        if "iChannelResolution" in self.program:
            self.program["iChannelResolution"].value = resolutions

    def draw(self) -> None:
        self.framebuffer.use()
        self.ctx.viewport = (0, 0, *self.size)
        self.vao.render()

    def read(self) -> np.ndarray:
        """The framebuffer as an (H, W, 4) array, top row first (as an image is stored)."""
        width, height = self.size
        dtype = np.float32 if self.float_output else np.uint8
        data = self.framebuffer.read(components=4, dtype="f4" if self.float_output else "f1")
        pixels = np.frombuffer(data, dtype=dtype).reshape(height, width, 4)
        return pixels[::-1].copy()

    def render(self, inputs: Optional[ShadertoyInputs] = None) -> np.ndarray:
        self.bind_inputs(inputs or ShadertoyInputs())
        self.draw()
        return self.read()

    def release(self) -> None:
        for item in (*self._textures, self.vao, self.program, self.framebuffer, self.color):
            item.release()


def _texture_from_image(ctx, image: np.ndarray):
    image = np.ascontiguousarray(image)
    if image.ndim == 2:
        image = np.stack([image] * 3, axis=-1)
    components = image.shape[2]
    # Images are stored top row first; GL textures start at the bottom row (as Shadertoy flips them).
    texture = ctx.texture((image.shape[1], image.shape[0]), components, np.ascontiguousarray(image[::-1]).tobytes())
    texture.build_mipmaps()
    texture.repeat_x = True
    texture.repeat_y = True
    return texture


def render_shadertoy(image_shader: str, size: tuple[int, int] = (640, 360), inputs: Optional[ShadertoyInputs] = None,
                     float_output: bool = False) -> np.ndarray:
    """Render one frame of a Shadertoy Image-tab shader; returns (H, W, 4), top row first."""
    renderer = ShadertoyRenderer(image_shader, size, float_output)
    try:
        return renderer.render(inputs)
    finally:
        renderer.release()


_POINTS_SHADER = """#version 300 es
precision highp float;
precision highp int;
uniform highp sampler2D points;
uniform float iTime;
out vec4 result;
{functions}
void main() {{
    vec4 q = texelFetch(points, ivec2(gl_FragCoord.xy), 0);
    result = vec4({call}, 0.0, 0.0, 1.0);
}}
"""


class PointEvaluator:
    """A GLSL expression compiled once and evaluated at many batches of points, in float32
    (:func:`evaluate_points` is the one-batch form). ``functions`` is GLSL defining what
    ``call`` uses; ``call`` reads the point as ``q.xy`` or ``q.xyz`` (e.g.
    ``"sceneSDF(q.xyz)"``); ``uniforms`` (name -> float) sets uniforms that ``functions``
    declares (a scene's params)."""

    def __init__(self, functions: str, call: str, time: float = 0.0, uniforms: Optional[dict] = None):
        self._ctx = context()
        self._program = _program(_POINTS_SHADER.format(functions=functions, call=call))
        self._buffer = self._ctx.buffer(_FULLSCREEN_TRIANGLES.tobytes())
        self._vao = self._ctx.vertex_array(self._program, [(self._buffer, "2f", "position")])
        if "points" in self._program:
            self._program["points"].value = 0
        _set_uniform(self._program, "iTime", float(time))
        for name, value in (uniforms or {}).items():
            _set_uniform(self._program, name, float(value))

    def evaluate(self, points: np.ndarray) -> np.ndarray:
        """The expression at each of ``points`` (N, 2|3), as float32."""
        points = np.asarray(points, dtype=np.float32)
        count, dim = points.shape
        if count == 0:
            return np.zeros(0, dtype=np.float32)
        width = min(count, 1024)
        height = -(-count // width)
        padded = np.zeros((width * height, 4), dtype=np.float32)
        padded[:count, :dim] = points
        ctx = self._ctx
        source = ctx.texture((width, height), 4, padded.tobytes(), dtype="f4")
        source.filter = (0x2600, 0x2600)  # GL_NEAREST: texelFetch ignores it, but be explicit
        target = ctx.texture((width, height), 4, dtype="f4")
        framebuffer = ctx.framebuffer(color_attachments=[target])
        try:
            source.use(location=0)
            framebuffer.use()
            ctx.viewport = (0, 0, width, height)
            self._vao.render()
            data = np.frombuffer(framebuffer.read(components=4, dtype="f4"), dtype=np.float32)
            return data.reshape(height * width, 4)[:count, 0].copy()
        finally:
            for item in (framebuffer, target, source):
                item.release()

    def release(self) -> None:
        for item in (self._vao, self._buffer, self._program):
            item.release()


def evaluate_points(functions: str, call: str, points: np.ndarray, time: float = 0.0,
                    uniforms: Optional[dict] = None) -> np.ndarray:
    """Evaluate a GLSL expression at each point on the GPU, in float32.

    ``functions`` is GLSL defining what ``call`` uses; ``call`` reads the point as
    ``q.xy`` or ``q.xyz`` (e.g. ``"sceneSDF(q.xyz)"``). ``points`` is (N, 2|3).
    ``uniforms`` (name -> float) sets uniforms that ``functions`` declares (a scene's params).
    """
    evaluator = PointEvaluator(functions, call, time, uniforms)
    try:
        return evaluator.evaluate(points)
    finally:
        evaluator.release()
