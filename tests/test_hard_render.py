"""The hard cases rendered: the generated Shadertoy shader on real GL, float outputs.

Every case with a ``// @render`` line is compiled to the shadertoy target and drawn at
64x48 into a float framebuffer (tests/hard_render.py): colour, depth, normal and the
rays. What must hold, for every rendered case:

* no NaN or Inf in colour, step count, depth, normal, or the rays;
* the normal at every hit has unit length;
* the hit/miss mask agrees with a float64 replay of the same rays through the reference
  evaluator, under the shader's own hit rule and far plane but with 20000 steps: pixels
  where they differ although the replay needed no more steps than the shader has are at
  most the case's ``@render`` fraction; pixels lost only to the step limit (the thesis's
  under-estimation, figure 6.4) at most its ``@underestimation`` fraction;
* with ``@normals D``, the normals at hits are within D degrees (mean) of the float64
  field's normals at the same points.

The shadow cases add analytic truths: no acne on lit surfaces, no light through thin walls.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

import sdflang
from hard_case import CASES, HARD, HardCase, load_case
from hard_render import Frame, reference_march, reference_normals, render_frame
from render_truth import segment_blocked_by_sphere, sphere_hit
from sdflang import gl, ray_bounds, reference

RENDERED = [path for path in CASES if load_case(path).render is not None]
SIZE = (64, 48)


@dataclass(frozen=True)
class Rendered:
    case: HardCase
    result: object
    frame: Frame
    replay_hit: np.ndarray  # (H, W) hits at t >= 0 of the float64 replay
    replay_steps: np.ndarray  # (H, W) steps the replay took


def render_case(case: HardCase, text: str | None = None) -> Rendered:
    text = text or case.text
    result = sdflang.compile(text, target="shadertoy", filename=f"{case.name}.sdf")
    time = case.times[0]
    frame = render_frame(text, SIZE, time=time, filename=f"{case.name}.sdf")
    marcher = result.scene.settings.marcher
    factor = marcher.step_factor if isinstance(marcher.step_factor, float) else 1.0
    t, hit, steps = reference_march(result.scene, frame.origin[..., :3], frame.ray[..., :3], marcher.epsilon,
                                    marcher.far, time=float(np.float32(time)), factor=factor,
                                    bounds=ray_bounds.scene_bounds(result.analysis))
    shape = frame.hit.shape
    return Rendered(case, result, frame, (hit & (t >= 0)).reshape(shape), steps.reshape(shape))


@pytest.fixture(scope="module", params=RENDERED, ids=lambda p: p.stem)
def rendered(request) -> Rendered:
    return render_case(load_case(request.param))


def test_there_are_rendered_cases():
    assert len(RENDERED) >= 25


def test_no_nan_or_inf_anywhere(rendered):
    frame = rendered.frame
    for name in ("color", "steps", "depth", "normal", "ray", "origin"):
        values = getattr(frame, name)
        bad = ~np.isfinite(values).all(axis=-1)
        assert not bad.any(), f"{rendered.case.name}: {bad.sum()} pixels with non-finite {name}, first at {np.argwhere(bad)[0].tolist()}"


def test_normals_have_unit_length(rendered):
    frame = rendered.frame
    lengths = np.linalg.norm(frame.normal[..., :3], axis=-1)[frame.hit]
    assert np.all(np.abs(lengths - 1.0) < 1e-4), f"{rendered.case.name}: normal lengths {lengths.min()}..{lengths.max()}"


def test_hit_mask_agrees_with_float64_replay(rendered):
    frame, case = rendered.frame, rendered.case
    steps = rendered.result.scene.settings.marcher.steps
    differ = frame.hit != rendered.replay_hit
    starved = differ & (rendered.replay_steps > steps) & ~frame.hit
    unexplained = differ & ~starved
    pixels = differ.size
    assert unexplained.sum() <= case.render * pixels, (
        f"{case.name}: {unexplained.sum()} of {pixels} pixels disagree with the float64 replay "
        f"(allowed {case.render:.2%}), first at {np.argwhere(unexplained)[0].tolist()}"
    )
    assert starved.sum() <= case.underestimation * pixels, (
        f"{case.name}: {starved.sum()} of {pixels} pixels are misses for lack of steps (allowed {case.underestimation:.2%})"
    )
    # The shader's steps view agrees: those misses stopped at its step limit, not at the far plane.
    assert np.all(frame.capped[starved])


@pytest.mark.parametrize("path", [p for p in RENDERED if load_case(p).normals is not None], ids=lambda p: p.stem)
def test_normals_match_the_field(path):
    rendered = render_case(load_case(path))
    case, frame = rendered.case, rendered.frame
    hit = frame.hit
    expected = reference_normals(rendered.result.scene, frame.points()[hit], float(np.float32(case.times[0])))
    got = frame.normal[..., :3][hit].astype(np.float64)
    angles = np.degrees(np.arccos(np.clip(np.sum(expected * got, axis=-1), -1.0, 1.0)))
    assert angles.mean() <= case.normals, f"{case.name}: mean normal error {angles.mean():.3g} degrees"


def test_normals_where_the_gradient_vanishes():
    """The shader's own sceneNormal, called at the sphere's centre (the gradient is the zero
    vector there) and on the box's medial axis (where it jumps): finite, of unit length."""
    case = load_case(HARD / "vanishing_gradient.sdf")
    glsl = sdflang.compile(case.text, target="shadertoy").glsl
    # The shadertoy target reads Shadertoy's uniforms; evaluate_points declares only iTime.
    functions = "uniform vec3 iResolution;\nuniform int iFrame;\nuniform vec4 iMouse;\n" + glsl
    points = case.points
    for h in (1e-4, 1e-3):
        call = f"sceneNormal(q.xyz, {h}, vec3(0.0, 0.0, 1.0))"
        components = [gl.evaluate_points(functions, f"{call}.{axis}", points) for axis in "xyz"]
        normals = np.stack(components, axis=-1)
        assert np.all(np.isfinite(normals)), f"non-finite normals at {points[~np.isfinite(normals).all(axis=-1)].tolist()}"
        assert np.allclose(np.linalg.norm(normals, axis=-1), 1.0, atol=1e-5)


def test_more_steps_cure_the_underestimation():
    """Thesis 6.2.1: grazing rays run out of steps; more steps help (figure 6.4). Clipping the rays
    to the slab's box cures it at 128 steps: the rays above the slab leave the box at once. The
    same slab in an unbounded scene (beside an inverted sphere, which nothing bounds) is marched
    along its whole length and shows the thesis's under-estimation again."""
    case = load_case(HARD / "fig6_4_underestimation.sdf")
    clipped = render_case(case)
    assert np.array_equal(clipped.frame.hit, clipped.replay_hit)
    assert not clipped.frame.capped.any()
    unbounded_text = case.text.replace("box((2, 0.1, 4))", "union(box((2, 0.1, 4)), invert(sphere(100)))")
    assert unbounded_text != case.text
    unbounded = render_case(case, unbounded_text)
    starved = (unbounded.frame.hit != unbounded.replay_hit) & (unbounded.replay_steps > 128)
    assert starved.sum() > 0, "the unbounded slab no longer shows the under-estimation at 128 steps"
    assert np.all(unbounded.frame.capped[starved])
    more = render_case(case, "marcher(steps: 1024)\n" + unbounded_text)
    assert np.array_equal(more.frame.hit, more.replay_hit)


def test_the_same_scene_at_two_scales_renders_the_same():
    """scale_small is scale_large shrunk 1e6 times, camera included, with epsilon and far plane
    scaled to match: the pictures' hit masks agree but for the horizon and silhouettes."""
    large = render_case(load_case(HARD / "scale_large.sdf"))
    small = render_case(load_case(HARD / "scale_small.sdf"))
    pixels = large.frame.hit.size
    assert (large.replay_hit != small.replay_hit).sum() <= 0.02 * pixels
    assert (large.frame.hit != small.frame.hit).sum() <= 0.04 * pixels


def test_specular_never_darkens_below_ambient():
    """Every term of the lighting is >= 0: a hit is never darker than its ambient colour."""
    case = load_case(HARD / "specular_backface.sdf")
    frame = render_case(case).frame
    ambient = 0.2 * np.array([0.9, 0.8, 0.2])  # material shiny, the default ambient 0.2
    colour = frame.color[..., :3][frame.hit]
    darker = np.any(colour < ambient - 1e-6, axis=-1)
    assert not darker.any(), f"{darker.sum()} of {len(colour)} hit pixels are darker than the ambient colour"


# --- shadows: analytic truths -------------------------------------------------------------------------


def _unit(v):
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


def _penumbra_ratio(points, light, centre, radius, k=8.0, samples=400):
    """min over the segment to the light of k * (distance to the sphere) / (distance along the segment):
    where it is >= 1 the improved soft shadow sees the light unoccluded by the sphere."""
    to_light = np.asarray(light) - points
    length = np.linalg.norm(to_light, axis=-1)
    directions = to_light / length[..., None]
    u = np.linspace(0.02, 1.0, samples)[None, :] * length[:, None]
    along = points[:, None, :] + directions[:, None, :] * u[..., None]
    clearance = np.linalg.norm(along - np.asarray(centre), axis=-1) - radius
    return np.min(k * clearance / u, axis=-1)


def test_no_shadow_acne_on_lit_surfaces():
    case = load_case(HARD / "shadow_acne.sdf")
    rendered = render_case(case)
    frame = rendered.frame
    centre, radius = np.array([0.0, -0.1, 0.3]), 0.2
    sun = _unit((0.8, 0.34, -0.5))
    lamp = np.array([-2.0, 3.0, -2.0])
    hit = frame.hit
    points = frame.points()[hit]
    on_sphere = np.abs(np.linalg.norm(points - centre, axis=-1) - radius) < np.abs(points[:, 1] + 0.3)
    outward = (points - centre) / np.linalg.norm(points - centre, axis=-1, keepdims=True)
    normals = np.where(on_sphere[:, None], outward, np.array([0.0, 1.0, 0.0]))
    to_lamp = lamp - points
    lamp_dir = to_lamp / np.linalg.norm(to_lamp, axis=-1, keepdims=True)
    sun_diffuse = np.maximum(normals @ sun, 0.0)
    lamp_diffuse = np.maximum(np.sum(normals * lamp_dir, axis=-1), 0.0)
    # Clear of the sphere: the sun's ray misses it by a margin, the lamp's penumbra ratio is >= 1.3;
    # on the sphere, away from its terminators (where the sphere shadows itself by right).
    sun_clear = ~np.isfinite(sphere_hit(points + 1e-3 * normals, np.broadcast_to(sun, points.shape), centre, radius + 0.02))
    lamp_clear = _penumbra_ratio(points + 1e-3 * normals, lamp, centre, radius) >= 1.3
    floor_clear = ~on_sphere & sun_clear & lamp_clear
    sphere_clear = on_sphere & (sun_diffuse > 0.2) & (lamp_diffuse > 0.2)
    expected = 0.2 + 0.4 * sun_diffuse + 0.4 * lamp_diffuse  # white, ambient 0.2, two lights of 0.4
    check = floor_clear | sphere_clear
    assert check.sum() > 0.5 * hit.sum(), "the analytic selection leaves too few pixels to check"
    colour = frame.color[..., 0][hit]
    error = np.abs(colour - expected)[check]
    assert np.all(error < 2e-3), f"{(error >= 2e-3).sum()} of {check.sum()} lit pixels are darker (acne): worst {error.max():.3g}"


def _plate_blocked(points, direction, centre, half, margin):
    """Whether rays from points along direction cross the plate |x - cx| <= hx, y = cy, |z - cz| <= hz (grown by margin)."""
    t = (centre[1] - points[:, 1]) / direction[1]
    crossing = points + direction * t[:, None]
    inside = (np.abs(crossing[:, 0] - centre[0]) <= half[0] + margin) & (np.abs(crossing[:, 2] - centre[2]) <= half[2] + margin)
    return (t > 0) & inside


def test_no_light_through_thin_walls():
    case = load_case(HARD / "thin_wall_shadow.sdf")
    rendered = render_case(case)
    frame = rendered.frame
    sun = _unit((0.15, 1.0, 0.2))
    sphere_centre, sphere_radius = np.array([-0.35, 0.05, 0.3]), 0.251
    plate_centre, plate_half = np.array([0.35, 0.0, 0.3]), np.array([0.25, 0.001, 0.25])
    points = frame.points()
    floor = frame.hit & (points[..., 1] < -0.25)  # the hit is within epsilon (~2e-3) of the floor
    p = points[floor]
    far = p + sun * 10.0
    in_sphere = segment_blocked_by_sphere(p, far, sphere_centre, sphere_radius - 0.03)
    near_sphere = segment_blocked_by_sphere(p, far, sphere_centre, sphere_radius + 0.03)
    in_plate = _plate_blocked(p, sun, plate_centre, plate_half, -0.03)
    near_plate = _plate_blocked(p, sun, plate_centre, plate_half, 0.03)
    colour = frame.color[..., 0][floor]
    shadowed, lit = in_sphere | in_plate, ~(near_sphere | near_plate)
    assert shadowed.sum() > 50 and lit.sum() > 50, "the view no longer shows both shadows and lit floor"
    assert np.all(np.abs(colour[shadowed] - 0.2) < 2e-3), (
        f"{(np.abs(colour[shadowed] - 0.2) >= 2e-3).sum()} of {shadowed.sum()} shadowed floor pixels let light through"
    )
    assert np.all(np.abs(colour[lit] - (0.2 + 0.8 * sun[1])) < 2e-3)


def test_no_light_through_a_twisted_box():
    """The hard shadow march reads the twist's bound along its own ray (sdfRay): the floor behind the
    twisted box, seen from the light, is dark wherever the float64 truth says the box blocks the
    light, and lit wherever the ray clears it (the truth: the twist alone, its local bound in every
    direction, tested against the raw field's zero set in tests/test_twist_local.py, sampled every
    h along the ray: a value > h/2 at every sample leaves no surface on the way)."""
    case = load_case(HARD / "twist_shadow.sdf")
    frame = render_case(case).frame
    assert "sdfRay = rd;" in sdflang.compile(case.text).glsl.split("float shadowHard(")[1]
    sun = _unit((-0.9, 0.3, 0.3))
    points = frame.points()
    floor = frame.hit & (points[..., 1] < -0.295)
    p = points[floor]
    solid = sdflang.compile("twist(box((0.12, 0.28, 0.12)), 14)", target="sdf")
    h, margin = 2e-3, 0.02
    along = np.arange(h, 3.0, h)
    bound = reference.distance(solid.scene, (p[:, None, :] + along[None, :, None] * sun).reshape(-1, 3),
                               corrections=solid.plan.corrections).reshape(len(p), len(along))
    blocked = np.any(bound < -margin, axis=1)
    clear = np.all(bound > h / 2 + margin, axis=1)
    assert blocked.sum() > 50 and clear.sum() > 1000, "the view no longer shows both the shadow and lit floor"
    colour = frame.color[..., 0][floor]
    assert np.all(np.abs(colour[blocked] - 0.2) < 2e-3), (
        f"{(np.abs(colour[blocked] - 0.2) >= 2e-3).sum()} of {blocked.sum()} shadowed floor pixels let light through")
    assert np.all(np.abs(colour[clear] - (0.2 + 0.8 * sun[1])) < 2e-3)
