"""Interval arithmetic over :mod:`sdflang.expr` expressions, with derivatives, vectorized.

The analysis (:mod:`sdflang.analysis`) needs sound enclosures: every value an
expression takes over a box of points (and over all of ``time``) lies inside the
interval this module computes, and so does every partial derivative. Arrays of
intervals are evaluated at once (numpy), so a region can be cut into thousands of
cells and bounded cell by cell.

* :class:`Interval` holds arrays ``lo`` and ``hi`` (infinite ends allowed; an empty
  interval never arises from the operations here). Every operation rounds outwards
  by a few units in the last place, so float64 rounding never makes a bound unsound.
  A single interval may hold plain Python floats instead (:func:`point`,
  :meth:`Interval.of` of numbers, :func:`evaluate` without coordinates): the analysis
  bounds each node's parameters one by one, and a numpy call per scalar cost more than
  the arithmetic (a 10,000-node scene spent seconds here). The float path does the
  same IEEE operations in the same order as the array path, so both give bit-identical
  ends; mixing a float interval with an array one takes the array path.
* :func:`evaluate` bounds an expression's value over boxes of coordinates and an
  interval of time (by default all of time: ``(-inf, inf)``).
* :func:`evaluate_with_gradient` is forward-mode differentiation in interval
  arithmetic: each node carries its value's interval and its partial derivatives'
  intervals with respect to the point's coordinates. It is the chain rule applied
  symbolically, node by node, and evaluated over the boxes; on a box where a function
  may jump (``floor`` and ``fract`` at integers, ``atan(y, x)`` across its branch cut and
  at the origin, ``pow`` at a base of 0 as the exponent crosses 0) the derivative is
  unbounded, unless the argument does not change with the point.
* :func:`spectral_bound` bounds the largest singular value of every matrix inside
  an interval matrix (the Jacobian of a map over a cell).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .expr import FLOAT32_TINY, NONZERO_TINY, Const, Coord, Expr, RangeParam, Time
from .fast_init import fast_frozen_init

INF = math.inf
_ULP = 4.0 * np.finfo(np.float64).eps
_ULP_FLOAT = float(_ULP)
ULP_FLOAT = _ULP_FLOAT  # for the modules that round outwards on plain floats themselves (sdflang.boxes)


def _down(x: np.ndarray) -> np.ndarray:
    with np.errstate(all="ignore"):
        return np.where(np.isfinite(x), x - np.abs(x) * _ULP - 1e-300, x)


def _up(x: np.ndarray) -> np.ndarray:
    with np.errstate(all="ignore"):
        return np.where(np.isfinite(x), x + np.abs(x) * _ULP + 1e-300, x)


def outward(lo: float, hi: float) -> tuple[float, float]:
    """The ends of the float interval [lo, hi] rounded outwards, as every operation here rounds
    them (NaN ends, from inf - inf or 0 * inf, mean "anything"). Callers that do interval
    arithmetic on plain floats (``sdflang.boxes``) round with it to get the same ends."""
    return (-INF if lo != lo else (lo - abs(lo) * _ULP_FLOAT - 1e-300 if -INF < lo < INF else lo),
            INF if hi != hi else (hi + abs(hi) * _ULP_FLOAT + 1e-300 if -INF < hi < INF else hi))


def _outward(lo: float, hi: float) -> "Interval":
    """:func:`outward` as an interval: what :meth:`Interval._new` does for floats."""
    return Interval(-INF if lo != lo else (lo - abs(lo) * _ULP_FLOAT - 1e-300 if -INF < lo < INF else lo),
                    INF if hi != hi else (hi + abs(hi) * _ULP_FLOAT + 1e-300 if -INF < hi < INF else hi))


def _arr(x) -> np.ndarray:
    return np.asarray(x, dtype=np.float64)


def _number(x) -> bool:
    """Whether ``x`` is a plain number (not an array, not a numpy 0-d array)."""
    return isinstance(x, (float, int)) and not isinstance(x, bool)


@fast_frozen_init
@dataclass(frozen=True)
class Interval:
    """Arrays of closed intervals [lo, hi] (same shape), ends possibly infinite."""

    lo: np.ndarray
    hi: np.ndarray

    @staticmethod
    def of(lo, hi=None) -> "Interval":
        if type(lo) is float and type(hi) is float:
            return Interval(lo, hi)
        if _number(lo) and (hi is None or _number(hi)):
            lo = float(lo)
            return Interval(lo, lo if hi is None else float(hi))
        lo = _arr(lo)
        hi = lo if hi is None else _arr(hi)
        lo, hi = np.broadcast_arrays(lo, hi)
        return Interval(lo.copy(), hi.copy())

    @staticmethod
    def everything(shape=()) -> "Interval":
        return Interval(np.full(shape, -INF), np.full(shape, INF))

    @property
    def is_scalar(self) -> bool:
        """Whether the ends are plain floats (one interval) rather than arrays."""
        return type(self.lo) is float

    def _new(self, lo, hi) -> "Interval":
        if type(lo) is float and type(hi) is float:
            return _outward(lo, hi)
        lo, hi = _arr(lo), _arr(hi)
        # NaN ends (inf - inf, 0 * inf) mean "anything".
        lo = np.where(np.isnan(lo), -INF, lo)
        hi = np.where(np.isnan(hi), INF, hi)
        return Interval(_down(lo), _up(hi))

    @property
    def magnitude(self) -> np.ndarray:
        """The largest |value| in each interval."""
        if type(self.lo) is float:
            return max(abs(self.lo), abs(self.hi))
        return np.maximum(np.abs(self.lo), np.abs(self.hi))

    def contains_zero(self) -> np.ndarray:
        return (self.lo <= 0.0) & (self.hi >= 0.0)

    def __add__(self, other: "Interval") -> "Interval":
        if type(self.lo) is float and type(other.lo) is float:
            return _outward(self.lo + other.lo, self.hi + other.hi)
        with np.errstate(all="ignore"):
            return self._new(self.lo + other.lo, self.hi + other.hi)

    def __sub__(self, other: "Interval") -> "Interval":
        if type(self.lo) is float and type(other.lo) is float:
            return _outward(self.lo - other.hi, self.hi - other.lo)
        with np.errstate(all="ignore"):
            return self._new(self.lo - other.hi, self.hi - other.lo)

    def __neg__(self) -> "Interval":
        return Interval(-self.hi, -self.lo)

    def __mul__(self, other: "Interval") -> "Interval":
        if type(self.lo) is float and type(other.lo) is float:
            products = [self.lo * other.lo, self.lo * other.hi, self.hi * other.lo, self.hi * other.hi]
            products = [0.0 if p != p else p for p in products]
            return _outward(min(products), max(products))
        with np.errstate(all="ignore"):
            products = [self.lo * other.lo, self.lo * other.hi, self.hi * other.lo, self.hi * other.hi]
            # 0 * inf is 0 here: an interval end of 0 times anything finite-or-not stays 0.
            products = [np.where(np.isnan(p), 0.0, p) for p in products]
            stacked = np.stack(products)
            return self._new(stacked.min(axis=0), stacked.max(axis=0))

    def reciprocal(self) -> "Interval":
        if type(self.lo) is float:
            if self.lo <= 0.0 <= self.hi:
                return self._new(-INF, INF)
            return self._new(1.0 / self.hi, 1.0 / self.lo)
        with np.errstate(all="ignore"):
            zero = self.contains_zero()
            lo = np.where(zero, -INF, 1.0 / self.hi)
            hi = np.where(zero, INF, 1.0 / self.lo)
            return self._new(lo, hi)

    def __truediv__(self, other: "Interval") -> "Interval":
        return self * other.reciprocal()

    def hull(self, other: "Interval") -> "Interval":
        if type(self.lo) is float and type(other.lo) is float:
            return Interval(min(self.lo, other.lo), max(self.hi, other.hi))
        return Interval(np.minimum(self.lo, other.lo), np.maximum(self.hi, other.hi))

    def square(self) -> "Interval":
        if type(self.lo) is float:
            lo2, hi2 = self.lo * self.lo, self.hi * self.hi
            return self._new(0.0 if self.lo <= 0.0 <= self.hi else min(lo2, hi2), max(lo2, hi2))
        with np.errstate(all="ignore"):  # a square past float64's range is inf, as 1e200 * 1e200 is
            low = np.where(self.contains_zero(), 0.0, np.minimum(self.lo ** 2, self.hi ** 2))
            return self._new(low, np.maximum(self.lo ** 2, self.hi ** 2))


def point(value, shape=()) -> Interval:
    if shape == () and _number(value):
        value = float(value)
        return Interval(value, value)
    return Interval.of(np.broadcast_to(_arr(value), shape))


def _scalar_ends(result: Interval) -> Interval:
    """A one-element result of the array path as a float interval."""
    return Interval(float(result.lo), float(result.hi))


# --- elementary functions ---------------------------------------------------------------


def _monotone(x: Interval, function, increasing: bool = True) -> Interval:
    with np.errstate(all="ignore"):
        a, b = function(x.lo), function(x.hi)
    return x._new(a, b) if increasing else x._new(b, a)


def _sin(x: Interval) -> Interval:
    """The exact range of sin over each interval (rounded outwards)."""
    return _cos(x - point(math.pi / 2, np.shape(x.lo)))


def _cos(x: Interval) -> Interval:
    lo, hi = x.lo, x.hi
    with np.errstate(all="ignore"):
        wide = ~np.isfinite(lo) | ~np.isfinite(hi) | (hi - lo >= 2 * math.pi)
        safe_lo = np.where(wide, 0.0, lo)
        safe_hi = np.where(wide, 0.0, hi)
        # cos has maxima at 2k*pi and minima at (2k+1)*pi.
        has_max = np.floor(safe_hi / (2 * math.pi)) * 2 * math.pi >= safe_lo
        has_min = np.floor((safe_hi - math.pi) / (2 * math.pi)) * 2 * math.pi + math.pi >= safe_lo
        a, b = np.cos(safe_lo), np.cos(safe_hi)
        out_lo = np.where(has_min, -1.0, np.minimum(a, b))
        out_hi = np.where(has_max, 1.0, np.maximum(a, b))
    out_lo = np.where(wide, -1.0, out_lo)
    out_hi = np.where(wide, 1.0, out_hi)
    return Interval(np.maximum(_down(out_lo), -1.0), np.minimum(_up(out_hi), 1.0))


def _tan(x: Interval) -> Interval:
    lo, hi = x.lo, x.hi
    with np.errstate(all="ignore"):
        finite = np.isfinite(lo) & np.isfinite(hi)
        # A pole (k + 1/2) * pi inside the interval makes tan unbounded.
        k = np.ceil(np.where(finite, lo, 0.0) / math.pi - 0.5)
        pole = (k + 0.5) * math.pi
        no_pole = finite & (pole > hi)
        result = x._new(np.where(no_pole, np.tan(lo), -INF), np.where(no_pole, np.tan(hi), INF))
    return result


def _sqrt(x: Interval) -> Interval:
    # sqrt of a negative number has no value (GLSL: undefined); the values it has lie here.
    return _monotone(Interval(np.maximum(x.lo, 0.0), np.maximum(x.hi, 0.0)), np.sqrt)


def _log(x: Interval) -> Interval:
    # The language's log clamps its argument to the smallest normal float32 (sdflang.expr).
    with np.errstate(all="ignore"):
        return _monotone(Interval(np.maximum(x.lo, FLOAT32_TINY), np.maximum(x.hi, FLOAT32_TINY)), np.log)


def _abs(x: Interval) -> Interval:
    low = np.where(x.contains_zero(), 0.0, np.minimum(np.abs(x.lo), np.abs(x.hi)))
    return Interval(low, x.magnitude)


def _clip_unit(x: Interval) -> Interval:
    return Interval(np.clip(x.lo, -1.0, 1.0), np.clip(x.hi, -1.0, 1.0))


def _pow(x: Interval, y: Interval) -> Interval:
    # The language's pow clamps the base to >= 0 (sdflang.expr): pow(0, y) is 0 for y > 0,
    # 1 for y = 0 and infinite for y < 0; for a positive base, exp(y log x).
    result = _exp(y * _log(x))
    zero = x.lo <= FLOAT32_TINY
    lo = np.where(zero, np.minimum(result.lo, 0.0), result.lo)
    hi = np.where(zero & (y.lo < 0.0), INF, result.hi)
    return Interval(lo, hi)


def _exp(x: Interval) -> Interval:
    return _monotone(x, np.exp)


def _atan2(y: Interval, x: Interval) -> Interval:
    # Exact where the box stays off the negative x axis (the branch cut); else [-pi, pi].
    with np.errstate(all="ignore"):
        corners = np.stack([np.arctan2(a, b) for a in (y.lo, y.hi) for b in (x.lo, x.hi)])
        cut = (x.lo < 0.0) & (y.lo <= 0.0) & (y.hi >= 0.0)
        origin = x.contains_zero() & y.contains_zero()
        # Over a box the angle is extreme at corners, except across the cut or around 0.
        lo = np.where(cut | origin, -math.pi, corners.min(axis=0))
        hi = np.where(cut | origin, math.pi, corners.max(axis=0))
    return Interval(np.maximum(_down(lo), -math.pi), np.minimum(_up(hi), math.pi))


def _floor(x: Interval) -> Interval:
    return Interval(np.floor(x.lo), np.floor(x.hi))


def _fract(x: Interval) -> Interval:
    same_cell = np.floor(x.lo) == np.floor(x.hi)
    with np.errstate(all="ignore"):
        lo = np.where(same_cell, x.lo - np.floor(x.lo), 0.0)
        hi = np.where(same_cell, x.hi - np.floor(x.hi), 1.0)
    return x._new(lo, hi)


def _min(a: Interval, b: Interval) -> Interval:
    return Interval(np.minimum(a.lo, b.lo), np.minimum(a.hi, b.hi))


def _max(a: Interval, b: Interval) -> Interval:
    return Interval(np.maximum(a.lo, b.lo), np.maximum(a.hi, b.hi))


def _mix(a: Interval, b: Interval, t: Interval) -> Interval:
    return a * (point(1.0, np.shape(t.lo)) - t) + b * t


def _clamp(x: Interval, lo: Interval, hi: Interval) -> Interval:
    return _min(_max(x, lo), hi)


def _smoothstep_curve(t):
    return t * t * (3.0 - 2.0 * t)


def _smoothstep_parameter(e0: Interval, e1: Interval, x: Interval) -> Interval:
    """t = clamp((x - e0) / (e1 - e0), 0, 1): [0, 1] wherever e1 - e0 may be 0 (equal edges
    give the step, 0 or 1), else the quotient clamped."""
    width = e1 - e0
    shape = np.shape(width.lo)
    zero, one = point(0.0, shape), point(1.0, shape)
    quotient = _clamp((x - e0) / width, zero, one)
    may_vanish = width.contains_zero()
    return Interval(np.where(may_vanish, 0.0, quotient.lo), np.where(may_vanish, 1.0, quotient.hi))


def _smoothstep(e0: Interval, e1: Interval, x: Interval) -> Interval:
    # t^2 (3 - 2t) increases on [0, 1], where t lies.
    return _monotone(_smoothstep_parameter(e0, e1, x), _smoothstep_curve)


def _atan(y: Interval, x: Interval | None = None) -> Interval:
    if x is None:
        return _monotone(y, np.arctan)
    return _atan2(y, x)


def _may_be_kept_off_zero(x: Interval):
    return (x.lo < NONZERO_TINY) & (x.hi > -NONZERO_TINY)


def _nonzero(x: Interval) -> Interval:
    """The internal ``nonzero``: values of magnitude below NONZERO_TINY read as NONZERO_TINY."""
    kept = _may_be_kept_off_zero(x)
    return Interval(np.where(kept, np.minimum(x.lo, NONZERO_TINY), x.lo), np.where(kept, np.maximum(x.hi, NONZERO_TINY), x.hi))


_FUNCTIONS = {
    "nonzero": _nonzero,
    "+": lambda a, b: a + b,
    "-": lambda a, b: a - b,
    "*": lambda a, b: a * b,
    "/": lambda a, b: a / b,
    "neg": lambda a: -a,
    "sin": _sin,
    "cos": _cos,
    "tan": _tan,
    "asin": lambda x: _monotone(_clip_unit(x), np.arcsin),
    "acos": lambda x: _monotone(_clip_unit(x), np.arccos, increasing=False),
    "atan": _atan,
    "sqrt": _sqrt,
    "abs": _abs,
    "min": _min,
    "max": _max,
    "pow": _pow,
    "exp": _exp,
    "log": _log,
    "floor": _floor,
    "fract": _fract,
    "clamp": _clamp,
    "mix": _mix,
    "smoothstep": _smoothstep,
}

ALL_TIME = (-INF, INF)


def evaluate(expr: Expr, coords: Sequence[Interval] = (), time: tuple[float, float] = ALL_TIME) -> Interval:
    """An interval enclosing the expression's values over the boxes ``coords`` and ``time``.

    Without coordinates (or with float intervals as coordinates) the result is a float
    interval; with arrays of boxes, arrays of the same shape.
    """
    if isinstance(expr, Const) and (not coords or coords[0].is_scalar):
        value = expr.value
        return Interval(value, value)
    scalar = not coords or all(c.is_scalar for c in coords)
    if scalar:
        return _evaluate(expr, tuple(coords), Interval(float(time[0]), float(time[1])), (), True)
    shape = np.shape(coords[0].lo)
    return _evaluate(expr, tuple(coords), Interval.of(np.full(shape, time[0]), np.full(shape, time[1])), shape, False)


def _evaluate(expr: Expr, coords, time: Interval, shape, scalar: bool) -> Interval:
    if isinstance(expr, Const):
        return point(expr.value, shape)
    if isinstance(expr, Time):
        return time
    if isinstance(expr, RangeParam):
        return Interval(expr.low, expr.high) if scalar else Interval.of(np.full(shape, expr.low), np.full(shape, expr.high))
    if isinstance(expr, Coord):
        return coords[expr.axis]
    args = [_evaluate(a, coords, time, shape, scalar) for a in expr.args]
    result = _FUNCTIONS[expr.name](*args)
    return _scalar_ends(result) if scalar and type(result.lo) is not float else result


# --- derivatives --------------------------------------------------------------------------


@dataclass(frozen=True)
class Dual:
    """An interval value and the intervals of its partial derivatives (one per coordinate)."""

    value: Interval
    grad: tuple[Interval, ...]
    # Whether the expression may change with the point (it reads a coordinate): a function
    # that jumps only as time goes on has no jump in space.
    varies: bool = True


def _scale_grad(grad, factor: Interval):
    return tuple(g * factor for g in grad)


def _unbounded_grad(grad, shape):
    return tuple(Interval.everything(shape) for _ in grad)


def _d_unary(name: str, x: Dual, shape) -> Dual:
    v = x.value
    one = point(1.0, shape)
    if name == "neg":
        return Dual(-v, tuple(-g for g in x.grad))
    if name == "sin":
        return Dual(_sin(v), _scale_grad(x.grad, _cos(v)))
    if name == "cos":
        return Dual(_cos(v), _scale_grad(x.grad, -_sin(v)))
    if name == "tan":
        t = _tan(v)
        return Dual(t, _scale_grad(x.grad, one + t.square()))
    if name in ("asin", "acos"):
        inner = _sqrt(one - _clip_unit(v).square()).reciprocal()
        factor = inner if name == "asin" else -inner
        return Dual(_FUNCTIONS[name](v), _scale_grad(x.grad, factor))
    if name == "atan":
        return Dual(_atan(v), _scale_grad(x.grad, (one + v.square()).reciprocal()))
    if name == "sqrt":
        root = _sqrt(v)
        return Dual(root, _scale_grad(x.grad, (root * point(2.0, shape)).reciprocal()))
    if name == "abs":
        sign = Interval(np.where(v.lo >= 0.0, 1.0, -1.0), np.where(v.hi <= 0.0, -1.0, 1.0))
        return Dual(_abs(v), _scale_grad(x.grad, sign))
    if name == "exp":
        e = _exp(v)
        return Dual(e, _scale_grad(x.grad, e))
    if name == "log":
        return Dual(_log(v), _scale_grad(x.grad, Interval(np.maximum(v.lo, 0.0), np.maximum(v.hi, 0.0)).reciprocal()))
    if name == "nonzero":
        # The value itself, or the constant NONZERO_TINY: its derivative's or 0, and a jump
        # between them where it may be kept off 0 and changes with the point.
        kept = _may_be_kept_off_zero(v)
        grad = tuple(Interval(np.where(kept, np.minimum(g.lo, 0.0), g.lo), np.where(kept, np.maximum(g.hi, 0.0), g.hi)) for g in x.grad)
        return Dual(_nonzero(v), _unbounded_where(grad, kept & _varies([x], shape)), x.varies)
    if name in ("floor", "fract"):
        # Piecewise constant/linear with jumps: no derivative bound across a jump.
        jumps = (np.floor(v.lo) != np.floor(v.hi)) & _varies([x], shape)
        value = _FUNCTIONS[name](v)
        zero = point(0.0, shape)
        return Dual(value, _unbounded_where(tuple(zero for _ in x.grad) if name == "floor" else x.grad, jumps))
    raise AssertionError(name)


def _select(a: Dual, b: Dual, a_only: np.ndarray, b_only: np.ndarray, value: Interval) -> Dual:
    """Derivative of a function equal to a where ``a_only``, b where ``b_only``, else either."""
    grad = []
    for ga, gb in zip(a.grad, b.grad):
        both = ga.hull(gb)
        lo = np.where(a_only, ga.lo, np.where(b_only, gb.lo, both.lo))
        hi = np.where(a_only, ga.hi, np.where(b_only, gb.hi, both.hi))
        grad.append(Interval(lo, hi))
    return Dual(value, tuple(grad))


def _d_call(name: str, args: list[Dual], shape) -> Dual:
    if len(args) == 1:
        return _d_unary(name, args[0], shape)
    if name == "+":
        a, b = args
        return Dual(a.value + b.value, tuple(x + y for x, y in zip(a.grad, b.grad)))
    if name == "-":
        a, b = args
        return Dual(a.value - b.value, tuple(x - y for x, y in zip(a.grad, b.grad)))
    if name == "*":
        a, b = args
        return Dual(a.value * b.value, tuple(x * b.value + a.value * y for x, y in zip(a.grad, b.grad)))
    if name == "/":
        a, b = args
        inverse = b.value.reciprocal()
        quotient = a.value * inverse
        return Dual(quotient, tuple((x - quotient * y) * inverse for x, y in zip(a.grad, b.grad)))
    if name == "min":
        a, b = args
        return _select(a, b, a.value.hi < b.value.lo, b.value.hi < a.value.lo, _min(a.value, b.value))
    if name == "max":
        a, b = args
        return _select(a, b, a.value.lo > b.value.hi, b.value.lo > a.value.hi, _max(a.value, b.value))
    if name == "clamp":
        x, lo, hi = args
        return _d_call("min", [_d_call("max", [x, lo], shape), hi], shape)
    if name == "mix":
        a, b, t = args
        one = Dual(point(1.0, shape), tuple(point(0.0, shape) for _ in a.grad))
        return _d_call("+", [_d_call("*", [a, _d_call("-", [one, t], shape)], shape), _d_call("*", [b, t], shape)], shape)
    if name == "smoothstep":
        e0, e1, x = args
        # d/dp h(t) = h'(t) dt/dp, h'(t) = 6 t (1 - t) over t in [0, 1], dt/dp from the clamped
        # quotient. Where the edges may be equal the function is a step: no bound there.
        one = Dual(point(1.0, shape), tuple(point(0.0, shape) for _ in x.grad), False)
        zero = Dual(point(0.0, shape), tuple(point(0.0, shape) for _ in x.grad), False)
        width = _d_call("-", [e1, e0], shape)
        t = _d_call("clamp", [_d_call("/", [_d_call("-", [x, e0], shape), width], shape), zero, one], shape)
        t_value = _smoothstep_parameter(e0.value, e1.value, x.value)
        slope = _smoothstep_slope(t_value)
        grad = tuple(g * slope for g in t.grad)
        jumps = width.value.contains_zero() & _varies(args, shape)
        return Dual(_smoothstep(e0.value, e1.value, x.value), _unbounded_where(grad, jumps))
    if name == "pow":
        x, y = args
        # pow(x, y) = exp(y * log(x)) for x > 0, the only place GLSL defines it.
        result = _d_call("exp", [_d_call("*", [y, _d_call("log", [x], shape)], shape)], shape)
        # At a base of 0 (the language clamps the base to >= 0) pow jumps as the exponent
        # crosses 0: 0 for y > 0, 1 at y = 0, infinite below. Where the base may be 0 and the
        # exponent varies with the point, no derivative bound holds.
        jumps = (x.value.lo <= FLOAT32_TINY) & _varies([y], shape)
        return Dual(_pow(x.value, y.value), _unbounded_where(result.grad, jumps))
    if name == "atan":
        y, x = args
        # d atan2(y, x) = (x dy - y dx) / (x^2 + y^2) off the branch cut; atan2 jumps by 2 pi
        # across the cut (x < 0, y = 0) and has no limit at the origin: no bound there.
        denominator = (x.value.square() + y.value.square()).reciprocal()
        grad = tuple((x.value * gy - y.value * gx) * denominator for gx, gy in zip(x.grad, y.grad))
        jumps = (x.value.lo <= 0.0) & y.value.contains_zero() & _varies([x, y], shape)
        return Dual(_atan2(y.value, x.value), _unbounded_where(grad, jumps))
    raise AssertionError(name)


def _smoothstep_slope(t: Interval) -> Interval:
    """6 t (1 - t) over t in [lo, hi] within [0, 1]: a parabola with its top, 1.5, at t = 1/2."""
    def h(v):
        return 6.0 * v * (1.0 - v)

    lo = np.minimum(h(t.lo), h(t.hi))
    hi = np.where((t.lo <= 0.5) & (t.hi >= 0.5), 1.5, np.maximum(h(t.lo), h(t.hi)))
    return Interval(_down(lo), _up(hi))


def _varies(args: list[Dual], shape) -> bool:
    """Whether some argument may change with the point (a jump in time alone is no jump in
    space: the Lipschitz bound is over points, at each time)."""
    return any(arg.varies for arg in args)


def _unbounded_where(grad, jumps: np.ndarray) -> tuple[Interval, ...]:
    """The derivative intervals, made (-inf, inf) in the cells where the function jumps."""
    return tuple(Interval(np.where(jumps, -INF, g.lo), np.where(jumps, INF, g.hi)) for g in grad)


def evaluate_with_gradient(expr: Expr, coords: Sequence[Interval], time: tuple[float, float] = ALL_TIME) -> Dual:
    """Value and partial derivatives (w.r.t. the coordinates) of ``expr`` over the boxes."""
    shape = np.shape(coords[0].lo)
    dim = len(coords)
    zero = point(0.0, shape)
    one = point(1.0, shape)
    time_interval = Interval.of(np.full(shape, time[0]), np.full(shape, time[1]))
    memo: dict = {}

    def walk(node: Expr) -> Dual:
        key = id(node)
        if key in memo:
            return memo[key]
        if isinstance(node, Const):
            result = Dual(point(node.value, shape), (zero,) * dim, False)
        elif isinstance(node, Time):
            result = Dual(time_interval, (zero,) * dim, False)
        elif isinstance(node, RangeParam):
            result = Dual(Interval.of(np.full(shape, node.low), np.full(shape, node.high)), (zero,) * dim, False)
        elif isinstance(node, Coord):
            result = Dual(coords[node.axis], tuple(one if i == node.axis else zero for i in range(dim)))
        else:
            args = [walk(a) for a in node.args]
            result = _d_call(node.name, args, shape)
            if not any(a.varies for a in args):
                result = Dual(result.value, result.grad, False)
        memo[key] = result
        return result

    return walk(expr)


def jacobian(components: Sequence[Expr], coords: Sequence[Interval], time: tuple[float, float] = ALL_TIME):
    """(values, J) over the boxes: J[i][j] encloses d component_i / d coordinate_j."""
    duals = [evaluate_with_gradient(c, coords, time) for c in components]
    return [d.value for d in duals], [list(d.grad) for d in duals]


def spectral_bound(matrix: Sequence[Sequence[Interval]]) -> np.ndarray:
    """An upper bound of the largest singular value of every matrix inside the interval matrix.

    With M_ij = max |J_ij| over the interval, ||J x|| <= || M |x| || <= ||M||_2 ||x||
    for every J inside, so ||M||_2 (computed per cell, rounded up) bounds ||J||_2.
    It is never larger than the Frobenius norm of M. Infinite entries give infinity.
    """
    rows = len(matrix)
    cols = len(matrix[0])
    shape = np.shape(matrix[0][0].lo)
    m = np.empty(shape + (rows, cols))
    for i in range(rows):
        for j in range(cols):
            m[..., i, j] = matrix[i][j].magnitude
    finite = np.all(np.isfinite(m), axis=(-2, -1))
    safe = np.where(finite[..., None, None], m, 0.0)
    norms = np.linalg.norm(safe.reshape((-1, rows, cols)), ord=2, axis=(1, 2)).reshape(shape)
    return np.where(finite, norms * (1.0 + 1e-9) + 1e-12, INF)
