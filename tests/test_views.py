"""Debug views on real GL, checked against analytic geometry; their GLSL against glslang."""

import numpy as np
import pytest

import sdflang
from sdflang import cli, gl, validate, views
from sdflang.compiler import compile_source
from sdflang.source import SourceFile

SIZE = (41, 31)  # odd: the middle pixel's ray runs through the origin
RADIUS = 0.3
SPHERE = f"sphere({RADIUS})\n"
TWISTED = "twist(rotYZ(box(0.2), pi/4), 10)\n"


def raw(text: str, view: str, size=SIZE) -> np.ndarray:
    result = sdflang.compile(text, target="shadertoy", view=view)
    renderer = gl.ShadertoyRenderer("#define SDF_RAW\n" + result.glsl, size, float_output=True)
    try:
        return renderer.render()
    finally:
        renderer.release()


def rays(size):
    """The thesis's camera: the eye at (0, 0, -1), the screen on z = 0, uv by the shorter side."""
    width, height = size
    x = (np.arange(width) + 0.5 - 0.5 * width) / min(size)
    y = (np.arange(height) + 0.5 - 0.5 * height) / min(size)
    u, v = np.meshgrid(x, y[::-1])
    d = np.stack([u, v, np.ones_like(u)], axis=-1)
    return np.array([0.0, 0.0, -1.0]), d / np.linalg.norm(d, axis=-1, keepdims=True)


def sphere_hits(size, radius):
    """Analytic ray-sphere intersection: (hit, t, normal) per pixel."""
    origin, direction = rays(size)
    b = direction @ origin
    c = origin @ origin - radius * radius
    disc = b * b - c
    hit = disc > 0
    t = np.where(hit, -b - np.sqrt(np.maximum(disc, 0)), np.nan)
    p = origin + direction * t[..., None]
    return hit, t, p / radius, disc


def test_views_are_selected_by_one_define_and_absent_unless_asked():
    plain = sdflang.compile(SPHERE, target="shadertoy").glsl
    assert "SDF_VIEW" not in plain and "sdfSteps" not in plain
    for index, name in enumerate(views.VIEWS):
        shader = sdflang.compile(SPHERE, target="shadertoy", view=name).glsl
        assert f"#define SDF_VIEW {index}\n" in shader
        assert shader.count("#define SDF_VIEW") == 1
    with pytest.raises(sdflang.CompileError):  # a 2D scene has no marcher to show (tests/test_scene_kind.py)
        sdflang.compile("circle(0.3)\n", target="shadertoy", view="steps")


def test_colour_view_draws_the_plain_picture():
    result = sdflang.compile("union(sphere(0.2), plane((0, 1, 0), -0.3))\n", target="shadertoy", view="color")
    plain = sdflang.compile("union(sphere(0.2), plane((0, 1, 0), -0.3))\n", target="shadertoy")
    assert np.array_equal(gl.render_shadertoy(result.glsl, SIZE), gl.render_shadertoy(plain.glsl, SIZE))


def test_depth_and_normal_views_match_the_analytic_sphere():
    hit, t, normal, disc = sphere_hits(SIZE, RADIUS)
    depth = raw(SPHERE, "depth")
    normals = raw(SPHERE, "normal")
    clear = disc > 0.002  # away from the silhouette
    assert np.array_equal((depth[..., 1] > 0.5)[clear | (disc < -0.002)], hit[clear | (disc < -0.002)])
    # the march stops where |d| < 0.001 * max(t, 1); along the ray that is d / cos(angle to the normal)
    _, direction = rays(SIZE)
    cosine_in = -np.sum(direction * np.nan_to_num(normal), axis=-1)
    bound = 1e-3 * np.maximum(np.nan_to_num(t), 1.0) / np.maximum(cosine_in, 1e-6) + 1e-5
    assert np.all((np.abs(depth[..., 0] - t) <= bound)[clear])
    # the analytic normal at the point where the march stopped
    origin, _ = rays(SIZE)
    p = origin + direction * depth[..., :1]
    truth = p / np.linalg.norm(p, axis=-1, keepdims=True)
    cosine = np.sum(normals[..., :3] * truth, axis=-1)[clear]
    assert np.degrees(np.arccos(np.clip(cosine.min(), -1, 1))) < 0.1
    assert np.array_equal(normals[..., 3] > 0.5, depth[..., 1] > 0.5)


def test_steps_view_counts_the_march():
    steps = raw(SPHERE, "steps")
    middle = steps[SIZE[1] // 2, SIZE[0] // 2]
    # straight at the centre: the march starts where the ray enters the sphere's box, which the
    # sphere touches there: one evaluation; rays that miss the box take none
    assert middle[0] == 1 and middle[1] == 1.0
    assert steps[..., 0].max() <= 128 and steps[..., 0][steps[..., 1] > 0.5].min() >= 1
    assert steps[0, 0, 0] == 0 and steps[0, 0, 1] == 0.0
    limited = raw("marcher(steps: 3)\n" + SPHERE, "steps")
    assert limited[..., 0].max() == 3
    capped = limited[..., 2] > 0.5
    assert capped.any() and not (capped & (limited[..., 1] > 0.5)).any()


def test_id_view_gives_the_material_of_the_hit():
    text = "union(translate(sphere(0.15), (-0.2, 0, 0)) @ id 3, translate(box(0.1), (0.2, 0, 0)) @ id 5)\n"
    ids = raw(text, "id", size=(80, 40))
    row = ids[20]
    # pixel column of x on the screen z = 0 for a point at depth 1 (the objects' centres): u = x / 2
    left, right = int(40 + (-0.2 / 2) * 40), int(40 + (0.2 / 2) * 40)
    assert row[left, 1] == 1.0 and row[left, 0] == 3.0
    assert row[right, 1] == 1.0 and row[right, 0] == 5.0
    assert set(np.unique(ids[..., 0][ids[..., 1] > 0.5])) == {3.0, 5.0}


def test_lipschitz_view_is_at_most_one_on_an_exact_field_and_above_on_the_twist():
    sphere = raw(SPHERE, "lipschitz")
    assert sphere[..., 0].max() < 1.0 + 1e-2
    # the twisted cube's Jacobian has a shear of k*r: its largest singular value is above 1
    # (the field as written: marcher(step_factor: global) leaves out the local correction)
    twisted = raw("marcher(step_factor: global)\n" + TWISTED, "lipschitz", size=(64, 48))
    assert twisted[..., 0].max() > 1.5
    # with the analysis's local correction (the default) it is a bound: gradient at most 1
    corrected = raw(TWISTED, "lipschitz", size=(64, 48))
    assert corrected[..., 0].max() < 1.0 + 1e-2


def test_view_shaders_pass_glslang_for_every_view():
    if not validate.glslang_available():
        pytest.skip("glslangValidator is not installed")
    text = "light point(position: (3, 3, 1), shadow: hard)\nunion(sphere(0.2) @ id 1, plane((0, 1, 0), -0.3) @ id 2)\n"
    for name in views.VIEWS:
        shader = sdflang.compile(text, target="shadertoy", view=name).glsl
        for prefix in ("", "#define SDF_RAW\n"):
            validation = validate.validate_shadertoy(prefix + shader)
            assert validation.ok, (name, prefix, validation.log)


def test_heat_map_is_the_same_on_gl_and_in_numpy():
    x = np.linspace(-0.2, 1.2, 57)
    points = np.stack([x, np.zeros_like(x)], axis=1)
    expected = views.heat(x)
    for channel, swizzle in enumerate("rgb"):
        on_gl = gl.evaluate_points(views.heat_glsl(), f"sdfHeat(q.x).{swizzle}", points)
        assert np.max(np.abs(on_gl - expected[:, channel])) < 1e-6


def test_render_cli_writes_views_and_raw_values(tmp_path):
    from PIL import Image

    scene = tmp_path / "scene.sdf"
    scene.write_text(SPHERE)
    png, npy = tmp_path / "steps.png", tmp_path / "steps.npy"
    assert cli.main(["render", str(scene), "--view", "steps", "-o", str(png), "--raw", str(npy),
                     "--size", "64x48"]) == 0
    with Image.open(png) as image:
        assert image.size == (64, 48 + 14)  # the labels under the legend
        labels = np.asarray(image.convert("RGB"))[48:]
    assert labels.max() > 0
    values = np.load(npy)
    assert values.shape == (48, 64, 4) and values.dtype == np.float32
    assert values[..., 0].max() <= 128 and values[..., 1].max() == 1.0
    flat = tmp_path / "flat.sdf"
    flat.write_text("circle(0.3)\n")
    assert cli.main(["render", str(flat), "--view", "steps", "-o", str(tmp_path / "x.png")]) == 1
    assert not (tmp_path / "x.png").exists()
    assert cli.main(["render", str(scene)]) == 2


def test_compile_quality_presets_set_the_marcher(tmp_path, capsys):
    from sdflang.quality import PRESETS

    scene = tmp_path / "scene.sdf"
    scene.write_text("marcher(far: 7)\n" + SPHERE)  # stated steps and epsilon win: tests/test_quality.py
    for name, preset in PRESETS.items():
        assert cli.main(["compile", str(scene), "--quality", name]) == 0
        shader = capsys.readouterr().out
        assert f"const int STEPS = {preset.steps};" in shader
        assert "const float FAR = 7.0;" in shader
        result = compile_source(SourceFile(scene.read_text(), "s.sdf"), quality=name)
        assert result.scene.settings.marcher.epsilon == preset.epsilon
    steps = [PRESETS[name].steps for name in ("draft", "balanced", "exact")]
    epsilons = [PRESETS[name].epsilon for name in ("draft", "balanced", "exact")]
    assert steps == sorted(steps) and epsilons == sorted(epsilons, reverse=True)


def test_a_view_shader_calls_sceneNormal_once_and_shows_the_colour_path_s_normal():
    """Each call site of sceneNormal is a copy of the scene for the driver to compile: a view shader
    has one, the colour path's, and the normal view shows that normal: the view shader with
    SDF_VIEW 0 and its colour write replaced by the normal gives the same numbers at every hit
    (on a scene with materials, a plane and two lights)."""
    text = ("material red = material(color: (0.9, 0.2, 0.2))\nlight point(position: (1, 2, -1), shadow: hard)\n"
            "light directional(direction: (-1, 1, -1))\n"
            "union(sphere(0.2) @ red, plane((0, 1, 0), -0.3), translate(box(0.1), (0.35, -0.1, 0.2)))\n"
            "look(style: thesis)\n")  # no tone map or fog after shading: the colour path writes n as it is
    for view in views.VIEWS:
        glsl = sdflang.compile(text, target="shadertoy", view=view).glsl
        assert glsl.count("sceneNormal(") == 2, view  # its definition and one call
    glsl = sdflang.compile(text, target="shadertoy", view="normal").glsl
    write = "fragColor = vec4(color, 1.0);"
    assert glsl.count(write) == 1
    colour_path = glsl.replace("        color = shade(p, n, rd, eps);", "        color = n;", 1).replace(
        write, "fragColor = vec4(color, t >= 0.0 ? 1.0 : 0.0);")
    normals = gl.render_shadertoy("#define SDF_RAW\n" + glsl, SIZE, float_output=True)
    shaded = gl.render_shadertoy("#define SDF_VIEW 0\n" + colour_path, SIZE, float_output=True)
    hit = normals[..., 3] > 0.5
    assert hit.sum() > 0.5 * hit.size and np.array_equal(hit, shaded[..., 3] > 0.5)
    assert np.array_equal(normals[..., :3][hit], shaded[..., :3][hit])
