"""Smooth combinators that blend materials (blend_union, blend_intersect, blend_subtract), on real GL.

The truth is computed apart from the generator: the operands' distances by their own formulas
in numpy (a sphere's |p - c| - r, a box's), the smooth min and max written out from their
definitions, and the weight of b's material as b's share of the blend's gradient, |df/db|, by
central differences in float64; not by the weight formula of the catalogue's GLSL. The shader's
blended surface (``sceneBlendedSurface``) is read on GL at float64 surface points, and pictures
are rendered through the same path as ``sdflang render``.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

import sdflang
from sdflang import gl, reference, validate
from sdflang.render import render_result

K = 0.2
THESIS = "look(style: thesis)\n"
# Flat materials in the thesis's look: colour = base x clamp(ambient + 0 x diffuse) = the base colour.
FLAT = ("material red = material(color: (1, 0, 0), ambient: 1, diffuse: 0)\n"
        "material blue = material(color: (0, 0, 1), ambient: 1, diffuse: 0)\n")
TWO_BALLS = "{op}(translate(sphere(0.2), (-0.15, 0, 0)) @ red, translate(sphere(0.2), (0.15, 0, 0)) @ blue, k: 0.2)"


def smin(a, b, k=K):
    """The polynomial smooth min, from its definition: min(a, b) less k/4 (1 - |a - b| / k)^2 within k."""
    return np.minimum(a, b) - np.maximum(k - np.abs(a - b), 0.0) ** 2 / (4.0 * k)


COMBINE = {  # the blend f(a, b) of each combinator, from smin: smax(a, b) = -smin(-a, -b)
    "union": lambda a, b, k: smin(a, b, k),
    "intersect": lambda a, b, k: -smin(-a, -b, k),
    "subtract": lambda a, b, k: -smin(-a, b, k),
}


def share_of_b(kind: str, a, b, k=K, step=1e-6):
    """(|df/db|, |df/da|) by central differences in float64: b's and a's shares of the blend."""
    f = COMBINE[kind]
    return (np.abs(f(a, b + step, k) - f(a, b - step, k)) / (2 * step),
            np.abs(f(a + step, b, k) - f(a - step, b, k)) / (2 * step))


def sphere(points, centre, radius):
    return np.linalg.norm(points - np.asarray(centre), axis=-1) - radius


def box(points, centre, half):
    q = np.abs(points - np.asarray(centre)) - np.asarray(half)
    return np.linalg.norm(np.maximum(q, 0.0), axis=-1) + np.minimum(q.max(axis=-1), 0.0)


def surface_points(f, low, high, count, seed=0):
    """Points of f = 0 in float64: each a bisection (60 halvings) between a sample inside and one outside."""
    rng = np.random.default_rng(seed)
    samples = rng.uniform(low, high, (count * 8, 3))
    values = f(samples)
    inside, outside = samples[values < 0], samples[values > 0]
    inner = inside[rng.integers(0, len(inside), count)]
    outer = outside[rng.integers(0, len(outside), count)]
    for _ in range(60):
        middle = 0.5 * (inner + outer)
        negative = f(middle) < 0
        inner = np.where(negative[:, None], middle, inner)
        outer = np.where(negative[:, None], outer, middle)
    return 0.5 * (inner + outer)


# Shadertoy's inputs but iTime (which the points shader declares): a whole Image-tab shader then
# compiles around sceneBlendedSurface (its mainImage reads iFrame, iResolution, ...).
INPUTS = "".join(line + "\n" for line in gl.SHADERTOY_HEADER.splitlines()
                 if line.startswith("uniform ") and "iTime;" not in line)


def on_gl(glsl: str, call: str, points: np.ndarray) -> np.ndarray:
    """``call`` (reading the point as q.xyz) evaluated on GL at each point, in float32."""
    return gl.evaluate_points(INPUTS + glsl, call, points).astype(np.float64)


def render_row(text: str, channels=None, size=(320, 240)) -> np.ndarray:
    """The middle row of the picture, RGB in [0, 1], left to right."""
    image = render_result(sdflang.compile(THESIS + text), size=size, channels=channels)
    return image[size[1] // 2, :, :3].astype(np.float64) / 255.0


TEXTURED = ("material red = material(texture: iChannel0, projection: planar, ambient: 1, diffuse: 0)\n"
            "material blue = material(color: (0, 0, 1), ambient: 1, diffuse: 0)\n")
RED_IMAGE = np.zeros((16, 16, 3), np.uint8)
RED_IMAGE[..., 0] = 255


@pytest.mark.parametrize("materials, channels", [(FLAT, None), (TEXTURED, [RED_IMAGE])], ids=["colours", "texture"])
def test_colour_runs_across_the_blend_and_switches_without_it(materials, channels):
    """Along the row through both balls' centres: with blend_union red falls and blue rises
    monotonically, no step between neighbouring pixels above 0.03; with smooth_union the colour
    jumps from red to blue at the seam."""
    columns = slice(160 - 72, 160 + 72)  # uv.x in (-0.3, 0.3): every ray hits, the far parts unblended
    blended = render_row(materials + TWO_BALLS.format(op="blend_union"), channels)[columns]
    switched = render_row(materials + TWO_BALLS.format(op="smooth_union"), channels)[columns]
    red, blue = blended[:, 0], blended[:, 2]
    assert red[0] > 0.99 and blue[0] < 0.01 and red[-1] < 0.01 and blue[-1] > 0.99
    quantum = 1.5 / 255  # 8-bit output
    assert np.all(np.diff(red) <= quantum), "red must fall monotonically across the blend"
    assert np.all(np.diff(blue) >= -quantum), "blue must rise monotonically across the blend"
    assert np.abs(np.diff(blended, axis=0)).max() < 0.03
    mixed = (red > 0.05) & (blue > 0.05)
    assert mixed.sum() > 40, "the blend zone spans many pixels of mixed colour"
    assert np.allclose(red + blue, 1.0, atol=2 * quantum)  # a mix of the two, nothing else
    steps = np.abs(np.diff(switched, axis=0)).max(axis=-1)
    assert steps.max() > 0.95 and (steps > 0.03).sum() == 1, "smooth_union switches at one seam"


BOTH = ("material a = material(color: (1, 0.1, 0), ambient: 0.2, diffuse: 0.9, specular: 0.8, exponent: 40, "
        "specular_color: (1, 1, 1))\n"
        "material b = material(color: (0, 0.5, 1), ambient: 0.6, diffuse: 0.3, specular: 0.1, exponent: 4, "
        "specular_color: (0.2, 0.4, 1))\n")
PROPERTIES = {  # GLSL of a Surface field -> its value for material a and for material b
    "color.r": (1.0, 0.0), "color.g": (0.1, 0.5), "color.b": (0.0, 1.0), "ambient": (0.2, 0.6),
    "diffuse": (0.9, 0.3), "specular": (0.8, 0.1), "exponent": (40.0, 4.0),
    "specular_r": (1.0, 0.2), "specular_g": (1.0, 0.4), "specular_b": (1.0, 1.0),
}
OPERANDS = {  # scene text of a (sphere) and b (box), and their numpy distances
    "union": ("sphere(0.25) @ a", "translate(box(0.15), (0.3, 0, 0)) @ b",
              lambda p: sphere(p, (0, 0, 0), 0.25), lambda p: box(p, (0.3, 0, 0), (0.15, 0.15, 0.15))),
    "intersect": ("sphere(0.4) @ a", "translate(box(0.35), (0.4, 0, 0)) @ b",
                  lambda p: sphere(p, (0, 0, 0), 0.4), lambda p: box(p, (0.4, 0, 0), (0.35, 0.35, 0.35))),
    "subtract": ("box(0.3) @ a", "translate(sphere(0.25), (0.25, 0.1, 0)) @ b",
                 lambda p: box(p, (0, 0, 0), (0.3, 0.3, 0.3)), lambda p: sphere(p, (0.25, 0.1, 0), 0.25)),
}


@pytest.mark.parametrize("kind", sorted(OPERANDS))
def test_every_property_is_mixed_by_the_blends_share_at_surface_points(kind):
    """At 4000 float64 surface points of the blend, each property of the shader's blended surface
    (colour, ambient, diffuse, specular, exponent, highlight colour) is a + w (b - a) with w
    = |df/db| of the two operands' numpy distances, within float32 rounding."""
    first, second, distance_a, distance_b = OPERANDS[kind]
    text = BOTH + f"blend_{kind}({first}, {second}, k: {K})"
    result = sdflang.compile(text)
    assert "sceneBlendedSurface" in result.glsl

    def f(p):
        return COMBINE[kind](distance_a(p), distance_b(p), K)

    points = surface_points(f, (-0.5, -0.5, -0.5), (0.8, 0.5, 0.5), 4000)
    assert np.abs(reference.distance(result.scene, points)).max() < 1e-9  # the field's own surface
    weight, other = share_of_b(kind, distance_a(points), distance_b(points))
    assert np.allclose(weight + other, 1.0, atol=1e-6)
    assert ((weight > 0.05) & (weight < 0.95)).sum() > 300, "many points lie in the blend"
    assert (weight < 1e-9).sum() > 300 and (weight > 1 - 1e-9).sum() > 300, "and many beyond it, on each side"
    normal = "vec3(0.0, 1.0, 0.0)"
    for field, (value_a, value_b) in PROPERTIES.items():
        values = on_gl(result.glsl, f"sceneBlendedSurface(q.xyz, {normal}).{field}", points)
        expected = value_a + weight * (value_b - value_a)
        assert np.abs(values - expected).max() < 1e-4 * max(1.0, abs(value_b - value_a)), field


def test_nested_blends_mix_the_mixes():
    """blend_union(blend_union(a, b), c) under a sharp union with a floor: the colour at surface points
    is mix(mix(A, B, w1), C, w2), w1 from a and b, w2 from smin(a, b) and c; the floor keeps its own."""
    text = ("material a = material(color: (1, 0, 0))\nmaterial b = material(color: (0, 1, 0))\n"
            "material c = material(color: (0, 0, 1))\nmaterial floor = material(color: (0.5, 0.5, 0.5))\n"
            "union(blend_union(blend_union(sphere(0.2) @ a, translate(sphere(0.15), (0.25, 0, 0)) @ b, k: 0.2),"
            " translate(sphere(0.15), (0.1, 0.25, 0)) @ c, k: 0.2), plane((0, 1, 0), -0.3) @ floor)")
    result = sdflang.compile(text)
    a = lambda p: sphere(p, (0, 0, 0), 0.2)  # noqa: E731
    b = lambda p: sphere(p, (0.25, 0, 0), 0.15)  # noqa: E731
    c = lambda p: sphere(p, (0.1, 0.25, 0), 0.15)  # noqa: E731
    floor = lambda p: p[..., 1] + 0.3  # noqa: E731

    def blob(p):
        return smin(smin(a(p), b(p)), c(p))

    points = surface_points(lambda p: np.minimum(blob(p), floor(p)), (-0.4, -0.35, -0.3), (0.5, 0.5, 0.3), 4000, seed=1)
    w1, _ = share_of_b("union", a(points), b(points))
    w2, _ = share_of_b("union", smin(a(points), b(points)), c(points))
    colours = np.array([(1, 0, 0), (0, 1, 0), (0, 0, 1)], dtype=np.float64)
    expected = (1 - w2)[:, None] * ((1 - w1)[:, None] * colours[0] + w1[:, None] * colours[1]) + w2[:, None] * colours[2]
    on_floor = floor(points) < blob(points)
    expected[on_floor] = 0.5
    assert on_floor.sum() > 100 and ((w1 > 0.05) & (w1 < 0.95) & ~on_floor).sum() > 100
    assert ((w2 > 0.05) & (w2 < 0.95) & ~on_floor).sum() > 100
    for channel, name in enumerate("rgb"):
        values = on_gl(result.glsl, f"sceneBlendedSurface(q.xyz, vec3(0.0, 1.0, 0.0)).{name}", points)
        assert np.abs(values - expected[:, channel]).max() < 1e-4, name


def _untagged(glsl: str) -> str:
    """The GLSL without the comments that tag lines with their node's position and name (the
    names differ in length, moving the columns after them)."""
    return re.sub(r" *(// \d+:\d+ .*)?$", "", glsl, flags=re.MULTILINE)


def _scene_function(glsl: str, name: str) -> str:
    match = re.search(rf"^float {name}\(vec3 p\) \{{\n.*?^\}}", glsl, re.MULTILINE | re.DOTALL)
    assert match, name
    return match.group(0)


@pytest.mark.parametrize("kind", sorted(OPERANDS))
def test_blending_leaves_the_field_unchanged(kind):
    """blend_X's sceneSDF is smooth_X's line for line (the comments naming the nodes aside),
    gives bit-identical distances on GL at 10^5 points and equal float64 reference distances."""
    first, second, _, _ = OPERANDS[kind]
    blended = sdflang.compile(BOTH + f"blend_{kind}({first}, {second}, k: {K})")
    smooth = sdflang.compile(BOTH + f"smooth_{kind}({first}, {second}, k: {K})")
    ours, theirs = _scene_function(blended.glsl, "sceneSDF"), _scene_function(smooth.glsl, "sceneSDF")
    assert _untagged(ours) == _untagged(theirs)
    points = np.random.default_rng(2).uniform(-0.6, 0.6, (100_000, 3))
    assert np.array_equal(on_gl(blended.glsl, "sceneSDF(q.xyz)", points),
                          on_gl(smooth.glsl, "sceneSDF(q.xyz)", points))
    assert np.array_equal(reference.distance(blended.scene, points), reference.distance(smooth.scene, points))
    assert "sceneBlendedSurface" not in smooth.glsl


@pytest.mark.parametrize("scene", [
    "blend_union(sphere(0.2), translate(box(0.1), (0.2, 0, 0)), k: 0.1)",  # no material at all
    "blend_union(sphere(0.2), translate(box(0.1), (0.2, 0, 0)), k: 0.1) @ red",  # one material
    "union(blend_union(sphere(0.2) @ red, translate(box(0.1), (0.2, 0, 0)) @ red, k: 0.1), plane((0, 1, 0), -0.3) @ blue)",
], ids=["untagged", "one-material", "same-material-on-both-sides"])
def test_a_blend_with_nothing_to_mix_writes_the_smooth_shader(scene):
    """Where both sides of every blend have the same material, the shader is smooth_union's line for
    line (the comments naming the nodes aside): no blended surface, no weight, the lookup by id."""
    blended = sdflang.compile(FLAT + scene)
    smooth = sdflang.compile(FLAT + scene.replace("blend_union", "smooth_union"))
    assert _untagged(blended.glsl) == _untagged(smooth.glsl)
    assert "sceneBlendedSurface" not in blended.glsl and "wSmoothUnion" not in blended.glsl


SHADERS = {
    "colours only (vec3)": FLAT + TWO_BALLS.format(op="blend_union"),
    "every property (Surface)": BOTH + "blend_subtract(box(0.3) @ a, translate(sphere(0.25), (0.25, 0.1, 0)) @ b, k: 0.1)",
    "texture": TEXTURED + TWO_BALLS.format(op="blend_union"),
    "extruded 2D blend": BOTH + "extrude(blend_intersect(circle(0.3) @ a, translate(rect(0.2), (0.2, 0)) @ b, k: 0.1), 0.1)",
    "modern look, patterns, soft shadow": (
        "material a = material(color: (1, 0.8, 0.2), specular: 0.5, pattern: checker, pattern_scale: 8)\n"
        "material b = material(color: (0.2, 0.3, 1), specular: 0.9, shininess: 4, specular_color: (1, 0.5, 0.5))\n"
        "light point(position: (1, 2, -2), shadow: soft)\nlook(aa: 2, ao: on)\n"
        "blend_union(sphere(0.2) @ a, translate(box(0.12), (0.25, 0, 0)) @ b, k: 0.15)"),
}


@pytest.mark.skipif(not validate.glslang_available(), reason="glslangValidator is not installed")
@pytest.mark.parametrize("name", sorted(SHADERS))
def test_blended_shaders_pass_glslang_and_render(name):
    result = sdflang.compile(SHADERS[name], filename="blend.sdf")
    assert "sceneBlendedSurface(p, n)" in result.glsl
    validation = validate.validate_result(result)
    assert validation.ok, validation.log
    raw = render_result(result, size=(64, 48), raw=True, channels=[RED_IMAGE])
    assert np.all(np.isfinite(raw))


def test_the_extruded_2d_blend_weighs_the_2d_distances():
    """In extrude(blend_intersect(2D a, 2D b), h), the weight comes from the profile's 2D distances."""
    result = sdflang.compile(SHADERS["extruded 2D blend"])
    rng = np.random.default_rng(3)
    points = np.column_stack([rng.uniform(-0.35, 0.45, 20_000), rng.uniform(-0.35, 0.35, 20_000), rng.uniform(-0.05, 0.05, 20_000)])
    a = np.linalg.norm(points[:, :2], axis=-1) - 0.3
    q = np.abs(points[:, :2] - (0.2, 0.0)) - 0.2
    b = np.linalg.norm(np.maximum(q, 0.0), axis=-1) + np.minimum(q.max(axis=-1), 0.0)
    weight, _ = share_of_b("intersect", a, b, k=0.1)
    values = on_gl(result.glsl, "sceneBlendedSurface(q.xyz, vec3(0.0, 0.0, -1.0)).ambient", points)
    assert ((weight > 0.05) & (weight < 0.95)).sum() > 1000
    assert np.abs(values - (0.2 + weight * (0.6 - 0.2))).max() < 1e-4
