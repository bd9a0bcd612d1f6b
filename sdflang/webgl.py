"""Shadertoy shaders in headless Chromium's WebGL2: the browser Shadertoy runs in.

:func:`render_webgl` writes a small local HTML page holding the shader wrapped exactly
as :func:`sdflang.gl.wrap_shadertoy` wraps it (Shadertoy's ``#version 300 es`` header
and a ``main`` calling ``mainImage``), opens it with ``chromium --headless --dump-dom``
on ANGLE's SwiftShader (a CPU Vulkan; no GPU needed), and reads the frame back.

The page's only script is inline and synchronous: it compiles the shader, sets
Shadertoy's uniforms as :class:`sdflang.gl.ShadertoyRenderer` does, draws one frame
into an RGBA8 framebuffer, reads it with ``gl.readPixels`` and writes the pixels
(base64) into the DOM as JSON. ``--dump-dom`` prints the DOM after the load event,
which comes after that script has run, so the dump holds the finished frame.

A shader the browser rejects raises :class:`WebGLError` with the driver's log, its
messages located in the generated text and, given a source map, in the .sdf file.
"""

from __future__ import annotations

import base64
import html
import json
import os
import re
import shutil
import signal
import subprocess
import tempfile
from dataclasses import dataclass
from typing import Optional

import numpy as np

from . import gl
from .source_map import SourceMap
from .validate import GlslProblem, shadertoy_problems

CHROMIUM_CANDIDATES = ("chromium", "chromium-browser", "google-chrome")
TIMEOUT_S = 180

# Headless, WebGL2 through ANGLE on SwiftShader, nothing that talks to the network.
CHROMIUM_FLAGS = (
    "--headless",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--no-sandbox",
    "--disable-gpu-sandbox",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-extensions",
    "--disable-default-apps",
    "--no-first-run",
    "--no-default-browser-check",
    "--mute-audio",
)


class WebGLError(RuntimeError):
    """The browser rejected the shader or could not draw; ``log`` is its message."""

    def __init__(self, message: str, log: str = "", problems: tuple[GlslProblem, ...] = ()):
        located = "".join(_describe(problem) for problem in problems)
        super().__init__(f"{message}\n{log}{located}".rstrip())
        self.log = log
        self.problems = problems


def _describe(problem: GlslProblem) -> str:
    where = f" (generated line {problem.glsl_line}" if problem.glsl_line is not None else ""
    if where and problem.span is not None:
        where += f", .sdf {problem.span.line}:{problem.span.column}"
    if where:
        where += ")"
    return f"\n  {problem.severity}{where}: {problem.message}"


@dataclass(frozen=True)
class WebGLFrame:
    """One frame drawn by the browser: (H, W, 4) uint8 pixels, top row first."""

    pixels: np.ndarray
    renderer: str  # the unmasked WebGL renderer, e.g. "ANGLE (Google, Vulkan 1.3.0 (SwiftShader ...))"
    version: str


def chromium_path() -> Optional[str]:
    for name in CHROMIUM_CANDIDATES:
        found = shutil.which(name)
        if found:
            return found
    return None


_PAGE = """<!doctype html>
<html><head><meta charset="utf-8"><title>sdflang WebGL2 frame</title></head>
<body>
<canvas id="canvas" width="{width}" height="{height}"></canvas>
<pre id="result">no result: the page's script did not run</pre>
<script>
"use strict";
const job = {job};
function finish(value) {{ document.getElementById("result").textContent = JSON.stringify(value); }}
function bytesToBase64(bytes) {{
  let text = "";
  for (let i = 0; i < bytes.length; i += 8192) text += String.fromCharCode.apply(null, bytes.subarray(i, i + 8192));
  return btoa(text);
}}
function base64ToBytes(text) {{
  const raw = atob(text), bytes = new Uint8Array(raw.length);
  for (let i = 0; i < raw.length; i++) bytes[i] = raw.charCodeAt(i);
  return bytes;
}}
function compile(gl, type, source, stage) {{
  const shader = gl.createShader(type);
  gl.shaderSource(shader, source);
  gl.compileShader(shader);
  if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) throw {{stage: stage, log: gl.getShaderInfoLog(shader) || ""}};
  return shader;
}}
function run() {{
  const canvas = document.getElementById("canvas");
  const gl = canvas.getContext("webgl2", {{antialias: false, preserveDrawingBuffer: true, premultipliedAlpha: false}});
  if (!gl) throw {{stage: "context", log: "WebGL2 is not available"}};
  const info = gl.getExtension("WEBGL_debug_renderer_info");
  const renderer = info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
  const version = gl.getParameter(gl.VERSION);
  const program = gl.createProgram();
  gl.attachShader(program, compile(gl, gl.VERTEX_SHADER, job.vertex, "vertex"));
  gl.attachShader(program, compile(gl, gl.FRAGMENT_SHADER, job.fragment, "fragment"));
  gl.bindAttribLocation(program, 0, "position");
  gl.linkProgram(program);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) throw {{stage: "link", log: gl.getProgramInfoLog(program) || ""}};
  gl.useProgram(program);
  const w = job.width, h = job.height;
  const target = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, target);
  gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA8, w, h, 0, gl.RGBA, gl.UNSIGNED_BYTE, null);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
  const framebuffer = gl.createFramebuffer();
  gl.bindFramebuffer(gl.FRAMEBUFFER, framebuffer);
  gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, target, 0);
  if (gl.checkFramebufferStatus(gl.FRAMEBUFFER) !== gl.FRAMEBUFFER_COMPLETE) throw {{stage: "framebuffer", log: "incomplete"}};
  const set = (name, apply) => {{ const at = gl.getUniformLocation(program, name); if (at !== null) apply(at); }};
  set("iResolution", at => gl.uniform3f(at, w, h, 1.0));
  set("iTime", at => gl.uniform1f(at, job.time));
  set("iFrame", at => gl.uniform1i(at, job.frame));
  set("iMouse", at => gl.uniform4f(at, job.mouse[0], job.mouse[1], job.mouse[2], job.mouse[3]));
  set("iTimeDelta", at => gl.uniform1f(at, 1.0 / 60.0));
  set("iFrameRate", at => gl.uniform1f(at, 60.0));
  const resolutions = [];
  job.channels.forEach((channel, unit) => {{
    if (channel === null) {{ resolutions.push(0.0, 0.0, 1.0); return; }}
    const texture = gl.createTexture();
    gl.activeTexture(gl.TEXTURE0 + unit);
    gl.bindTexture(gl.TEXTURE_2D, texture);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA8, channel.width, channel.height, 0, gl.RGBA, gl.UNSIGNED_BYTE,
                  base64ToBytes(channel.rgba));
    gl.generateMipmap(gl.TEXTURE_2D);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR_MIPMAP_LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.REPEAT);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.REPEAT);
    set("iChannel" + unit, at => gl.uniform1i(at, unit));
    resolutions.push(channel.width, channel.height, 1.0);
  }});
  set("iChannelResolution", at => gl.uniform3fv(at, new Float32Array(resolutions)));
  const buffer = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
  gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(job.triangles), gl.STATIC_DRAW);
  gl.enableVertexAttribArray(0);
  gl.vertexAttribPointer(0, 2, gl.FLOAT, false, 0, 0);
  gl.disable(gl.DITHER);
  gl.disable(gl.BLEND);
  gl.viewport(0, 0, w, h);
  gl.drawArrays(gl.TRIANGLES, 0, job.triangles.length / 2);
  const pixels = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
  const error = gl.getError();
  if (error !== gl.NO_ERROR) throw {{stage: "draw", log: "gl.getError() = 0x" + error.toString(16)}};
  return {{ok: true, width: w, height: h, pixels: bytesToBase64(pixels), renderer: renderer, version: version}};
}}
try {{
  finish(run());
}} catch (error) {{
  if (error && error.stage) finish({{ok: false, stage: error.stage, log: error.log}});
  else finish({{ok: false, stage: "script", log: String(error && error.stack || error)}});
}}
</script>
</body></html>
"""

_RESULT = re.compile(r'<pre id="result">(.*?)</pre>', re.DOTALL)


def _channel(image: Optional[np.ndarray]) -> Optional[dict]:
    """An iChannel image as RGBA8 rows, bottom row first (GL's order, as sdflang.gl uploads it)."""
    if image is None:
        return None
    image = np.asarray(image, dtype=np.uint8)
    if image.ndim == 2:
        image = np.stack([image] * 3, axis=-1)
    if image.shape[2] == 3:
        image = np.concatenate([image, np.full(image.shape[:2] + (1,), 255, np.uint8)], axis=-1)
    rows = np.ascontiguousarray(image[::-1])
    return {"width": int(image.shape[1]), "height": int(image.shape[0]),
            "rgba": base64.b64encode(rows.tobytes()).decode("ascii")}


def shadertoy_program(image_shader: str) -> dict:
    """What a WebGL2 page draws a Shadertoy Image shader with: the vertex shader, the fragment
    shader (``image_shader`` wrapped as Shadertoy wraps it) and the full-screen triangles."""
    return {
        "vertex": gl._VERTEX_SHADER,
        "fragment": gl.wrap_shadertoy(image_shader),
        "triangles": [float(v) for v in gl._FULLSCREEN_TRIANGLES],
    }


def page(image_shader: str, size: tuple[int, int], inputs: Optional[gl.ShadertoyInputs] = None) -> str:
    """The HTML page that draws one frame of ``image_shader`` and writes its pixels into the DOM."""
    inputs = inputs or gl.ShadertoyInputs()
    width, height = size
    channels = list(inputs.channels)[:4]
    channels += [None] * (4 - len(channels))
    job = {
        **shadertoy_program(image_shader),
        "width": int(width),
        "height": int(height),
        "time": float(inputs.time),
        "frame": int(inputs.frame),
        "mouse": [float(v) for v in inputs.mouse],
        "channels": [_channel(image) for image in channels],
    }
    # JSON inside <script>: only "</" could end the element early.
    text = json.dumps(job).replace("</", "<\\/")
    return _PAGE.format(width=int(width), height=int(height), job=text)


def render_webgl(image_shader: str, size: tuple[int, int] = (96, 64), inputs: Optional[gl.ShadertoyInputs] = None,
                 source_map: Optional[SourceMap] = None, timeout_s: float = TIMEOUT_S) -> WebGLFrame:
    """Draw one frame of a Shadertoy Image-tab shader in headless Chromium's WebGL2.

    Returns the frame, top row first, as :func:`sdflang.gl.render_shadertoy` does.
    Raises :class:`WebGLError` if Chromium is missing, times out, or rejects the shader.
    """
    executable = chromium_path()
    if executable is None:
        raise WebGLError("chromium is not installed (Debian package chromium)")
    with tempfile.TemporaryDirectory(prefix="sdflang-webgl-") as folder:
        path = os.path.join(folder, "frame.html")
        with open(path, "w", encoding="utf-8") as handle:
            handle.write(page(image_shader, size, inputs))
        profile = os.path.join(folder, "profile")
        command = [executable, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", "--dump-dom", f"file://{path}"]
        dom, log = _run_bounded(command, timeout_s, folder)
    found = _RESULT.search(dom)
    if not found:
        raise WebGLError("chromium printed no result page", _tail(log))
    try:
        result = json.loads(html.unescape(found.group(1)))
    except json.JSONDecodeError:
        raise WebGLError("the page's script did not finish", found.group(1)[:2000] + "\n" + _tail(log)) from None
    if not result.get("ok"):
        stage, message = result.get("stage", "?"), result.get("log", "")
        problems: tuple[GlslProblem, ...] = ()
        if stage in ("fragment", "link"):
            problems = shadertoy_problems(message, image_shader, source_map)
        raise WebGLError(f"WebGL2 failed at the {stage} stage", message, problems)
    width, height = result["width"], result["height"]
    pixels = np.frombuffer(base64.b64decode(result["pixels"]), dtype=np.uint8).reshape(height, width, 4)
    return WebGLFrame(pixels[::-1].copy(), result["renderer"], result["version"])


def _run_bounded(command: list[str], timeout_s: float, folder: str) -> tuple[str, str]:
    """Run Chromium in its own process group; on timeout end that group (its GPU and renderer too)."""
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               cwd=folder, start_new_session=True)
    try:
        out, err = process.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        out, err = process.communicate()
        raise WebGLError(f"chromium did not finish within {timeout_s:g} s", _tail(err)) from None
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    return out, err


def _tail(log: str, lines: int = 20) -> str:
    return "\n".join(log.strip().splitlines()[-lines:])
