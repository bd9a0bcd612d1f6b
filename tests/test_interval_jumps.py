"""Every function of the expression language: its derivative bound holds as a Lipschitz bound.

The deform analysis reads the derivative intervals of sdflang.interval as Lipschitz
constants: over a box, |f(p) - f(q)| <= sup|df/dx| |p - q| along each axis. That fails
where a function jumps (floor, fract, atan2 across its branch cut, pow at base 0), so
there the derivative must be unbounded. Each case puts a jump (or a pole, a clamp, a kink)
inside the box; a fine grid whose lines cross it gives secant slopes of the float64
semantics (sdflang.expr.evaluate, the independent truth), and no slope may exceed the
bound. The table must name every function and operator, so a new one needs a case.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sdflang import interval as iv
from sdflang.expr import FUNCTIONS, OPERATORS, Const, Coord, Time, apply, evaluate

X, Y = Coord(0), Coord(1)


def _op(name, *args):
    return apply(name, *args)


# name -> [(expression in x and y, box (x0, x1, y0, y1))]; boxes straddle the interesting points.
CASES = {
    "+": [(_op("+", X, Y), (-1, 1, -1, 1))],
    "-": [(_op("-", X, _op("*", Const(3.0), Y)), (-1, 1, -1, 1))],
    "*": [(_op("*", X, Y), (-1, 2, -1, 1))],
    "/": [(_op("/", X, Y), (-1, 1, -1, 1)), (_op("/", Const(1.0), _op("+", X, Const(2.0))), (-1, 1, -1, 1))],
    "neg": [(_op("neg", X), (-1, 1, -1, 1))],
    "sin": [(_op("sin", _op("*", Const(3.0), X)), (-2, 2, -1, 1))],
    "cos": [(_op("cos", _op("*", X, Y)), (-2, 2, -2, 2))],
    "tan": [(_op("tan", X), (1, 2, -1, 1)), (_op("tan", X), (-1, 1, -1, 1))],
    "asin": [(_op("asin", X), (-1.5, 1.5, -1, 1)), (_op("asin", _op("*", Const(0.5), X)), (-1, 1, -1, 1))],
    "acos": [(_op("acos", X), (-1.5, 1.5, -1, 1)), (_op("acos", _op("*", Const(0.5), X)), (-1, 1, -1, 1))],
    "atan": [
        (_op("atan", X), (-3, 3, -1, 1)),
        (_op("atan", Y, X), (-2, -0.5, -0.5, 0.5)),  # across the branch cut
        (_op("atan", Y, X), (-1, 1, -1, 1)),  # around the origin
        (_op("atan", Y, X), (0.5, 2, -1, 1)),  # off the cut: a finite bound that holds
        (_op("atan", Y, _op("+", X, Const(1.0))), (-2.6, -1.2, -0.5, 0.5)),  # issue 19's map: the cut at x < -1
    ],
    "sqrt": [(_op("sqrt", X), (-1, 1, -1, 1)), (_op("sqrt", _op("+", X, Const(2.0))), (-1, 1, -1, 1))],
    "abs": [(_op("abs", X), (-1, 1, -1, 1))],
    "min": [(_op("min", X, Y), (-1, 1, -1, 1))],
    "max": [(_op("max", X, _op("*", Const(2.0), Y)), (-1, 1, -1, 1))],
    "pow": [
        (_op("pow", _op("abs", X), Y), (-0.5, 0.5, -0.5, 0.5)),  # base 0, exponent across 0
        (_op("pow", Const(0.0), Y), (-1, 1, -0.5, 0.5)),  # 0, 1 or infinite as y crosses 0
        (_op("pow", X, Const(2.0)), (-1, 1, -1, 1)),
        (_op("pow", X, Const(0.5)), (-1, 1, -1, 1)),
        (_op("pow", _op("+", X, Const(2.0)), Y), (-1, 1, -1, 1)),
    ],
    "exp": [(_op("exp", X), (-2, 2, -1, 1))],
    "log": [(_op("log", X), (-1, 1, -1, 1)), (_op("log", _op("+", X, Const(2.0))), (-1, 1, -1, 1))],
    "floor": [(_op("floor", _op("*", Const(3.0), X)), (-1, 1, -1, 1)), (_op("floor", X), (0.1, 0.9, -1, 1))],
    "fract": [(_op("fract", _op("*", Const(3.0), X)), (-1, 1, -1, 1)), (_op("fract", X), (0.1, 0.9, -1, 1))],
    "clamp": [(_op("clamp", X, Y, Const(0.5)), (-1, 1, -1, 1))],
    "mix": [(_op("mix", X, Y, _op("*", X, Y)), (-1, 1, -1, 1))],
    "smoothstep": [
        (_op("smoothstep", Const(-0.5), Const(0.5), X), (-1, 1, -1, 1)),
        (_op("smoothstep", Const(0.5), Const(-0.5), _op("*", X, Y)), (-1, 1, -1, 1)),  # reversed edges
        (_op("smoothstep", Const(0.2), Const(0.2), X), (-1, 1, -1, 1)),  # equal edges: a step at 0.2
        (_op("smoothstep", Y, Const(0.3), X), (-1, 1, -1, 1)),  # edges that meet inside the box
    ],
}


def test_every_function_and_operator_has_a_case():
    assert set(CASES) == set(FUNCTIONS) | set(OPERATORS)


def _grid(lo: float, hi: float, count: int = 1601) -> np.ndarray:
    # Symmetric about 0 where the box holds it, so that 0 (the jumps of atan2, pow) is a grid point.
    return np.linspace(lo, hi, count)


@pytest.mark.parametrize("name, index", [(name, i) for name, cases in CASES.items() for i in range(len(cases))])
def test_secant_slopes_stay_within_the_derivative_bound(name, index):
    expr, (x0, x1, y0, y1) = CASES[name][index]
    dual = iv.evaluate_with_gradient(expr, [iv.Interval.of(np.array([x0]), np.array([x1])),
                                            iv.Interval.of(np.array([y0]), np.array([y1]))])
    xs, ys = _grid(x0, x1), _grid(y0, y1, 41)
    for axis, (along, across) in enumerate(((xs, ys), (_grid(y0, y1), _grid(x0, x1, 41)))):
        bound = float(dual.grad[axis].magnitude[0])
        if math.isinf(bound):
            continue
        a, b = np.meshgrid(along, across, indexing="ij")
        points = np.stack([a, b] if axis == 0 else [b, a], axis=-1)
        with np.errstate(all="ignore"):
            values = np.broadcast_to(evaluate(expr, 0.0, points), a.shape)
            slopes = np.abs(np.diff(values, axis=0)) / np.diff(along)[:, None]
        slopes = np.where(np.isnan(slopes), np.inf, slopes)
        worst = float(slopes.max())
        assert worst <= bound * (1 + 1e-6) + 1e-9, (
            f"{name} case {index}, d/d{'xy'[axis]}: secant slope {worst:.4g} above the bound {bound:.4g}")


def test_a_jump_in_time_alone_keeps_the_bound_in_space():
    # floor(time), fract(time) and atan2(time, -1) (across its cut at time 0) jump in time,
    # not along x: the x derivative stays 1.
    jumps_in_time = [_op("floor", Time()), _op("fract", Time()), _op("atan", Time(), Const(-1.0))]
    for jumpy in jumps_in_time:
        dual = iv.evaluate_with_gradient(_op("+", X, jumpy), [iv.Interval.of(np.array([-1.0]), np.array([1.0]))])
        assert float(dual.grad[0].magnitude[0]) == pytest.approx(1.0, rel=1e-9)


def test_issue_19_deform_across_the_atan2_cut_claims_no_bound():
    # The field jumps from -0.186 to +0.414 across y = 0 at (-1.6, 0, -0.3): L = 3.35 was claimed.
    import sdflang

    result = sdflang.compile("deform(translate(box(0.2), (-1.6, 0, 0)), (x, y, z + 0.1 * atan(y, x + 1)))",
                             target="sdf")
    assert any(d.severity == "warning" and "no Lipschitz bound" in d.message for d in result.diagnostics), (
        [d.message for d in result.diagnostics])
