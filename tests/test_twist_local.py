"""The twist's local Lipschitz correction (sdflang.corrections.TwistCorrection) against independent truth.

A twist about Y by k is read through the untwisting map, whose stretch at distance rho from the
axis is sigma(k rho) = (k rho + sqrt(4 + (k rho)^2)) / 2 in the worst direction and at most
sqrt(1 + (s c)^2 + 2 s c sqrt(1 - c^2)) along a unit direction v (s = k rho, c = |v_y|; the
largest |J v| over v's headings, checked against finite differences of the map). The correction
divides by these at the point's radius (grown by |d|, capped by the surface's radius where the
point lies inside it) instead of by the global L over the surface's radius. Two claims are checked, each against a truth that shares no
formula with the bound:

* in every direction (what normals, shadows and occlusion read, and the ``sdf`` target): |d| never
  exceeds the distance to the surface, a point cloud of the raw float64 field's zero set found by
  grid sign changes and bisection (tests/analysis_truth.py; cloud distances never undercut the
  true distance);
* along the marched ray (sdfRay set, on real GL): no zero of the raw float64 field on the ray
  within |d| either way, by brute force on a grid of the ray finer than the field can change sign
  between (spacing h, field Lipschitz at most Lh there: every zero lies within h/2 of a sample
  whose |value| is <= Lh/2).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import sdflang
from analysis_truth import surface
from sdflang import gl, reference
from sdflang.correction_words import node_words
from sdflang.corrections import TwistCorrection
from sdflang.emit_sdf import emit_scene_functions
from sdflang.march_plan import plan_shadertoy

TWISTED_CUBE = "twist(rotYZ(box(0.2), pi/4), 10)"
MOVED = "translate(rotXY(scale(twist(box((0.15, 0.2, 0.1)), 6), 1.5), 0.5), (0.2, -0.1, 0.05))"


def _sigma(s):
    return (s + np.sqrt(4.0 + s * s)) / 2.0


def _twist(result) -> TwistCorrection:
    found = [c for c in result.plan.corrections.values() if isinstance(c, TwistCorrection)]
    assert len(found) == 1
    return found[0]


@pytest.mark.parametrize("text", [TWISTED_CUBE, "twist(box((0.3, 0.2, 0.05)), -7)", MOVED,
                                  "union(twist(rotYZ(torus(0.25, 0.06), pi/2), 8), translate(sphere(0.1), (0.5, 0, 0)))"])
def test_the_local_bound_never_exceeds_the_distance_to_the_surface(text):
    result = sdflang.compile(text, target="sdf")
    corrections = result.analysis.corrections("auto")
    assert any(isinstance(c, TwistCorrection) for c in corrections.values())
    lo, hi = np.full(3, -0.75), np.full(3, 0.75)
    truth = surface(result.scene.root, lo, hi, 150)
    assert len(truth.cloud) > 1000
    rng = np.random.default_rng(len(text))
    picks = truth.cloud[rng.integers(0, len(truth.cloud), 30000)]
    near = picks + rng.normal(size=picks.shape) * rng.uniform(1e-3, 0.2, (len(picks), 1))
    points = np.concatenate([rng.uniform(lo, hi, (30000, 3)), near])
    distance = truth.distance(points)
    local = reference.distance(result.scene, points, corrections=corrections)
    assert np.all(np.abs(local) <= distance + 1e-9), np.max(np.abs(local) - distance)
    # what it buys: the global 1/L is the bound at the surface's radius; near the axis the
    # local one steps further (up to L times), and never less far where the surface can be
    global_factor = 1.0 / result.analysis.lipschitz
    raw = reference.distance(result.scene, points)
    assert np.all(np.sign(local) == np.sign(raw))
    inside = np.abs(raw) * global_factor > 1e-6
    gain = np.abs(local[inside]) / (np.abs(raw[inside]) * global_factor)
    assert np.max(gain) > 1.4
    # the check can fail: the raw field is no bound
    assert np.any(np.abs(raw) > distance + 1e-3)


def test_the_local_bound_holds_while_k_changes_over_time():
    result = sdflang.compile("twist(box(0.2), 8 * sin(time))", target="sdf")
    corrections = result.analysis.corrections("auto")
    assert any(isinstance(c, TwistCorrection) for c in corrections.values())
    lo, hi = np.full(3, -0.6), np.full(3, 0.6)
    for time in (0.4, 1.3, 4.0):
        truth = surface(result.scene.root, lo, hi, 120, time=time)
        points = np.random.default_rng(int(time * 10)).uniform(lo, hi, (20000, 3))
        local = reference.distance(result.scene, points, time, corrections=corrections)
        assert np.all(np.abs(local) <= truth.distance(points) + 1e-9)


def _ray_field(result, points: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """The shader's sceneSDF on real GL, float32, with sdfRay set to each point's direction."""
    helpers, functions = emit_scene_functions(result.scene, corrections=result.plan.corrections)
    glsl = "\n\n".join(helpers.sources() + [f.text() for f in functions])
    glsl += "\nfloat alongRay(vec3 p, vec3 v) {\n    sdfRay = v;\n    float d = sceneSDF(p);\n    sdfRay = vec3(0.0);\n    return d;\n}\n"
    return _per_direction(glsl, "alongRay", points, directions)


def _per_direction(glsl: str, function: str, points: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """``function(p, v)`` of ``glsl`` on real GL at each point and its direction."""
    out = np.zeros(len(points), dtype=np.float64)
    # one batch per horizontal heading; q.w carries v_y
    headings = np.arctan2(directions[:, 2], directions[:, 0])
    for heading in np.unique(headings):
        pick = headings == heading
        c, s = math.cos(heading), math.sin(heading)
        call = f"{function}(q.xyz, vec3({c!r} * sqrt(1.0 - q.w * q.w), q.w, {s!r} * sqrt(1.0 - q.w * q.w)))"
        packed = np.concatenate([points[pick], directions[pick, 1:2]], axis=1)
        out[pick] = gl.evaluate_points(glsl, call, packed)
    return out


def _free_along_ray(scene, points, directions, reach, k, rho_of, h=3e-4) -> np.ndarray:
    """Whether the raw float64 field has no zero on p + tau v, |tau| < reach, by brute force: samples
    every h, and along the ray the field changes by at most sigma(k rho_max) per unit, with rho_max
    the largest radius (in the twist's coordinates, ``rho_of``) on the stretch."""
    free = np.ones(len(points), dtype=bool)
    for start in range(0, len(points), 400):
        p, v, r = points[start:start + 400], directions[start:start + 400], reach[start:start + 400]
        steps = np.ceil(r / h).astype(int)
        count = int(steps.max()) + 1
        tau = np.linspace(-1.0, 1.0, 2 * count + 1)[None, :] * r[:, None]
        samples = p[:, None, :] + tau[..., None] * v[:, None, :]
        raw = reference.distance(scene, samples.reshape(-1, 3)).reshape(tau.shape)
        rho = rho_of(samples.reshape(-1, 3)).reshape(tau.shape).max(axis=1)
        spacing = 2 * r / (2 * count)
        slope = _sigma(k * (rho + spacing))
        free[start:start + 400] = np.all(np.abs(raw) > slope[:, None] * spacing[:, None] / 2, axis=1)
    return free


# dTwistRay's divisor at the point itself (|d| tiny, the radius cap far away): the stretch along
# sdfRay at rho = |p.xz|, for a twist of rate 10 about a = (0, 1, 0).
STRETCH = ("\nfloat stretchAlong(vec3 p, vec3 v) {\n    sdfRay = v;\n"
           "    float l = 1e-6 / dTwistRay(1e-6, p, 10.0, 1e4, vec3(0.0, 1.0, 0.0));\n"
           "    sdfRay = vec3(0.0);\n    return l;\n}\n")


def _stretch_on_gl(points: np.ndarray, directions: np.ndarray) -> np.ndarray:
    result = sdflang.compile(TWISTED_CUBE)
    helpers, functions = emit_scene_functions(result.scene, corrections=result.plan.corrections)
    glsl = "\n\n".join(helpers.sources() + [f.text() for f in functions]) + STRETCH
    return _per_direction(glsl, "stretchAlong", points, directions)


def _stretch_by_differences(points: np.ndarray, directions: np.ndarray, k: float = 10.0, h: float = 1e-6):
    """|J v| of the twist's domain map (the catalogue's float64 reference of pTwist), by central differences."""
    from sdflang.catalogue import ENTRIES

    twist = next(e for e in ENTRIES if e.name == "twist").point.reference
    ahead, behind = twist(points + h * directions, k), twist(points - h * directions, k)
    return np.linalg.norm((ahead - behind) / (2 * h), axis=1)


def test_the_stretch_along_the_ray_bounds_the_twist_map_s_jacobian_and_is_attained():
    """The divisor dTwistRay uses along the ray (on real GL) against float64 finite-difference Jacobians
    of the twist's map: never below |J v| at random points and directions, and equal to the largest
    |J v| over the headings of v at a given slope |v_y| (the bound is tight at every rho and slope)."""
    rng = np.random.default_rng(21)
    count = 12000
    headings = rng.integers(0, 24, count) * (2 * math.pi / 24) - math.pi + 0.05
    points = rng.uniform(-0.6, 0.6, (count, 3))
    vy = rng.uniform(-1.0, 1.0, count).astype(np.float32).astype(np.float64)  # as GL reads it
    horizontal = np.sqrt(1.0 - vy * vy)
    directions = np.stack([np.cos(headings) * horizontal, vy, np.sin(headings) * horizontal], axis=1)
    bound = _stretch_on_gl(points, directions)
    truth = _stretch_by_differences(points, directions)
    assert np.all(truth <= bound * (1 + 1e-5)), np.max(truth / bound)
    # attained: at each of these points and slopes, the largest |J v| over 720 headings is the bound
    picks = rng.uniform(-0.6, 0.6, (40, 3))
    slopes = np.array([0.05, 0.3, 0.6, 0.9, 1.0])
    turn = np.arange(720) * (2 * math.pi / 720) - math.pi
    p = np.repeat(picks, len(slopes) * len(turn), axis=0)
    c = np.tile(np.repeat(slopes, len(turn)), len(picks)).astype(np.float32).astype(np.float64)
    a = np.tile(turn, len(picks) * len(slopes))
    v = np.stack([np.cos(a) * np.sqrt(1 - c * c), c, np.sin(a) * np.sqrt(1 - c * c)], axis=1)
    largest = _stretch_by_differences(p, v).reshape(-1, len(turn)).max(axis=1)
    at_slope = _stretch_on_gl(p[::len(turn)], v[::len(turn)])
    np.testing.assert_allclose(largest, at_slope, rtol=2e-4)
    # what it buys over min(sigma(k rho), 1 + k rho |v_y|), the bound before it: down to sqrt(3)/2 of
    # it (at |v_y| = 1, k rho = 1/sqrt(2)), never more
    s = 10.0 * np.hypot(points[:, 0], points[:, 2])
    before = np.minimum(_sigma(s), 1.0 + s * np.abs(vy))
    assert np.all(bound <= before * (1 + 1e-5)) and np.min(bound / before) < 0.9


@pytest.mark.parametrize("text,k,frame,gain", [
    (TWISTED_CUBE, 10.0, lambda p: p, 1.3),
    # the twist's point is the scene's moved by a similarity: rotated, scaled 1.5, translated (the
    # rays' small slopes are slopes in the scene, not in the twist's tilted frame: less gain)
    (MOVED, 6.0, lambda p: (p - np.array([0.2, -0.1, 0.05])) / 1.5, 1.1),
])
def test_along_the_marched_ray_no_surface_lies_within_the_value(text, k, frame, gain):
    result = sdflang.compile(text)
    correction = _twist(result)
    assert correction.ray_axis is not None and result.plan.ray_field
    rng = np.random.default_rng(5)
    count = 3000
    points = rng.uniform(-0.5, 0.5, (count, 3))
    headings = rng.integers(0, 12, count) * (2 * math.pi / 12) - math.pi + 0.1
    vy = np.where(rng.uniform(size=count) < 0.7, rng.uniform(-0.35, 0.35, count), rng.uniform(-1.0, 1.0, count))
    vy = vy.astype(np.float32).astype(np.float64)  # as GL reads it
    horizontal = np.sqrt(1.0 - vy * vy)
    directions = np.stack([np.cos(headings) * horizontal, vy, np.sin(headings) * horizontal], axis=1)
    along = _ray_field(result, points, directions)
    reach = np.abs(along) * (1 - 1e-5)  # float32's rounding of the value
    keep = reach > 2e-3
    assert keep.sum() > 1500
    points, directions, reach = points[keep], directions[keep], reach[keep]
    rho_of = lambda p: np.linalg.norm(frame(p), axis=1)  # noqa: E731 (>= the radius in the twist's frame)
    free = _free_along_ray(result.scene, points, directions, reach, k, rho_of)
    assert free.all(), f"{(~free).sum()} rays meet the surface within the value"
    # along the ray the value steps further than the bound in every direction does
    every = np.abs(reference.distance(result.scene, points, corrections=result.plan.corrections))
    assert np.median(reach / every) > gain
    # the check can fail: a quarter more than the value meets the surface on some rays
    assert not _free_along_ray(result.scene, points, directions, reach * 1.25, k, rho_of).all()


# The twisted cube lit by a low directional light with a hard shadow and a point light with a soft one.
SHADOWED = ("light directional(direction: (-0.9, 0.3, 0.3), shadow: hard)\n"
            "light point(position: (1.5, 0.5, -1.0), shadow: soft)\n" + TWISTED_CUBE)
# The shader's uniforms that gl.evaluate_points does not declare (it declares iTime).
UNIFORMS = "uniform vec3 iResolution;\nuniform int iFrame;\nuniform vec4 iMouse;\n"


def _first_reading(glsl: str, function: str, value: str) -> str:
    """The shader with ``function``'s march recording its first reading of sceneSDF (``value``, the
    variable it reads into, and t) in ``vec2 sdfFirst`` and returning there: what the march sees."""
    head = f"float {function}("
    start = glsl.index(head)
    end = glsl.index("\n}\n", start)
    body = glsl[start:end]
    reading = f"float {value} = sceneSDF(ro + rd * t);"
    assert body.count(reading) == 1, f"{function} reads the scene otherwise: update the test"
    body = body.replace(reading, f"{reading}\n        sdfFirst = vec2({value}, t);\n        return 0.0;")
    return "vec2 sdfFirst = vec2(0.0);\n" + glsl[:start] + body + glsl[end:]


def _shadow_points(count: int, seed: int):
    """Points inside the twisted cube's bounds, off its surface, and low directions towards lights."""
    rng = np.random.default_rng(seed)
    points = rng.uniform(-0.27, 0.27, (count, 3))
    headings = rng.integers(0, 8, count) * (2 * math.pi / 8) - math.pi + 0.2
    vy = rng.uniform(0.05, 0.6, count).astype(np.float32).astype(np.float64)  # as GL reads it
    horizontal = np.sqrt(1.0 - vy * vy)
    return points, np.stack([np.cos(headings) * horizontal, vy, np.sin(headings) * horizontal], axis=1)


def test_the_hard_shadow_march_reads_the_bound_along_its_ray():
    """What shadowHard's march reads of sceneSDF (its first reading, on real GL): the field bounded
    along the shadow ray, with no zero of the raw float64 field within it on that ray; and after
    it returns, sceneSDF reads the bound in every direction again (sdfRay reset)."""
    result = sdflang.compile(SHADOWED)
    assert result.plan.ray_field
    glsl = UNIFORMS + result.glsl
    probe = _first_reading(glsl, "shadowHardRay", "d")
    probe += ("\nfloat shadowSees(vec3 p, vec3 v) {\n    shadowHard(p, v, 10.0, 1e-9);\n    return sdfFirst.x;\n}\n"
              "float shadowStart(vec3 p, vec3 v) {\n    shadowHard(p, v, 10.0, 1e-9);\n    return sdfFirst.y;\n}\n")
    points, directions = _shadow_points(3000, 11)
    seen = _per_direction(probe, "shadowSees", points, directions)
    assert np.all(_per_direction(probe, "shadowStart", points, directions) == 0.0)  # inside the bounds: read at p
    np.testing.assert_allclose(seen, _ray_field(result, points, directions), rtol=1e-5, atol=1e-7)
    reach = np.abs(seen) * (1 - 1e-5)
    keep = reach > 2e-3
    assert keep.sum() > 1500
    points, directions, reach = points[keep], directions[keep], reach[keep]
    rho_of = lambda p: np.linalg.norm(p, axis=1)  # noqa: E731
    assert _free_along_ray(result.scene, points, directions, reach, 10.0, rho_of).all()
    # what it buys: low shadow rays step further than the bound in every direction (on main's
    # shader, whose shadows read that bound, the ratio is 1)
    every = np.abs(reference.distance(result.scene, points, corrections=result.plan.corrections))
    assert np.median(reach / every) > 1.3
    # after the march, what shading reads is the bound in every direction
    after = glsl + "\nfloat afterShadow(vec3 p, vec3 v) {\n    shadowHard(p, v, 10.0, 1e-4);\n    return sceneSDF(p);\n}\n"
    np.testing.assert_allclose(_per_direction(after, "afterShadow", points, directions),
                               reference.distance(result.scene, points, corrections=result.plan.corrections),
                               rtol=1e-4, atol=2e-6)


def test_the_soft_shadow_reads_the_bound_in_every_direction():
    """The penumbra takes h for the distance from the ray to the nearest surface around it: the soft
    shadow's march reads sceneSDF's bound in every direction, which the bound along the ray is not
    (along a flat ray it is the raw field, which overestimates that distance)."""
    result = sdflang.compile(SHADOWED)
    probe = _first_reading(UNIFORMS + result.glsl, "shadowSoft", "h")
    probe += "\nfloat softSees(vec3 p, vec3 v) {\n    shadowSoft(p, v, 10.0, 1e-9, 8.0);\n    return sdfFirst.x;\n}\n"
    points, directions = _shadow_points(2000, 12)
    seen = _per_direction(probe, "softSees", points, directions)
    np.testing.assert_allclose(seen, reference.distance(result.scene, points, corrections=result.plan.corrections),
                               rtol=1e-4, atol=2e-6)
    assert np.median(np.abs(_ray_field(result, points, directions)) / np.abs(seen)) > 1.3  # the other would differ


def test_without_sdf_ray_the_shader_reads_the_bound_in_every_direction():
    result = sdflang.compile(TWISTED_CUBE)
    points = np.random.default_rng(9).uniform(-0.5, 0.5, (20000, 3))
    helpers, functions = emit_scene_functions(result.scene, corrections=result.plan.corrections)
    glsl = "\n\n".join(helpers.sources() + [f.text() for f in functions])
    on_gl = gl.evaluate_points(glsl, "sceneSDF(q.xyz)", points)
    expected = reference.distance(result.scene, points, corrections=result.plan.corrections)
    np.testing.assert_allclose(on_gl, expected, rtol=1e-4, atol=2e-6)


def test_only_a_similarity_above_the_twist_gives_a_ray_axis():
    def axis(text):
        return _twist(sdflang.compile(text)).ray_axis

    assert axis(TWISTED_CUBE) == (0.0, 1.0, 0.0)
    assert axis("rotXZ(twist(box(0.2), 5), 0.7)") == pytest.approx((0.0, 1.0, 0.0))
    # rotXY(s, a) reads s at R(-a) p: the twist's Y is (-sin a, cos a, 0) . p
    assert axis("rotXY(twist(box(0.2), 5), 0.5)") == pytest.approx((-math.sin(0.5), math.cos(0.5), 0.0))
    for text in ("repeat(twist(box(0.1), 5), (1, 1, 1))", "rotXY(twist(box(0.2), 5), time)",
                 "deform(twist(box(0.2), 5), (x, y + 0.1 * x * x, z))"):
        corrections = [c for c in sdflang.compile(text).plan.corrections.values() if isinstance(c, TwistCorrection)]
        assert all(c.ray_axis is None for c in corrections), text
    # the sdf target marches nothing: no ray, the bound in every direction
    sdf = sdflang.compile(TWISTED_CUBE, target="sdf")
    assert "sdfRay" not in sdf.glsl and "dTwist(" in sdf.glsl


def test_a_local_rule_is_checked_like_the_other_rules():
    import dataclasses

    from sdflang import rules as R
    from sdflang.catalogue import ENTRIES

    twist = next(e for e in ENTRIES if e.name == "twist")
    assert twist.rules.local is not None and twist.rules.local.rule_kind is R.TWIST_LOCAL
    R.check_entry(twist)

    def with_local(entry, rule):
        return dataclasses.replace(entry, rules=dataclasses.replace(entry.rules, local=rule))

    with pytest.raises(R.CatalogueError, match="local rule"):
        R.check_entry(with_local(twist, R.TWIST_LIPSCHITZ("a Lipschitz rule in the local slot")))
    with pytest.raises(R.CatalogueError, match="needs a reason"):
        R.check_entry(with_local(twist, R.TWIST_LOCAL("short")))
    sphere = next(e for e in ENTRIES if e.name == "sphere")
    with pytest.raises(R.CatalogueError, match="one shape operand"):
        R.check_entry(with_local(sphere, R.TWIST_LOCAL("a twist's rule on a primitive")))


def test_a_rate_on_time_is_read_at_the_frame_s_time_on_gl():
    result = sdflang.compile("twist(box(0.2), 8 * sin(time))", target="sdf")
    points = np.random.default_rng(1).uniform(-0.5, 0.5, (5000, 3))
    for time in (0.4, 1.3):
        on_gl = gl.evaluate_points(result.glsl, "sceneSDF(q.xyz)", points, time=time)
        expected = reference.distance(result.scene, points, time, corrections=result.plan.corrections)
        np.testing.assert_allclose(on_gl, expected, rtol=1e-4, atol=2e-6)
    # the bound changes with k: at 0.4 s k = 3.1, at 1.3 s k = 7.7
    a, b = (reference.distance(result.scene, points, t, corrections=result.plan.corrections) for t in (0.4, 1.3))
    assert not np.allclose(a, b)


def test_a_twist_beside_a_patterned_floor_compiles_and_its_shadows_read_their_own_ray():
    """The filtered patterns read the eye ray's direction (sdfEyeRay), set before shading: it was
    the marches' sdfRay too, declared twice (invalid GLSL), and the shadow marches inside shade()
    would have read the eye ray's direction for their own."""
    from sdflang import validate

    text = ("material floor = material(color: (0.6, 0.5, 0.4), pattern: checker)\n"
            "light directional(direction: (-0.9, 0.3, 0.3), shadow: hard)\n"
            "union(" + TWISTED_CUBE + ", plane((0, 1, 0), -0.3) @ floor)\n")
    result = sdflang.compile(text)
    assert result.plan.ray_field
    validation = validate.validate_shadertoy(result.glsl)
    assert validation.ok, validation.log
    shade = result.glsl.split("vec3 shade(")[1].split("\n}\n")[0]
    assert "sdfRay" not in shade and "sdfEyeRay" in result.glsl
    image = gl.render_shadertoy(result.glsl, (48, 27), float_output=True)
    assert np.all(np.isfinite(image))


SUN = (-0.6, 0.7, -0.4)


def _sphere_shadow_on_the_floor(shadow: str):
    """A twisted sphere about the Y axis over a floor, lit by a light towards ``SUN`` that casts a
    ``shadow``, at 320x180 on real GL: per floor pixel, its colour and how far its ray to the light
    (the shader's own origin, p + 10 eps n) clears the sphere (negative: meets it), the analytic
    distance from the ray to the centre minus r, and the shader's eps there. The twisted sphere is
    that sphere (its true distance |p| - r), but the analysis corrects it as any twist (L = 3.3)."""
    from hard_render import render_frame

    text = (f"light directional(direction: {SUN}, intensity: 0.8, shadow: {shadow})\n"
            "camera(eye: (0.4, 1.6, -2.2), target: (-0.4, -0.4, 0.5))\n"
            "union(twist(sphere(0.3), 10), plane((0, 1, 0), -0.5))\n")
    result = sdflang.compile(text)
    assert "const float HIT_SCALE" in result.glsl and "dTwistRay" in result.glsl
    frame = render_frame(text, (320, 180))
    points = frame.points()
    floor = frame.hit & (np.abs(points[..., 1] + 0.5) < 1e-3)
    p, t = points[floor], frame.depth[..., 0][floor].astype(np.float64)
    eps = 1e-3 * np.maximum(t, 1.0)  # the shader's EPSILON * max(t, 1)
    origin = p + np.array([0.0, 1.0, 0.0]) * (10.0 * eps)[:, None]
    sun = _unit3(SUN)
    along = np.maximum(-(origin @ sun), 0.0)  # the ray's nearest point to the centre (the ray starts at origin)
    gap = np.linalg.norm(origin + along[:, None] * sun, axis=1) - 0.3
    near = (gap > eps * 1.05) & (gap < 3.3 * eps)  # clear, but where the corrected field's own eps would block
    assert (gap < -1e-3).sum() > 200 and near.sum() > 20, "the view no longer shows the shadow's edge"
    return frame.color[..., 0][floor], gap, eps


def test_a_hard_shadow_on_a_corrected_field_blocks_only_within_the_true_field_s_tolerance():
    """A hard shadow's test ``d < eps`` on the corrected field counted an occluder within L eps as
    blocking (a shadow fattened by up to L); on the true field's tolerance (``HIT_SCALE * eps``, as
    the primary march's) a floor point is dark where its ray to the light meets the sphere and lit
    where the ray clears the sphere by more than eps."""
    color, gap, eps = _sphere_shadow_on_the_floor("hard")
    blocked, clear = gap < -1e-3, gap > eps * 1.05
    lit = color > 0.2 + 0.4 * _unit3(SUN)[1]
    assert not lit[blocked].any(), f"{lit[blocked].sum()} floor pixels behind the sphere are lit"
    assert lit[clear].all(), f"{(~lit[clear]).sum()} of {clear.sum()} floor pixels clear of the sphere by > eps are dark"


def test_a_soft_shadow_on_a_corrected_field_is_fully_dark_only_within_the_true_field_s_tolerance():
    """A soft shadow's test ``h < eps`` on the corrected field darkened fully wherever its ray passed
    within L eps of an occluder. On the true field's tolerance (``HIT_SCALE * eps``) a floor point
    whose ray to the light meets the sphere is fully dark (the thesis look's ambient 0.2 alone: the
    light adds nothing), and one whose ray clears the sphere by more than eps gets some light (its
    penumbra k h / t, h the corrected field's value, never 0 there)."""
    color, gap, eps = _sphere_shadow_on_the_floor("soft")
    ambient = np.float32(0.2)
    blocked, clear = gap < -1e-3, gap > eps * 1.05
    assert np.all(color[blocked] == ambient), f"{(color[blocked] != ambient).sum()} floor pixels behind the sphere get light"
    assert np.all(color[clear] > ambient), (f"{(color[clear] <= ambient).sum()} of {clear.sum()} floor pixels clear "
                                            "of the sphere by > eps are fully dark")


def _unit3(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


def test_the_words_for_a_rate_unbounded_over_time_name_no_infinite_factor():
    # They said the distances were scaled by "at least inf", and the hover "down to inf (1/L)".
    result = sdflang.compile("twist(box((0.1, 0.2, 0.1)), time)", target="sdf")
    [warning] = [d.message for d in result.diagnostics if d.severity == "warning"]
    assert "its distances are scaled by 1 / its local bound at each point" in warning
    words = " ".join(line for lines in node_words(result.analysis) for line in lines)
    assert "the axis down to 1/L, which k at run time sets, at its radius" in words
    assert "inf" not in warning.replace("unbounded", "") and "inf" not in words
    bounded = sdflang.compile("twist(box((0.1, 0.2, 0.1)), 3)", target="sdf")
    assert "at each point, at least 0." in bounded.diagnostics[0].message
