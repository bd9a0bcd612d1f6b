"""The hard cases of tests/hard/: scenes where float32 sphere tracing breaks.

Each case is a .sdf file whose header comment says what it exercises and what must
hold, and carries machine-readable lines the tests read:

* ``// @points (x, y[, z]); ...`` the case's hard points (several lines allowed);
* ``// @tolerance A`` and optionally ``// @relative R``: |sceneSDF - reference| must be
  at most ``A + R * |reference|``;
* ``// @times T ...`` the times at which the scene is evaluated (default 0.5);
* ``// @render F``: the case is also rendered (tests/test_hard_render.py), and at most a
  fraction F of its pixels may disagree in hit/miss with the float64 replay for a reason other
  than the step limit;
* ``// @underestimation G``: at most a fraction G of its pixels (default 0.005) may be misses
  only because the march ran out of steps (the replay needed more: thesis figure 6.4);
* ``// @normals D``: the rendered normals may be off the float64 field's by D degrees on average;
* ``// @warning TEXT``: the case gets a warning that begins with TEXT (one line per warning).

The emitted ``sceneSDF`` runs on real GL (float32) at the hard points, at points a
hair and a little away from each of them, and at random points of their bounding
box; it must be finite there and agree with the float64 reference evaluator, run at
the same float32 points and the same float32 time. Where a case has an analytic
answer that does not go through the catalogue's formulas, the reference is checked
against it too.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import sdflang
from hard_case import CASES, HARD, HardCase, load_case, probe_points
from sdflang import expr, gl, reference


def compiled(case: HardCase):
    return sdflang.compile(case.text, target="sdf", filename=f"{case.name}.sdf")


def evaluate_on_gl(result, points: np.ndarray, time: float) -> np.ndarray:
    swizzle = "xy" if result.scene.dim == 2 else "xyz"
    return gl.evaluate_points(result.glsl, f"sceneSDF(q.{swizzle})", points, time=time).astype(np.float64)


def float32_time(time: float) -> float:
    """iTime is a float32 uniform: the reference runs at the time the shader actually sees."""
    return float(np.float32(time))


@pytest.fixture(scope="module", params=CASES, ids=lambda p: p.stem)
def case(request) -> HardCase:
    return load_case(request.param)


def test_there_are_hard_cases():
    assert len(CASES) >= 20


def test_header_states_what_must_hold(case):
    header = [line for line in case.text.splitlines() if line.startswith("//")]
    assert header[0].startswith("// HARD CASE:"), f"{case.name}: the first line names the case"
    assert any(line.startswith("// MUST HOLD:") for line in header), f"{case.name}: no MUST HOLD line"
    assert len(case.points) >= 3
    result = compiled(case)
    assert case.points.shape[1] == result.scene.dim
    # The checker's diagnostics (the analysis's warnings about overestimates are expected), and
    # the camera's, which the case declares (@warning), each once.
    assert not result.scene.diagnostics, f"{case.name}: {result.scene.diagnostics}"
    declared = [d.message for d in result.diagnostics if "camera's eye" in d.message]
    assert len(declared) == len(case.warnings) and all(m.startswith(w) for m, w in zip(declared, case.warnings)), (
        f"{case.name}: {declared} against @warning {case.warnings}")


def test_scene_sdf_is_finite_and_matches_reference(case):
    result = compiled(case)
    points = probe_points(case)
    for time in case.times:
        on_gl = evaluate_on_gl(result, points, time)
        bad = ~np.isfinite(on_gl)
        assert not bad.any(), f"{case.name} at time {time}: non-finite sceneSDF at {points[bad][:5].tolist()}"
        expected = reference.distance(result.scene, points, time=float32_time(time),
                                      corrections=result.analysis.corrections())
        assert np.all(np.isfinite(expected)), f"{case.name} at time {time}: the reference is not finite"
        error = np.abs(on_gl - expected)
        allowed = case.tolerance + case.relative * np.abs(expected)
        worst = int(np.argmax(error - allowed))
        assert np.all(error <= allowed), (
            f"{case.name} at time {time}: sceneSDF {on_gl[worst]!r} vs reference {expected[worst]!r} "
            f"at {points[worst].tolist()} (error {error[worst]:.3g}, allowed {allowed[worst]:.3g})"
        )


# --- analytic truths, written without the catalogue's formulas ----------------------------------


def _norm(v):
    return np.sqrt(np.sum(v * v, axis=-1))


def _truth_degenerate_segment(p):
    return np.minimum(_norm(p - [0.2, 0.1, 0.0]) - 0.05, _norm(p - [-0.3, 0.0, 0.0]) - 0.1)


def _truth_flat_shapes(p):
    # The rectangle |x| <= 0.3, y = 0, |z| <= 0.2; the disk of radius 0.1 at y = 0.5; the square
    # |x| <= 0.1, |y - 0.5| <= 0.1 at z = -0.5: distance to the point clamped onto each.
    x, y, z = p[:, 0], p[:, 1], p[:, 2]
    rectangle = np.sqrt((x - np.clip(x, -0.3, 0.3)) ** 2 + y**2 + (z - np.clip(z, -0.2, 0.2)) ** 2)
    disk = np.sqrt(np.maximum(np.hypot(x, z) - 0.1, 0.0) ** 2 + (y - 0.5) ** 2)
    square = np.sqrt((x - np.clip(x, -0.1, 0.1)) ** 2 + (y - np.clip(y, 0.4, 0.6)) ** 2 + (z + 0.5) ** 2)
    return np.minimum(np.minimum(rectangle, disk), square)


def _truth_single_box(p):
    # The cube of half-size 0.3: outside, the distance to the point clamped into it; inside,
    # minus the distance to the nearest face.
    clamped = np.clip(p, -0.3, 0.3)
    outside = _norm(p - clamped)
    inside = np.min(0.3 - np.abs(p), axis=-1)
    return np.where(outside > 0, outside, -inside)


def _truth_self_subtract(p):
    return np.abs(_norm(p) - 0.2)


ANALYTIC = {
    "degenerate_segment": _truth_degenerate_segment,
    "degenerate_box": _truth_flat_shapes,
    "coincident_union": _truth_single_box,
    "self_subtract": _truth_self_subtract,
}


@pytest.mark.parametrize("name", sorted(ANALYTIC))
def test_reference_and_gl_match_analytic_truth(name):
    case = load_case(HARD / f"{name}.sdf")
    result = compiled(case)
    points = probe_points(case, seed=1)
    expected = ANALYTIC[name](points)
    assert np.max(np.abs(reference.distance(result.scene, points) - expected)) < 1e-12
    assert np.max(np.abs(evaluate_on_gl(result, points, 0.5) - expected)) < case.tolerance


def _truth_scaled_box(p, k):
    # The cube of half-size 0.1 centred at (0.1, 0, 0), scaled by k about the origin: centre
    # (0.1 k, 0, 0), half-size 0.1 |k|; at k = 0 the point at the origin.
    centre, half = np.array([0.1 * k, 0.0, 0.0]), 0.1 * abs(k)
    clamped = np.clip(p, centre - half, centre + half)
    outside = _norm(p - clamped)
    inside = np.min(half - np.abs(p - centre), axis=-1)
    return np.where(outside > 0, outside, -inside)


@pytest.mark.parametrize("time", [0.0, 1.0, -1.0])
def test_scale_through_zero_matches_analytic_truth(time):
    case = load_case(HARD / "time_scale_zero.sdf")
    result = compiled(case)
    points = probe_points(case, seed=1)
    expected = _truth_scaled_box(points, math.sin(float32_time(time)))
    assert np.max(np.abs(evaluate_on_gl(result, points, time) - expected)) < case.tolerance


def test_flat_ellipsoid_is_a_bound_of_the_ellipse_and_even_in_time():
    case = load_case(HARD / "time_ellipsoid_flat.sdf")
    result = compiled(case)
    points = probe_points(case, seed=1)
    at_zero = evaluate_on_gl(result, points, 0.0)
    # The filled ellipse x^2 / 0.3^2 + z^2 / 0.25^2 <= 1 in y = 0, sampled densely: the distance to
    # the nearest sample is at least the true distance, which the field must not exceed.
    radius, angle = np.meshgrid(np.sqrt(np.linspace(0.0, 1.0, 120)), np.linspace(0.0, 2.0 * math.pi, 360))
    samples = np.stack([0.3 * radius * np.cos(angle), 0 * radius, 0.25 * radius * np.sin(angle)], axis=-1).reshape(-1, 3)
    nearest = np.array([np.min(_norm(samples - point)) for point in points])
    assert np.min(at_zero) >= -case.tolerance
    assert np.all(at_zero <= nearest + case.tolerance), np.max(at_zero - nearest)
    # ... and at least the distance to its plane (|p / r| >= |y| / 1e-12): no point off it reads as inside.
    off = np.abs(points[:, 1]) > 1e-3
    assert np.all(at_zero[off] >= np.abs(points[off, 1]) * (1 - 1e-6) - case.tolerance)
    # sin(1) and sin(-1) of the float32 phase may differ in their last bit: within the tolerance.
    assert np.max(np.abs(evaluate_on_gl(result, points, 1.0) - evaluate_on_gl(result, points, -1.0))) < case.tolerance


def test_repeat_period_through_zero_stays_finite():
    # Not a hard case: the analysis rightly warns that the shape leaves its shrinking cell.
    result = sdflang.compile("repeat(sphere(0.1), 0.5 * sin(time))", target="sdf")
    points = np.random.default_rng(0).uniform(-0.6, 0.6, (512, 3))
    for time in (0.0, -1.0):
        assert np.all(np.isfinite(evaluate_on_gl(result, points, time)))


@pytest.mark.parametrize("name", ["degenerate_box", "self_subtract", "zero_radius", "zero_size_2d"])
def test_zero_volume_shapes_are_never_negative(name):
    case = load_case(HARD / f"{name}.sdf")
    on_gl = evaluate_on_gl(compiled(case), probe_points(case), 0.5)
    assert np.min(on_gl) >= -case.tolerance


# --- the guards cost only where the scene uses the construct they guard -------------------------


def _sdf(text: str) -> str:
    return sdflang.compile(text, target="sdf").glsl


def test_time_phase_only_for_trig_of_time_linear_arguments():
    assert "timePhase" in _sdf("rotXZ(box(0.2), 3 * time)")
    assert "timePhase" in _sdf("translate(sphere(0.1), (sin(2 * time + 1), 0, 0))")
    assert "timePhase" in _sdf("deform(sphere(0.2), (x + 0.1 * sin(x + 4 * time), y, z))")
    assert "timePhase" not in _sdf("rotXZ(box(0.2), 0.5)")
    assert "timePhase" not in _sdf("rotXZ(box(0.2), time * time)")  # not periodic in time
    assert "timePhase" not in _sdf("translate(sphere(0.1), (time, 0, 0))")  # not inside sin/cos
    assert "timePhase" not in _sdf("twist(box(0.2), time)")  # k * y: the period depends on y


def test_domain_clamps_only_for_non_constant_arguments():
    constant = _sdf("sphere(sqrt(0.04) + pow(0.5, 2) + acos(0.5) * 0.01 + log(2) * 0.01)")
    assert "sqrt" not in constant and "pow" not in constant and "acos" not in constant
    animated = _sdf("sphere(0.1 * sqrt(time))")
    assert "sqrt(max(iTime * 0.1, 0.0))" in animated or "sqrt(max(iTime, 0.0))" in animated


def test_nonzero_factor_only_for_animated_scales():
    assert "nonzeroFactor" not in _sdf("scale(sphere(0.1), -2)")
    assert "nonzeroFactor" not in _sdf("scale(sphere(0.1), (1, 2, 3))")
    assert "nonzeroFactor(sin(" in _sdf("scale(sphere(0.1), sin(time))")
    assert "nonzeroFactor" not in _sdf("repeat(sphere(0.1), 0.5)") and "nonzeroFactor(" in _sdf("repeat(sphere(0.1), 2 + sin(time))")
    assert "1.0e-12" not in _sdf("ellipsoid((0.3, 0.2, 0.1))")
    assert "max(abs(0.2 * sin(" in _sdf("ellipsoid((0.3, 0.2 * sin(time), 0.1))")
    vector = _sdf("scale(sphere(0.1), (1, cos(time), 2))")
    assert vector.count("nonzeroFactor(cos(") == 2 and "nonzeroFactor(1.0)" not in vector  # point and distance


def test_safe_normalize_only_for_animated_directions():
    assert "max(" not in _sdf("plane((1, 2, 0), 0.1)")
    animated = _sdf("plane((time, 1, 0), 0.1)")
    assert "max(sqrt(iTime * iTime + 1.0), 1.0e-18)" in animated  # a sum of squares: no sqrt clamp


def test_period_split_is_exact_in_float32():
    for k in (1.0, 3.0, -7.0, 2.5, 100.0, 1e-3):
        hi, mid, lo = expr.period_split(k)
        for part in (hi, mid):
            assert float(np.float32(part)) == part
            assert part == 0 or abs(math.frexp(part)[0] * 256 - round(math.frexp(part)[0] * 256)) == 0
        assert abs(hi + mid + lo - 2 * math.pi / abs(k)) <= 1e-13 * 2 * math.pi / abs(k) + 1e-30


def test_time_linear_decomposition():
    def split(text):
        scene = sdflang.compile(f"translate(sphere(0.1), ({text}, 0, 0))").scene
        return expr.time_linear(scene.root.prepared_argument("v").items[0])

    k, rest = split("3 * time + 1")
    assert (k, rest) == (3.0, expr.Const(1.0))
    k, rest = split("(time - 2) / 4")
    assert k == 0.25 and rest == expr.Const(-0.5)
    assert split("time * time") is None
    assert split("sin(time)") is None
    assert split("0.5") is None
