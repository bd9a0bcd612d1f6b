"""Every example under examples/ (the thesis figures included) compiles, and glslang accepts its GLSL."""

import subprocess
from pathlib import Path

import pytest

import sdflang

ROOT = Path(__file__).parent.parent
EXAMPLES = sorted((ROOT / "examples").rglob("*.sdf"))
GLSLANG = "/usr/bin/glslangValidator"

# A complete GLSL ES 3.00 fragment shader around the sdf target's sceneSDF.
_HOST = """#version 300 es
precision highp float;
precision highp int;
uniform float iTime;
out vec4 color;
{glsl}
void main(void) {{
    color = vec4(sceneSDF({point}), 0.0, 0.0, 1.0);
}}
"""


def _name(path: Path) -> str:
    return str(path.relative_to(ROOT / "examples"))


def test_examples_include_the_thesis_figures():
    assert any(path.parent.name == "thesis" for path in EXAMPLES)


@pytest.mark.parametrize("path", EXAMPLES, ids=_name)
def test_example_compiles_and_glslang_accepts_it(path, tmp_path):
    result = sdflang.compile(path.read_text(), filename=path.name)
    assert not [d for d in result.diagnostics if d.severity == "error"]
    point = "gl_FragCoord.xy" if result.scene.dim == 2 else "vec3(gl_FragCoord.xy, 0.5)"
    shader = tmp_path / "scene.frag"
    shader.write_text(_HOST.format(glsl=result.glsl, point=point))
    completed = subprocess.run([GLSLANG, "-l", str(shader)], capture_output=True, text=True)
    assert completed.returncode == 0, completed.stdout + completed.stderr
