"""The same shader text draws the same picture in headless Chromium's WebGL2 and on moderngl.

Chromium runs WebGL2 through ANGLE on SwiftShader (CPU Vulkan), moderngl runs Mesa
(llvmpipe here): two independent GLSL compilers and float32 rasterizers. Both get the
text through :func:`sdflang.gl.wrap_shadertoy`. Pictures are compared per channel:

* mean absolute difference below 2/255, and
* at least 99% of pixels within 8/255 in every channel.

Rays that graze a silhouette may hit in one and miss in the other (sin, cos, sqrt and
division may differ in their last bits), and the 2D field view's bands jump where
fract(|d| * 10) wraps (measured: deform_2d has 4 such pixels of 6144, d = 0.300002 on
moderngl, just below 0.3 in the browser), hence a fraction of pixels, not all.
The ``shadertoy`` target is drawn as it is; ``sdf`` target scenes are drawn by a tiny
marcher written here (the embedding API: ``sceneSDF`` inside someone else's ``mainImage``).
"""

import re
import tempfile
from pathlib import Path

import numpy as np

import pytest

import sdflang
from sdflang import gl, render, webgl
from sdflang.compiler import CompileResult

EXAMPLES = Path(__file__).parent.parent / "examples"
SIZE = (96, 64)
MEAN_LIMIT = 2 / 255
PIXEL_LIMIT = 8
PIXEL_FRACTION = 0.99

pytestmark = pytest.mark.skipif(webgl.chromium_path() is None,
                                reason="chromium is not installed (Debian package chromium; .ci/run installs it)")

# The host part for an sdf-target output: camera at (0, 0, -1) looking down +z, screen at
# z = 0, a tetrahedron normal and one directional light; the 2D field view for 2D scenes.
MARCHER_3D = """
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 uv = (fragCoord - 0.5 * iResolution.xy) / min(iResolution.x, iResolution.y);
    vec3 eye = vec3(0.0, 0.0, -1.0);
    vec3 ray = normalize(vec3(uv, 0.0) - eye);
    float t = 0.0;
    bool hit = false;
    for (int i = 0; i < 128 + min(iFrame, 0); i++) {
        float d = sceneSDF(eye + ray * t);
        if (abs(d) < 0.001 * max(t, 1.0)) { hit = true; break; }
        t += d;
        if (t > 20.0) break;
    }
    vec3 color = vec3(0.0);
    if (hit) {
        vec3 p = eye + ray * t;
        float h = 0.0005 * max(t, 1.0);
        const vec2 k = vec2(1.0, -1.0);
        vec3 n = normalize(k.xyy * sceneSDF(p + k.xyy * h) + k.yyx * sceneSDF(p + k.yyx * h)
                         + k.yxy * sceneSDF(p + k.yxy * h) + k.xxx * sceneSDF(p + k.xxx * h));
        float diffuse = max(dot(n, normalize(vec3(0.6, 0.7, -0.5))), 0.0);
        color = vec3(0.9, 0.7, 0.5) * (0.2 + 0.8 * diffuse);
    }
    fragColor = vec4(color, 1.0);
}
"""

FIELD_2D = """
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 uv = (fragCoord - 0.5 * iResolution.xy) / min(iResolution.x, iResolution.y);
    float d = sceneSDF(uv);
    vec3 color = d < 0.0 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 0.0, 1.0);
    color *= 0.6 + 0.4 * fract(abs(d) * 10.0);
    if (abs(d) < 0.01) color = vec3(1.0);
    fragColor = vec4(color, 1.0);
}
"""


def sdf_target_shader(result: CompileResult) -> str:
    """The sdf target output first (its lines keep their numbers), then the host marcher."""
    return result.glsl + (FIELD_2D if result.scene.dim == 2 else MARCHER_3D)


def compare(browser: np.ndarray, native: np.ndarray) -> tuple[float, float, int]:
    """(mean absolute difference in [0, 1], fraction of pixels within PIXEL_LIMIT, max difference)."""
    assert browser.shape == native.shape == (SIZE[1], SIZE[0], 4)
    assert (browser[..., 3] == 255).all() and (native[..., 3] == 255).all()
    difference = np.abs(browser[..., :3].astype(int) - native[..., :3].astype(int))
    within = (difference.max(axis=-1) <= PIXEL_LIMIT).mean()
    return difference.mean() / 255, within, int(difference.max())


SDF_SCENES = [
    ("fig5_27_twisted_cube.sdf", 0.0),
    ("deform_2d.sdf", 0.0),
    ("polygon_2d.sdf", 0.0),  # sdPolygon7: a constant array indexed in a loop
]


@pytest.mark.parametrize("name,time", SDF_SCENES, ids=[name for name, _ in SDF_SCENES])
def test_sdf_target_in_webgl_matches_moderngl(name, time):
    path = EXAMPLES / name
    result = sdflang.compile(path.read_text(), target="sdf", filename=name)
    shader = sdf_target_shader(result)
    inputs = gl.ShadertoyInputs(time=time)
    frame = webgl.render_webgl(shader, SIZE, inputs, result.source_map)
    native = gl.render_shadertoy(shader, SIZE, inputs)
    mean, within, largest = compare(frame.pixels, native)
    print(f"{name}: {frame.renderer}: mean {mean * 255:.3f}/255, {within:.2%} within {PIXEL_LIMIT}/255, "
          f"max {largest}/255")
    # the picture is not empty: the scene covers part of it, the background the rest
    covered = (native[..., :3].max(axis=-1) > 0).mean() if result.scene.dim == 3 else (native[..., 0] > 0).mean()
    assert 0.02 < covered < 0.98
    assert mean < MEAN_LIMIT and within >= PIXEL_FRACTION, (mean * 255, within, largest)


def test_webgl_uses_uniforms_like_moderngl():
    """iResolution, iTime, iFrame and iMouse reach the shader with the values moderngl sets."""
    shader = """void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 uv = fragCoord / iResolution.xy;
    float frame = float(iFrame) / 255.0;
    fragColor = vec4(uv.x, fract(iTime), iMouse.x / 255.0 + frame, 1.0);
}
"""
    inputs = gl.ShadertoyInputs(time=2.25, frame=3, mouse=(40.0, 10.0, 0.0, 0.0))
    frame = webgl.render_webgl(shader, SIZE, inputs)
    native = gl.render_shadertoy(shader, SIZE, inputs)
    assert np.array_equal(frame.pixels, native)
    # independent truth: pixel (row, column) from the top has uv.x = (column + 0.5) / width
    assert frame.pixels[0, 10, 0] == round((10.5 / SIZE[0]) * 255)
    assert frame.pixels[5, 5, 1] == round(0.25 * 255)
    assert frame.pixels[5, 5, 2] == 43


@pytest.mark.parametrize("target", ["shadertoy", "sdf"])
def test_webgl_rejection_maps_to_the_sdf_line(target):
    """A generated line corrupted on purpose: the browser's log is located at the .sdf node."""
    text = "union(rotXZ(box(0.3), pi/4),\n      sphere(0.2) @ id 1)\n"
    result = sdflang.compile(text, target=target, filename="scene.sdf")
    broken = re.sub(r"sdSphere\((\w+), 0\.2\)", r"sdSphere(\1_broken, 0.2)", result.glsl, count=1)
    assert broken != result.glsl
    shader = broken if target == "shadertoy" else sdf_target_shader(CompileResult(broken, (), result.scene, None))
    with pytest.raises(webgl.WebGLError) as caught:
        webgl.render_webgl(shader, SIZE, source_map=result.source_map)
    error = caught.value
    assert "fragment" in str(error)
    first = error.problems[0]
    assert "_broken" in first.message
    assert "sdSphere(" in first.glsl_text
    assert (first.span.line, first.span.column) == (2, text.splitlines()[1].index("sphere(") + 1)


def test_webgl_channels_like_moderngl():
    """iChannel0 arrives the right way up: the image's top-left pixel is the frame's top-left pixel."""
    shader = """void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    fragColor = vec4(texture(iChannel0, fragCoord / iResolution.xy).rgb, 1.0);
}
"""
    image = np.random.default_rng(4).integers(0, 256, (SIZE[1], SIZE[0], 3), dtype=np.uint8)
    inputs = gl.ShadertoyInputs(channels=[image, None, None, None])
    frame = webgl.render_webgl(shader, SIZE, inputs)
    native = gl.render_shadertoy(shader, SIZE, inputs)
    assert np.array_equal(frame.pixels[..., :3], image)
    assert np.array_equal(native[..., :3], image)


# Everything a Shadertoy page feeds a shader: textures (the default textures of
# `sdflang render`), a soft shadow, specular highlights, an orbit camera under iMouse.
FEATURES = """material a = material(color: (1, 0.5, 0.2), specular: 1, shininess: 3, texture: iChannel1, projection: triplanar)
material b = material(color: (0.3, 0.5, 1))
light point(position: (1, 2, -3), shadow: soft)
light directional(direction: (0, 1, 0), shadow: hard)
camera(eye: (0.5, 0.6, -1.5), orbit: mouse)
union(sphere(0.25) @ a, translate(box(0.1), (0.3, -0.1, -0.1)) @ b, plane((0, 1, 0), -0.3) @ b)
"""

def _big_union(form: str) -> str:
    """60 operands of three kinds over a plane, one hard-shadowed light, in marcher(form: FORM): above
    the sizes at which the tree (8), loop (8 of a kind) and grid (16) forms take a union over."""
    kinds = ("sphere(0.06)", "box(0.05)", "torus(0.05, 0.02)")
    operands = ", ".join(f"translate({kinds[i % 3]}, ({(i % 10) / 5 - 0.9:.2f}, {(i // 10) / 5 - 0.5:.2f}, "
                         f"{0.1 * (i % 3):.1f}))" for i in range(60))
    return (f"light point(position: (1, 2, -3), shadow: hard)\nmarcher(form: {form})\n"
            f"union({operands}, plane((0, 1, 0), -0.7))\n")


SHADERTOY_SCENES = [
    ("design_card.sdf", None, gl.ShadertoyInputs()),
    ("fig4_5_shadows.sdf", None, gl.ShadertoyInputs()),
    ("fig5_13_subtract_2d.sdf", None, gl.ShadertoyInputs()),
    ("animated_box.sdf", None, gl.ShadertoyInputs(time=0.7)),
    ("fig7_2_texture_blend.sdf", None, gl.ShadertoyInputs()),
    ("soft_shadows.sdf", None, gl.ShadertoyInputs()),
    ("blend_materials.sdf", None, gl.ShadertoyInputs()),  # materials mixed by blend_union
    ("features", FEATURES, gl.ShadertoyInputs(mouse=(30.0, 40.0, 30.0, 40.0))),
    # adaptive anti-aliasing (derivatives, the corner ray) with occlusion, an orbit camera moving with time
    ("adaptive aa", "look(aa: 2, aa_mode: adaptive, ao: on)\n" + FEATURES.replace(
        "camera(eye: (0.5, 0.6, -1.5), orbit: mouse)", "camera(eye: (0.5 + 0.3 * sin(time), 0.6, -1.5), orbit: mouse)"),
     gl.ShadertoyInputs(time=0.8, mouse=(30.0, 40.0, 30.0, 40.0))),
    # the forms of a large union: nested box tests, constant arrays and loops, a grid of cells as data
    *((f"form {form}", _big_union(form), gl.ShadertoyInputs()) for form in ("tree", "loop", "grid")),
]


@pytest.mark.parametrize("name,text,inputs", SHADERTOY_SCENES, ids=[name for name, _, _ in SHADERTOY_SCENES])
def test_shadertoy_target_in_webgl_matches_moderngl(name, text, inputs):
    text = text if text is not None else (EXAMPLES / name).read_text()
    result = sdflang.compile(text, target="shadertoy", filename=name)
    used = render.channels_used(result.glsl)
    channels = [render.default_texture(i) if i in used else None for i in range(4)]
    inputs = gl.ShadertoyInputs(time=inputs.time, frame=inputs.frame, mouse=inputs.mouse, channels=channels)
    frame = webgl.render_webgl(result.glsl, SIZE, inputs, result.source_map)
    native = gl.render_shadertoy(result.glsl, SIZE, inputs)
    mean, within, largest = compare(frame.pixels, native)
    print(f"{name}: {frame.renderer}: mean {mean * 255:.3f}/255, {within:.2%} within {PIXEL_LIMIT}/255, "
          f"max {largest}/255")
    assert 0.02 < (native[..., :3].max(axis=-1) > 0).mean()
    assert len(np.unique(native[..., :3].reshape(-1, 3), axis=0)) > 8  # shaded, not flat
    assert mean < MEAN_LIMIT and within >= PIXEL_FRACTION, (mean * 255, within, largest)


def test_chromium_is_stopped_when_it_runs_out_of_time(tmp_path, monkeypatch):
    """A run past its bound ends with WebGLError, and no process of that Chromium is left.

    The run's profile folder goes under this test's own temporary folder, so only the
    processes of this run are looked for (other Chromiums on the machine do not count).
    """
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    shader = "void mainImage(out vec4 fragColor, in vec2 fragCoord) { fragColor = vec4(1.0); }\n"
    with pytest.raises(webgl.WebGLError, match="did not finish within"):
        webgl.render_webgl(shader, SIZE, timeout_s=0.05)  # Chromium alone takes seconds to start
    assert not _processes_mentioning(str(tmp_path))


def _processes_mentioning(text: str) -> set[int]:
    """Process ids whose command line contains ``text`` (here: a Chromium profile folder)."""
    found = set()
    needle = text.encode()
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            command = (entry / "cmdline").read_bytes()
        except OSError:
            continue
        if needle in command:
            found.add(int(entry.name))
    return found
