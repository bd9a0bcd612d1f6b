"""clamp, mix and smoothstep: GLSL's meaning, and interval and derivative rules that hold.

* Their float64 semantics (sdflang.expr) are GLSL's formulas, checked against values
  written out here (clamp(x, lo, hi) = min(max(x, lo), hi), mix = a (1 - t) + b t,
  smoothstep = t^2 (3 - 2t) with t = clamp((x - e0) / (e1 - e0), 0, 1)) and on real GL
  against GLSL's own built-ins, reversed and equal edges included.
* Over random boxes, with arguments that are random affine functions of x and y, every
  sampled value lies in the interval sdflang.interval computes, and every secant slope
  along x and y on a fine grid lies within the derivative bound (the deform analysis
  reads those bounds as Lipschitz constants).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sdflang import gl
from sdflang import interval as iv
from sdflang.expr import Const, Coord, apply, evaluate, to_glsl

X, Y = Coord(0), Coord(1)


def _affine(a: float, b: float, c: float):
    return apply("+", apply("+", apply("*", Const(a), X), apply("*", Const(b), Y)), Const(c))


coefficients = st.floats(-3, 3).map(lambda v: round(v, 3))
affine = st.tuples(coefficients, coefficients, coefficients).map(lambda abc: _affine(*abc))
constant = coefficients.map(Const)
argument = st.one_of(affine, constant)
boxes = st.tuples(st.floats(-2, 2), st.floats(0.01, 1.5), st.floats(-2, 2), st.floats(0.01, 1.5))


def _grid(box, count=60):
    x0, wx, y0, wy = box
    xs = np.linspace(x0, x0 + wx, count)
    ys = np.linspace(y0, y0 + wy, count)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    return np.stack([gx, gy], axis=-1), xs[1] - xs[0], ys[1] - ys[0]


def _check(expr, box):
    x0, wx, y0, wy = box
    coords = [iv.Interval.of(np.array([x0]), np.array([x0 + wx])), iv.Interval.of(np.array([y0]), np.array([y0 + wy]))]
    value = iv.evaluate(expr, coords)
    dual = iv.evaluate_with_gradient(expr, coords)
    grid, dx, dy = _grid(box)
    values = np.broadcast_to(evaluate(expr, point=grid), grid.shape[:2])
    slack = 1e-9 * (1 + np.max(np.abs(values)))
    assert np.all(values >= value.lo[0] - slack) and np.all(values <= value.hi[0] + slack), (expr, box)
    for axis, step in ((0, dx), (1, dy)):
        slopes = np.diff(values, axis=axis) / step
        lo, hi = dual.grad[axis].lo[0], dual.grad[axis].hi[0]
        tolerance = 1e-6 * (1 + np.max(np.abs(slopes)))
        assert np.all(slopes >= lo - tolerance) and np.all(slopes <= hi + tolerance), (expr, box, axis, lo, hi,
                                                                                        slopes.min(), slopes.max())


@settings(max_examples=300, deadline=None)
@given(name=st.sampled_from(["clamp", "mix", "smoothstep"]), a=argument, b=argument, c=argument, box=boxes)
def test_values_and_slopes_stay_inside_the_bounds(name, a, b, c, box):
    _check(apply(name, a, b, c), box)


def test_steep_and_reversed_smoothsteps_stay_inside_the_bounds():
    for edges in [(0.0, 1e-3), (0.5, -0.5), (0.2, 0.2), (-1.0, 1.0)]:
        expr = apply("smoothstep", Const(edges[0]), Const(edges[1]), X)
        for box in [(-1, 2, -1, 1), (-0.01, 0.02, 0, 1), (0.15, 0.1, 0, 1), (0.5, 0.5, 0, 1)]:
            _check(expr, box)


def _written_out(name, a, b, c):
    if name == "clamp":
        return np.minimum(np.maximum(a, b), c)
    if name == "mix":
        return a * (1 - c) + b * c
    e0, e1, x = a, b, c
    with np.errstate(all="ignore"):
        t = np.where(e0 == e1, (x >= e0).astype(float), np.clip((x - e0) / np.where(e0 == e1, 1, e1 - e0), 0, 1))
    return t * t * (3 - 2 * t)


@pytest.mark.parametrize("name", ["clamp", "mix", "smoothstep"])
def test_the_float64_meaning_is_the_glsl_formula(name):
    rng = np.random.default_rng(1)
    a, b, c = (rng.uniform(-2, 2, 5000) for _ in range(3))
    if name == "smoothstep":
        b[:500] = a[:500]  # equal edges: a step at e0
    expr = apply(name, Coord(0), Coord(1), Coord(2))
    points = np.stack([a, b, c], axis=-1)
    assert np.allclose(evaluate(expr, point=points), _written_out(name, a, b, c), rtol=0, atol=1e-12)


SMOOTHSTEP_CASES = [
    (Const(-0.3), Const(0.4), X),  # GLSL's smoothstep
    (Const(0.4), Const(-0.3), X),  # reversed edges: 1 - smoothstep(e1, e0, x)
    (Const(0.1), Const(0.1), X),  # equal edges: step(e0, x)
    (apply("*", Const(0.5), Y), Const(0.6), X),  # edges that vary: the helper
    (Y, Y, X),
]


@pytest.mark.parametrize("edges", SMOOTHSTEP_CASES, ids=["glsl", "reversed", "equal", "varying", "equal-varying"])
def test_smoothstep_on_gl_matches_the_reference(edges):
    expr = apply("smoothstep", *edges)
    needs: set = set()
    text = to_glsl(expr, point="q", needs=needs)
    from sdflang.expr import EXPRESSION_HELPERS

    helpers = "\n".join(EXPRESSION_HELPERS[name] for name in sorted(needs))
    rng = np.random.default_rng(5)
    points = rng.uniform(-1, 1, (20_000, 3)).astype(np.float32).astype(np.float64)
    points[:2000, 0] = points[:2000, 1]  # x on the varying edge
    expected = evaluate(expr, point=points)
    on_gl = gl.evaluate_points(helpers + "\nfloat f(vec3 q) { return " + text + "; }", "f(q.xyz)", points)
    near_edge = np.abs(points[:, 0] - 0.1) < 1e-6  # float32 may round x to the other side of a step
    assert np.max(np.abs(on_gl - expected)[~near_edge]) < 1e-5, text
