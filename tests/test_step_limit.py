"""The step limit of a march over corrected parts (sdflang.march_plan.step_limit).

A part corrected by 1/L steps L times shorter near its surface than its raw field would; rays
that graze the twisted cube's faces just outside the hit tolerance crawl along them, and with
the 128 steps that a raw march needs 0.048 % of its rays stopped at the limit (62 pixels at
480x270, 12 of them holes against a strict render). The truth here is a strict render (step
factor 0.25 < 1/L, epsilon 1e-5, 4096 steps), on real GL.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import sdflang
from sdflang import gl, views
from sdflang.corrections import ScaledCorrection
from sdflang.expr import Const
from sdflang.march_plan import STEP_LIMIT_MAX_SCALE, step_limit

ROOT = Path(__file__).parent.parent
TWIST = (ROOT / "examples" / "fig5_27_twisted_cube.sdf").read_text(encoding="utf-8")
STRICT = "marcher(step_factor: 0.25, steps: 4096, epsilon: 0.00001)\n"


def _render(text: str, view: str, size=(480, 270)) -> np.ndarray:
    glsl = sdflang.compile(text, filename="scene.sdf", view="color").glsl
    return gl.render_shadertoy(views.view_defines(view, raw=True) + glsl, size, gl.ShadertoyInputs(), float_output=True)


def test_the_twisted_cube_leaves_no_ray_at_the_step_limit_and_no_hole():
    steps = _render(TWIST, "steps")
    assert int((steps[..., 2] > 0.5).sum()) == 0  # no ray stopped by the limit
    hit = _render(TWIST, "depth")[..., 1] > 0.5
    strict = _render(STRICT + TWIST, "depth")[..., 1] > 0.5
    assert int((strict & ~hit).sum()) == 0  # no ray that the strict march sees hit misses
    assert (hit != strict).mean() <= 0.0015
    assert steps[..., 0].mean() <= 9.0


def test_the_limit_grows_by_the_largest_correction():
    def corrections(*factors):
        return {i: ScaledCorrection(Const(f), f) for i, f in enumerate(factors)}

    assert step_limit(128, {}) == 128
    assert step_limit(128, corrections(0.5)) == 256
    assert step_limit(128, corrections(0.9, 1 / 3.73)) == 512  # ceil(3.73) = 4
    assert step_limit(100, corrections(1e-3)) == 100 * STEP_LIMIT_MAX_SCALE


def test_the_shader_states_both_limits():
    glsl = sdflang.compile(TWIST).glsl
    assert "const int STEPS = 512;" in glsl and "128 full steps, 4x" in glsl
    exact = sdflang.compile("sphere(0.3)").glsl
    assert "const int STEPS = 128;" in exact


# --- the box term of a correction where rays are clipped inside its box (march_plan.unguarded) ---

TWO_TWISTS = ("union(translate(twist(box(0.1), 10), (-1, 0, 0)), translate(twist(box(0.1), 10), (1, 0, 0)))\n")


def _kinds(corrections):
    """The corrections' types, "+box" where they keep a box term."""
    return sorted(type(c).__name__ + ("+box" if getattr(c, "lo", None) is not None else "") for c in corrections.values())


def test_a_lone_corrected_part_inside_its_clip_box_drops_the_box_term():
    result = sdflang.compile(TWIST)
    assert _kinds(result.analysis.corrections("auto")) == ["TwistCorrection+box"]
    assert _kinds(result.plan.corrections) == ["TwistCorrection"]
    assert "dBoxed3(" not in result.glsl
    # bounds: off marches from the eye: the box term is what crosses empty space at full speed
    assert _kinds(sdflang.compile("marcher(bounds: off)\n" + TWIST).plan.corrections) == ["TwistCorrection+box"]
    # two parts far apart: a ray clipped to one part's box still evaluates the other part
    assert _kinds(sdflang.compile(TWO_TWISTS).plan.corrections) == ["TwistCorrection+box", "TwistCorrection+box"]
    # a part without a local rule keeps the global 1/L (a deform's over its guard box)
    assert _kinds(sdflang.compile("deform(box(0.2), (x, y + 0.3 * sin(8 * x), z))").plan.corrections) == [
        "ScaledCorrection"]


def test_where_the_march_runs_the_field_is_unchanged_and_a_bound():
    from sdflang import ray_bounds, reference

    result = sdflang.compile(TWIST)
    scene, boxed, plain = result.scene, result.analysis.corrections("auto"), dict(result.plan.corrections)
    rng = np.random.default_rng(12)
    points = rng.uniform(-0.45, 0.45, size=(200000, 3))
    tolerance = 0.5 * scene.settings.marcher.epsilon * (1.0 + scene.settings.marcher.far)  # the largest growth
    reached = points[ray_bounds.inside(result.plan.bounds, points, tolerance)]
    assert len(reached) > 50000
    with_box = reference.distance(scene, reached, corrections=boxed)
    without = reference.distance(scene, reached, corrections=plain)
    outside = with_box > 0.0
    assert outside.sum() > 10000
    np.testing.assert_array_equal(without[outside], with_box[outside])  # the same march
    assert np.all(np.sign(without) == np.sign(with_box))  # the same solid
    # A bound: 1-Lipschitz between random close pairs (the raw twisted field is 3.7 times steeper).
    step = rng.normal(size=reached.shape)
    step *= rng.uniform(1e-4, 0.05, size=(len(reached), 1)) / np.linalg.norm(step, axis=1, keepdims=True)
    change = np.abs(reference.distance(scene, reached + step, corrections=plain) - without)
    assert np.all(change <= np.linalg.norm(step, axis=1) * (1 + 1e-9) + 1e-12)
    raw = reference.distance(scene, reached)
    raw_change = np.abs(reference.distance(scene, reached + step) - raw)
    assert np.max(raw_change / np.linalg.norm(step, axis=1)) > 2.0  # the check can fail: the raw field is not a bound
