"""Ray clipping (sdflang.ray_bounds, ``sceneSpan`` in the shader) never cuts the scene.

Truth is the float64 reference field (sdflang.reference), never the regions' own formulas:

* every point where the reference distance is <= 0 (the solid, its surface included) lies
  in the regions the analysis gives, for the examples, the hard cases and scenes made to be
  awkward (planes at angles, translated, intersected, inverted, empty, on time);
* the generated ``sceneSpan`` of the shader, run on real GL in float32 and chained as the
  march chains it, covers every sample of random rays that lies in the solid, and a ray
  whose samples miss every region... is simply not asked about: covering more is allowed;
* a ray that meets no region takes no step (the steps view counts 0 evaluations).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import sdflang
from hard_case import CASES, load_case
from sdflang import gl, ray_bounds, reference, views
from sdflang.compile_bench import scene_of_nodes

ROOT = Path(__file__).parent.parent
EXAMPLES = sorted((ROOT / "examples").rglob("*.sdf"))

AWKWARD = {
    "tilted_plane": "union(plane((1, 2, -0.5), -0.2), sphere(0.2))",
    "translated_plane": "union(translate(plane((0.3, 1, 0.1)), (0.1, -0.3, 0.2)), box(0.1))",
    "intersected_planes": "intersect(sphere(0.4), plane((1, 1, 0), 0.1), plane((0, -1, 1), 0.05))",
    "subtract": "subtract(box(0.3), translate(sphere(0.25), (0.1, 0.1, 0)))",
    "invert": "union(sphere(0.2), invert(sphere(3)))",
    "empty_intersection": "union(intersect(translate(sphere(0.1), (1, 0, 0)), sphere(0.1)), translate(box(0.1), (0, 0.5, 0)))",
    "moving": "union(translate(sphere(0.2), (sin(time), 0, 0)), plane((0, 1, 0), -0.3))",
    "twist_over_plane": "union(twist(box(0.2), 6), translate(plane((0, 1, 0)), (0, -0.25, 0)))",
    "repeat": "intersect(repeat(sphere(0.1), (0.3, 0.3, 0.3)), box((0.6, 0.2, 0.6)))",
    # More operands than ray_bounds.MAX_REGIONS: their boxes are grouped into hulls (small ones thin).
    "many_primitives": scene_of_nodes(2 * 60 + 2),
    "many_moving": "union(translate(sphere(0.05), (sin(time), 0.3, 0)),\n" + scene_of_nodes(2 * 40 + 2)[6:],
}


def _compiled(text: str, filename: str = "scene.sdf"):
    return sdflang.compile(text, target="shadertoy", filename=filename)


def _scenes():
    for path in EXAMPLES:
        yield path.stem, path.read_text(encoding="utf-8")
    for path in CASES:
        yield f"hard_{path.stem}", load_case(path).text
    yield from AWKWARD.items()


def _three_d(items):
    out = []
    for name, text in items:
        try:
            result = _compiled(text)
        except sdflang.CompileError:
            continue
        if result.scene.dim == 3:
            out.append((name, text))
    return out


SCENES = _three_d(_scenes())


def _solid_samples(scene, rng, time=0.0, count=60000):
    """Points of the solid (reference distance <= 0) in the cube the camera sees, and near the origin."""
    eye = np.asarray(scene.settings.camera.eye, dtype=np.float64)
    extent = 1.0 + float(np.abs(eye).max())
    points = np.concatenate([rng.uniform(-extent, extent, (count, 3)), rng.uniform(-0.6, 0.6, (count, 3))])
    d = reference.distance(scene, points, time)
    return points[d <= 0.0]


@pytest.mark.parametrize("name,text", SCENES, ids=[name for name, _ in SCENES])
def test_the_solid_lies_in_the_regions(name, text):
    result = _compiled(text)
    regions = ray_bounds.scene_bounds(result.analysis)
    rng = np.random.default_rng(12)
    for time in (0.0, 1.3, 4.0):
        solid = _solid_samples(result.scene, rng, time)
        outside = ~ray_bounds.inside(regions, solid)
        assert not outside.any(), f"{name}: solid points outside the regions, e.g. {solid[outside][:3].tolist()}"


def test_awkward_scenes_are_bounded_where_they_can_be():
    bounded = {name: ray_bounds.scene_bounds(_compiled(text).analysis) for name, text in AWKWARD.items()}
    assert bounded["invert"] is None
    for name in ("tilted_plane", "translated_plane", "intersected_planes", "subtract", "moving", "repeat"):
        assert bounded[name] is not None, name
    # The tilted plane is its own half-space: a ground plane at an angle is an analytic floor.
    assert any(len(region.halfspaces) == 1 and region.halfspaces[0].axis is None for region in bounded["tilted_plane"])


def test_a_union_of_many_operands_is_clipped_to_a_few_hulls_of_their_boxes():
    few = ray_bounds.scene_bounds(_compiled(scene_of_nodes(2 * 20 + 2)).analysis)
    assert len(few) == 21  # the plane's half-space and each primitive's box
    many = _compiled(scene_of_nodes(2 * 60 + 2))
    regions = ray_bounds.scene_bounds(many.analysis)
    assert len(regions) == 1 + ray_bounds.GROUPS
    assert len(regions[0].halfspaces) == 1  # the ground plane stays an analytic floor
    # Each primitive's box lies in a hull: its corners are inside the regions without any growth.
    for node in many.scene.root.children[1:]:
        box = many.analysis.node(node).bbox
        corners = np.array([[box.lo[0] if i & 1 else box.hi[0], box.lo[1] if i & 2 else box.hi[1],
                             box.lo[2] if i & 4 else box.hi[2]] for i in range(8)])
        assert ray_bounds.inside(regions[1:], corners).all()
    # The hulls hold a grid of primitives small against the far plane's tolerance: all of it is theirs.
    assert all(region.thin for region in regions[1:])
    # The shader tests a handful of regions, not one per primitive.
    assert many.glsl.count(" = clipSlab(") == 3 * ray_bounds.GROUPS


# The chain of spans as the march walks it, written again for the test: 1.0 where t lies in a
# span, 0.0 where the chain passes it by.
_COVERS = """
float spanCovers(vec3 ro, vec3 rd, float t, float far) {
    vec2 span = sceneSpan(ro, rd, 0.0, far, 0.0, vec2(0.0));
    for (int i = 0; i < 64; i++) {
        if (span.x > span.y) return 0.0;
        if (t >= span.x && t <= span.y) return 1.0;
        if (t < span.x) return 0.0;
        span = sceneSpan(ro, rd, span.y, far, 0.0, vec2(0.0));
    }
    return 0.0;
}
"""
_UNIFORMS = ("uniform vec3 iResolution;\nuniform int iFrame;\nuniform vec4 iMouse;\n"
             + "".join(f"uniform sampler2D iChannel{i};\n" for i in range(4)))


@pytest.mark.parametrize("name", ["fig4_5_shadows", "fig5_27_twisted_cube", "hero", "tilted_plane", "translated_plane",
                                  "intersected_planes", "subtract", "empty_intersection", "twist_over_plane", "repeat",
                                  "hard_far_from_origin", "hard_camera_inside", "many_primitives"])
def test_the_shader_spans_cover_the_solid_along_rays(name):
    text = dict(SCENES)[name]
    result = _compiled(text)
    far = result.scene.settings.marcher.far
    functions = _UNIFORMS + result.glsl + _COVERS
    rng = np.random.default_rng(3)
    eye = np.asarray(result.scene.settings.camera.eye, dtype=np.float64)
    origins = [eye, np.zeros(3), rng.uniform(-0.5, 0.5, 3), eye * 1.7 + 0.1]
    checked = 0
    for origin in origins:
        directions = rng.normal(size=(300, 3))
        directions /= np.linalg.norm(directions, axis=-1, keepdims=True)
        t = np.linspace(0.0, far, 700)
        rays = np.repeat(directions, len(t), axis=0)
        ts = np.tile(t, len(directions))
        samples = origin + rays * ts[:, None]
        solid = reference.distance(result.scene, samples) <= 0.0
        if not solid.any():
            continue
        queries = np.concatenate([rays[solid], ts[solid, None]], axis=-1).astype(np.float32)
        # The origin goes in as GLSL literals (float32, as a camera's eye would be).
        ro = "vec3(" + ", ".join(repr(float(np.float32(v))) for v in origin) + ")"
        covered = gl.evaluate_points(functions, f"spanCovers({ro}, normalize(q.xyz), q.w, {far!r})", queries)
        missed = covered < 0.5
        checked += len(queries)
        assert not missed.any(), (f"{name}: {missed.sum()} solid samples outside every span, e.g. origin "
                                  f"{origin.tolist()} ray {queries[missed][0].tolist()}")
    assert checked > 20, f"{name}: too few solid samples to check"


def test_rays_that_miss_the_bounds_take_no_step():
    text = (ROOT / "examples" / "fig4_5_shadows.sdf").read_text(encoding="utf-8")
    viewed = sdflang.compile(text, target="shadertoy", filename="fig4_5_shadows.sdf", view="color").glsl
    steps = gl.render_shadertoy(views.view_defines("steps", raw=True) + viewed, (96, 54), gl.ShadertoyInputs(),
                                float_output=True)
    # The thesis's camera looks along +z from (0, 0, -1): the upper rows see the sky above the
    # sphere's box (y > 0.2 for every t), which no ray there enters.
    top = steps[:8]
    assert np.all(top[..., 0] == 0.0) and np.all(top[..., 1] < 0.5)
    floor = steps[-8:]
    assert np.all(floor[..., 1] > 0.5) and floor[..., 0].max() <= 2.0  # the floor is analytic: a step or two


def test_bounds_off_marches_every_ray_from_the_eye():
    text = (ROOT / "examples" / "fig4_5_shadows.sdf").read_text(encoding="utf-8")
    counts = {}
    for setting in ("on", "off"):
        viewed = sdflang.compile(f"marcher(bounds: {setting})\n" + text, target="shadertoy", view="color").glsl
        steps = gl.render_shadertoy(views.view_defines("steps", raw=True) + viewed, (96, 54), gl.ShadertoyInputs(),
                                    float_output=True)
        counts[setting] = steps
    assert counts["off"][:8, ..., 0].min() >= 2  # the sky is marched out to the far plane
    # The same picture but at the horizon, where unclipped rays run out of steps along the floor.
    assert np.mean((counts["on"][..., 1] > 0.5) != (counts["off"][..., 1] > 0.5)) < 0.02
    assert counts["off"][..., 0].mean() > 5 * counts["on"][..., 0].mean()


@pytest.mark.parametrize("text", ["union(twist(box(0.2), 5), invert(sphere(50)))",
                                  "marcher(bounds: off)\ntwist(box(0.2), 5)"])
def test_an_unbounded_over_relaxed_march_ends_at_the_far_plane(text):
    """Nothing bounds these rays: the march (over-relaxed, the field being corrected) must end at the
    far plane, not stop at the step limit there (a span of zero length at the far plane is empty)."""
    viewed = sdflang.compile(text, target="shadertoy", view="color").glsl
    assert "RELAX" in viewed
    steps = gl.render_shadertoy(views.view_defines("steps", raw=True) + viewed, (64, 36), gl.ShadertoyInputs(),
                                float_output=True)
    assert (steps[..., 1] > 0.5).any() and not (steps[..., 2] > 0.5).any()


def test_a_region_beyond_float32_s_range_is_clipped_at_its_largest_value():
    # The turned box of a sphere of radius 3.3e38 reaches 4.7e38: writing its clip was an
    # internal error (a non-finite float32 literal), found by tests/test_fuzz.py.
    result = sdflang.compile_text("rotXZ(sphere(3.3e38), 1)", "scene.sdf", validate=True)
    assert result.ok and not result.internal_errors
    assert "-3.4028235e38, 3.4028235e38" in result.glsl
    # So was a twist's radius and box of a shape that large (sceneSDF's local correction).
    for target in ("shadertoy", "sdf"):
        twisted = sdflang.compile_text("twist(box(3e38), 1)", "scene.sdf", target=target, validate=True)
        assert twisted.ok and not twisted.internal_errors
