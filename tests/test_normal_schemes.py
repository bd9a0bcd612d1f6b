"""The marcher's normal schemes (``marcher(normals: ...)``): valid GLSL, each alone in the
shader, and normals on real GL that agree with the analytic sphere's."""

import re

import numpy as np
import pytest

import sdflang
from sdflang import gl, validate
from sdflang.settings import NORMAL_SCHEMES

from render_truth import thesis_rays

SIZE = (48, 36)
RADIUS = 0.3

# What each scheme's loop looks like in GLSL: its bound and the differences it takes.
SIGNATURES = {
    "tetrahedron": "vec3 e = vec3(float(((i + 3) >> 1) & 1)",
    "central": "* (i % 2 == 0 ? 1.0 : -1.0);",
    "forward": "if (i == 0) d = s; else g += e * (s - d);",
}


def scene(scheme: str) -> str:
    return f"marcher(normals: {scheme})\nsphere({RADIUS})\n"


def raw(text: str, view: str) -> np.ndarray:
    result = sdflang.compile(text, target="shadertoy", view=view)
    renderer = gl.ShadertoyRenderer("#define SDF_RAW\n" + result.glsl, SIZE, float_output=True)
    try:
        return renderer.render()
    finally:
        renderer.release()


def normal_function(glsl: str) -> str:
    match = re.search(r"^vec3 sceneNormal\(.*?^\}$", glsl, re.MULTILINE | re.DOTALL)
    assert match, "no sceneNormal in the shader"
    return match.group(0)


def test_the_default_is_the_tetrahedron():
    plain = normal_function(sdflang.compile(f"sphere({RADIUS})\n", target="shadertoy").glsl)
    assert plain == normal_function(sdflang.compile(scene("tetrahedron"), target="shadertoy").glsl)
    assert SIGNATURES["tetrahedron"] in plain


@pytest.mark.parametrize("scheme", NORMAL_SCHEMES)
def test_only_the_chosen_scheme_is_emitted(scheme):
    glsl = sdflang.compile(scene(scheme), target="shadertoy").glsl
    assert glsl.count("vec3 sceneNormal(") == 1
    for other, signature in SIGNATURES.items():
        assert (signature in glsl) == (other == scheme), other
    body = normal_function(glsl)
    # bounded by iFrame so that no compiler unrolls the evaluations; the zero-gradient fallback
    assert "for (int i = min(iFrame, 0); i < " in body
    assert "return len > 0.0 ? g / len : -rd;" in body
    evaluations = {"tetrahedron": 4, "central": 6, "forward": 4}[scheme]
    loop = int(re.search(r"i < (\d+);", body).group(1))
    calls_in_loop = body.split("for (", 1)[1].count("sceneSDF(")
    calls_outside = body.split("for (", 1)[0].count("sceneSDF(")
    assert loop * calls_in_loop + calls_outside == evaluations


@pytest.mark.parametrize("scheme", NORMAL_SCHEMES)
def test_scheme_passes_glslang(scheme):
    if not validate.glslang_available():
        pytest.skip("glslangValidator is not installed")
    for view in (None, "normal"):
        result = sdflang.compile(scene(scheme), target="shadertoy", view=view)
        validation = validate.validate_result(result)
        assert validation.ok, (scheme, view, validation.log)


@pytest.mark.parametrize("scheme", NORMAL_SCHEMES)
def test_normals_agree_with_the_analytic_sphere(scheme):
    depth = raw(scene(scheme), "depth")
    normals = raw(scene(scheme), "normal")
    hit = normals[..., 3] > 0.5
    assert np.array_equal(hit, depth[..., 1] > 0.5)
    eye, directions = thesis_rays(*SIZE)
    # the sphere covers the middle of the picture and not its corners
    assert hit[SIZE[1] // 2, SIZE[0] // 2] and not hit[0, 0] and 100 < hit.sum() < hit.size
    # the sphere's gradient at the point where the march stopped, in float64
    p = eye + directions * depth[..., :1].astype(np.float64)
    truth = p / np.linalg.norm(p, axis=-1, keepdims=True)
    n = normals[..., :3].astype(np.float64)
    angle = np.degrees(np.arctan2(np.linalg.norm(np.cross(n, truth), axis=-1), np.sum(n * truth, axis=-1)))
    assert np.all(np.isfinite(angle[hit]))
    assert angle[hit].max() < 1.0, (scheme, angle[hit].max())


@pytest.mark.parametrize("scheme", NORMAL_SCHEMES)
def test_each_scheme_calls_the_scene_once_in_its_loop(scheme):
    """Each call site of sceneSDF is a whole copy of the scene for the driver: one, in the loop."""
    glsl = sdflang.compile(scene(scheme), target="shadertoy").glsl
    body = glsl[glsl.index("vec3 sceneNormal("):]
    body = body[: body.index("\n}\n")]
    loop = body[body.index("for ("):]
    assert body.count("sceneSDF(") == loop.count("sceneSDF(") == 1
