"""Interval arithmetic and its derivatives (sdflang.interval) enclose the true values.

Random expressions of the language's operations and functions in x, y and time; random
boxes. Every value at points sampled in the box (and at sampled times) must lie in the
computed interval, and every complex-step derivative in the derivative's interval (smooth, analytic functions
only: a kink or a jump has no complex-step derivative).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from sdflang import interval as iv
from sdflang.expr import Const, Coord, FoldError, Time, apply, evaluate

SMOOTH_UNARY = ["sin", "cos", "exp", "atan", "neg"]
ROUGH_UNARY = ["abs", "sqrt", "floor", "fract", "tan", "log", "asin", "acos", "nonzero"]
BINARY = ["+", "-", "*", "/", "min", "max"]


@st.composite
def expressions(draw, depth: int = 4, smooth: bool = False):
    if depth == 0 or draw(st.integers(0, 3)) == 0:
        leaf = draw(st.sampled_from(["x", "y", "c", "t"]))
        if leaf == "c":
            return Const(draw(st.sampled_from([-2.0, -0.5, 0.3, 1.0, 3.0])))
        if leaf == "t":
            return apply("sin", Time())
        return Coord(0 if leaf == "x" else 1)
    unary = SMOOTH_UNARY if smooth else SMOOTH_UNARY + ROUGH_UNARY + ["pow"]
    binary = ["+", "-", "*"] if smooth else BINARY
    if draw(st.booleans()):
        name = draw(st.sampled_from(unary))
        args = [draw(expressions(depth - 1, smooth))]
        if name == "pow":
            args.append(Const(draw(st.sampled_from([-1.0, 0.5, 2.0]))))
    else:
        name = draw(st.sampled_from(binary))
        args = [draw(expressions(depth - 1, smooth)), draw(expressions(depth - 1, smooth))]
    try:
        return apply(name, *args)
    except FoldError:  # a constant outside the function's domain: a compile-time error, not a value
        return args[0]


boxes = st.tuples(st.floats(-3, 3), st.floats(0.001, 2), st.floats(-3, 3), st.floats(0.001, 2))


def _sample(box, count=400, seed=0):
    x0, wx, y0, wy = box
    rng = np.random.default_rng(seed)
    points = np.stack([rng.uniform(x0, x0 + wx, count), rng.uniform(y0, y0 + wy, count)], axis=-1)
    corners = np.array([[x0, y0], [x0 + wx, y0], [x0, y0 + wy], [x0 + wx, y0 + wy]])
    return np.concatenate([points, corners]), rng.uniform(-50, 50, count + 4)


def _coords(box):
    x0, wx, y0, wy = box
    return [iv.Interval.of(np.array([x0]), np.array([x0 + wx])), iv.Interval.of(np.array([y0]), np.array([y0 + wy]))]


@settings(max_examples=300, deadline=None)
@given(expr=expressions(), box=boxes)
def test_values_lie_in_the_interval(expr, box):
    points, times = _sample(box)
    enclosure = iv.evaluate(expr, _coords(box))
    with np.errstate(all="ignore"):
        values = np.array([evaluate(expr, t, p[None, :]) for p, t in zip(points, times)], dtype=np.float64).ravel()
    finite = np.isfinite(values)
    assert np.all(values[finite] >= enclosure.lo[0]) and np.all(values[finite] <= enclosure.hi[0]), (
        f"{expr}: values {values[finite].min()}..{values[finite].max()} outside [{enclosure.lo[0]}, {enclosure.hi[0]}]")


@settings(max_examples=200, deadline=None)
@given(expr=expressions(smooth=True), box=boxes)
def test_derivatives_lie_in_the_interval(expr, box):
    # The smooth functions are analytic, so the complex-step derivative Im f(p + ih) / h is
    # exact to rounding: no difference of nearly equal values (a central difference of
    # x + exp(y * y) loses its slope to cancellation where exp(y * y) is large).
    points, times = _sample(box, count=100)
    dual = iv.evaluate_with_gradient(expr, _coords(box))
    h = 1e-20
    for axis in (0, 1):
        step = np.zeros(2, dtype=complex)
        step[axis] = 1j * h
        with np.errstate(all="ignore"):
            slope = np.array([np.imag(evaluate(expr, t, (p + step)[None, :])) / h for p, t in zip(points, times)],
                             dtype=np.float64).ravel()
        finite = np.isfinite(slope) & (np.abs(slope) < 1e12)
        slack = 1e-9 * (1 + np.abs(slope[finite]))
        grad = dual.grad[axis]
        assert np.all(slope[finite] >= grad.lo[0] - slack) and np.all(slope[finite] <= grad.hi[0] + slack), (
            f"d/d{'xy'[axis]} {expr}: slopes {slope[finite].min()}..{slope[finite].max()} outside "
            f"[{grad.lo[0]}, {grad.hi[0]}]")


def test_nonzero_keeps_values_off_zero_and_its_interval_holds_them():
    # scale's factor over time (sdflang.expr.nonzero): below 1e-12 in magnitude it reads as 1e-12.
    x = Coord(0)
    kept = apply("nonzero", x)
    samples = np.concatenate([np.linspace(-1e-11, 1e-11, 2001), [0.0, -0.0, 1e-13, -1e-13, 0.5, -0.5]])
    values = np.array([evaluate(kept, 0.0, np.array([[v]])) for v in samples]).ravel()
    assert np.all(np.abs(values) >= 1e-12)
    far = np.abs(samples) >= 1e-12
    assert np.array_equal(values[far], samples[far])
    for lo, hi in [(-1e-11, 1e-11), (-1.0, -0.5), (0.0, 0.0), (-1e-13, 0.0), (2e-12, 3.0)]:
        enclosure = iv.evaluate(kept, [iv.Interval(lo, hi)])
        inside = np.linspace(lo, hi, 101)
        got = np.array([evaluate(kept, 0.0, np.array([[v]])) for v in inside]).ravel()
        assert np.all(got >= enclosure.lo) and np.all(got <= enclosure.hi), (lo, hi, enclosure)
    # It jumps (from 1e-12 to just below it, and from -1e-12 up to 1e-12): no derivative bound there.
    jump = iv.evaluate_with_gradient(kept, [iv.Interval.of(np.array([-1.0]), np.array([1.0]))])
    assert jump.grad[0].lo[0] == -math.inf and jump.grad[0].hi[0] == math.inf
    away = iv.evaluate_with_gradient(kept, [iv.Interval.of(np.array([0.5]), np.array([1.0]))])
    assert away.grad[0].lo[0] == 1.0 and away.grad[0].hi[0] == 1.0


def test_sin_and_cos_ranges_are_exact_and_time_is_all_values():
    x = iv.Interval.of(np.array([0.0, 1.0, -10.0]), np.array([math.pi / 2, 2.0, 10.0]))
    s = iv._sin(x)
    assert np.allclose(s.lo, [0.0, math.sin(1.0), -1.0], atol=1e-12)
    assert np.allclose(s.hi, [1.0, 1.0, 1.0], atol=1e-12)
    over_time = iv.evaluate(apply("+", Const(5.0), apply("*", Const(5.0), apply("sin", Time()))))
    assert abs(over_time.lo) < 1e-12 and abs(over_time.hi - 10.0) < 1e-12
    unbounded = iv.evaluate(apply("*", Const(2.0), Time()))
    assert unbounded.lo == -math.inf and unbounded.hi == math.inf


def test_spectral_bound_of_an_interval_matrix():
    # the shear [[1, 0], [s, 1]] with s in [0, 3]: largest singular value (3 + sqrt(13)) / 2 at s = 3
    one = iv.Interval.of(np.array([1.0]))
    zero = iv.Interval.of(np.array([0.0]))
    shear = iv.Interval.of(np.array([0.0]), np.array([3.0]))
    bound = iv.spectral_bound([[one, zero], [shear, one]])[0]
    assert (3 + math.sqrt(13)) / 2 <= bound <= (3 + math.sqrt(13)) / 2 * (1 + 1e-8)


@settings(max_examples=200, deadline=None)
@given(expr=expressions(), box=boxes)
def test_float_intervals_give_the_same_ends_as_arrays(expr, box):
    # One interval of floats takes a path of its own (no numpy per scalar); it must round
    # exactly as the array path, whose enclosures the tests above check against samples.
    x0, wx, y0, wy = box
    scalar = iv.evaluate(expr, [iv.Interval.of(x0, x0 + wx), iv.Interval.of(y0, y0 + wy)])
    array = iv.evaluate(expr, _coords(box))
    assert type(scalar.lo) is float and type(scalar.hi) is float
    assert (scalar.lo, scalar.hi) == (float(array.lo[0]), float(array.hi[0])), expr
    for name in ("square", "reciprocal"):
        s, v = getattr(scalar, name)(), getattr(array, name)()
        assert (s.lo, s.hi) == (float(v.lo[0]), float(v.hi[0])), (name, expr)


def test_a_square_past_float64s_range_is_inf_without_a_warning():
    # Squares past 1.8e308 are inf on the float path (1e200 * 1e200) and must be on the array
    # path too, without numpy's overflow RuntimeWarning (it was raised by the lower end).
    for lo, hi in ((1e200, 2e200), (-3e200, -1e200), (-1e200, 1e200)):
        scalar = iv.Interval.of(lo, hi).square()
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            array = iv.Interval.of(np.array([lo]), np.array([hi])).square()
        assert (scalar.lo, scalar.hi) == (float(array.lo[0]), float(array.hi[0]))
        assert scalar.hi == math.inf
