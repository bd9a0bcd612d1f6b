"""No identifier of the user's reaches GLSL: names that GLSL reserves still compile to valid GLSL.

The scenes bind names that are GLSL ES 3.00 reserved words, built-in functions and
variables, reserved prefixes (``gl_``, ``webgl_``, ``__``), and the names the generator
itself uses (``main``, ``sceneSDF``, ``p``, ``d1``). Each output is compiled and linked by
the real ``glslangValidator`` as a GLSL ES 3.00 fragment shader.
"""

from __future__ import annotations

import re
import shutil
import subprocess

import pytest

import sdflang
from sdflang import gl

NAMES = ["sample", "input", "filter", "common", "texture", "gl_Position", "webgl_x", "a__b", "main",
         "sceneSDF", "p", "d1", "precision", "highp", "discard", "float", "vec3", "reflect", "iTime", "fragColor"]
# Names the generator never writes itself, so they must not appear in the GLSL at all.
NEVER_GENERATED = ["sample", "input", "filter", "common", "gl_Position", "webgl_x", "a__b"]

GLSLANG = shutil.which("glslangValidator")

# An independent host for the sdf target: a minimal GLSL ES 3.00 fragment shader.
SDF_HOST = """#version 300 es
precision highp float;
uniform float iTime;
out vec4 color;
{glsl}
void main() {{
    color = vec4(sceneSDF({point}));
}}
"""


def scene_using(name: str) -> str:
    """A scene in which ``name`` names a number, a vector and shapes, in 3D and inside a deform."""
    return "\n".join([
        f"let {name} = 0.2",
        f"let {name}_v = ({name}, 0, {name} * 0.5)",
        f"let {name}_s = translate(sphere({name}), {name}_v)",
        f"let {name}_t = rotXZ(box({name} * 0.5), time * {name})",
        f"let {name}_d = deform(box({name}), (x + {name} * sin(y), y, z))",
        f"union({name}_s, {name}_t @ id 1, {name}_d)",
    ])


def strip_comments(glsl: str) -> str:
    return re.sub(r"//[^\n]*|/\*.*?\*/", "", glsl, flags=re.S)


def glslang(shader: str, tmp_path) -> None:
    assert GLSLANG is not None, "glslangValidator is missing: apt-get install glslang-tools (.ci/run does)"
    path = tmp_path / "shader.frag"
    path.write_text(shader)
    result = subprocess.run([GLSLANG, "-l", str(path)], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr + "\n" + shader


@pytest.mark.parametrize("name", NAMES)
def test_reserved_names_compile_to_valid_sdf_glsl(name, tmp_path):
    result = sdflang.compile(scene_using(name), target="sdf", filename="names.sdf")
    code = strip_comments(result.glsl)
    if name in NEVER_GENERATED:
        assert not re.search(rf"\b{re.escape(name)}\b", code), f"'{name}' reached the GLSL"
    assert "__" not in code
    glslang(SDF_HOST.format(glsl=result.glsl, point="vec3(gl_FragCoord.xy, 0.0)"), tmp_path)


@pytest.mark.parametrize("name", ["sample", "gl_Position", "a__b", "main", "texture"])
def test_reserved_names_compile_to_valid_shadertoy_glsl(name, tmp_path):
    result = sdflang.compile(scene_using(name), target="shadertoy", filename="names.sdf")
    if name in NEVER_GENERATED:
        assert not re.search(rf"\b{re.escape(name)}\b", strip_comments(result.glsl))
    glslang(gl.wrap_shadertoy(result.glsl), tmp_path)


@pytest.mark.parametrize("name", ["sample", "filter", "p"])
def test_reserved_names_in_a_2d_scene(name, tmp_path):
    text = f"let {name} = 0.1\nlet {name}_c = circle({name})\nsubtract(rect({name} * 3), rotate({name}_c, {name}))"
    result = sdflang.compile(text, target="sdf")
    if name in NEVER_GENERATED:
        assert not re.search(rf"\b{name}\b", strip_comments(result.glsl))
    glslang(SDF_HOST.format(glsl=result.glsl, point="gl_FragCoord.xy"), tmp_path)
