"""Numeric expressions of the scene IR: constants, ``time``, params, point coordinates and operations.

An :class:`Expr` is what a numeric argument becomes after checking. Building one
through :func:`apply` folds it at once when every operand is constant, so a value
without ``time`` or coordinates is always a :class:`Const`. Each expression can be
evaluated in float64 (numpy, for the reference evaluator) and written as GLSL.
Vectors are :class:`Vec` tuples of expressions.
"""

from __future__ import annotations

import contextlib
import contextvars
import functools
import math
from dataclasses import dataclass
from typing import Callable, Union

import numpy as np

from .fast_init import fast_frozen_init


class FoldError(ValueError):
    """Raised when a constant expression has no finite value (division by zero, sqrt(-1), ...)."""


@fast_frozen_init
@dataclass(frozen=True)
class Const:
    value: float


@dataclass(frozen=True)
class Time:
    """Shadertoy's ``iTime``: seconds since the shader started."""


@fast_frozen_init
@dataclass(frozen=True)
class Coord:
    """A coordinate of the point being evaluated (x, y or z), used inside ``deform``."""

    axis: int


@fast_frozen_init
@dataclass(frozen=True)
class RangeParam:
    """A ``param`` where it varies (a live preview's slider, :mod:`sdflang.params`).

    The analysis takes it over [low, high] (interval arithmetic), GLSL reads the uniform
    ``uniform``, and float64 evaluation its ``value`` or the one :func:`param_values` sets.
    Where a param is a constant (the shadertoy and sdf targets) it is a :class:`Const`.
    """

    name: str
    uniform: str
    value: float
    low: float
    high: float


@fast_frozen_init
@dataclass(frozen=True)
class Op:
    name: str
    args: tuple["Expr", ...]


Expr = Union[Const, Time, Coord, RangeParam, Op]

# name -> value of the params that float64 evaluation reads instead of their declared values.
_PARAM_VALUES: contextvars.ContextVar[dict] = contextvars.ContextVar("param_values", default={})


@contextlib.contextmanager
def param_values(values: dict):
    """Evaluate :class:`RangeParam` leaves at ``values`` (name -> number) inside the block."""
    token = _PARAM_VALUES.set(dict(values))
    try:
        yield
    finally:
        _PARAM_VALUES.reset(token)

_AXES = "xyz"


@dataclass(frozen=True)
class Function:
    """A math function of the language: arities, float64 semantics and GLSL spelling.

    ``domain`` rejects constant arguments outside the function's domain (a compile-time
    error). A non-constant argument cannot be checked, so functions with a restricted
    domain carry a ``guard``: the GLSL call with its arguments clamped into the domain
    (``{0}``, ``{1}`` are the printed arguments), and ``numpy`` applies the same clamp, so
    the language's value of ``sqrt(x)`` for a non-constant x < 0 is ``sqrt(0)`` on the GPU
    and in the reference alike instead of GLSL's undefined result (NaN on most drivers).
    """

    name: str
    arities: tuple[int, ...]
    numpy: Callable
    glsl: str
    domain: Callable[..., str | None] = lambda *args: None
    guard: str | None = None


def _domain_sqrt(x):
    return "sqrt of a negative number" if x < 0 else None


def _domain_log(x):
    return "log of a number <= 0" if x <= 0 else None


def _domain_unit(name):
    return lambda x: f"{name} of a number outside [-1, 1]" if abs(x) > 1 else None


def _domain_pow(x, y):
    if x < 0:
        return "pow of a negative base (GLSL leaves it undefined)"
    if x == 0 and y <= 0:
        return "pow(0, y) with y <= 0"
    return None


def _domain_div(x, y):
    return "division by zero" if y == 0 else None


def _atan(y, x=None):
    return np.arctan(y) if x is None else np.arctan2(y, x)


def _fract(x):
    return x - np.floor(x)


def _mix(a, b, t):
    return a * (1.0 - t) + b * t


def _smoothstep(e0, e1, x):
    """GLSL's smoothstep, t^2 (3 - 2t) with t = clamp((x - e0) / (e1 - e0), 0, 1), defined for
    every pair of edges: reversed edges (e0 > e1) give 1 - smoothstep(e1, e0, x), as the formula
    does, and equal edges the step at e0 (GLSL leaves both undefined; see SMOOTHSTEP_DEFINED)."""
    e0, e1, x = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (e0, e1, x)))
    equal = e0 == e1
    with np.errstate(all="ignore"):
        t = np.clip((x - e0) / np.where(equal, 1.0, e1 - e0), 0.0, 1.0)
    t = np.where(equal, (x >= e0).astype(np.float64), t)
    return (t * t * (3.0 - 2.0 * t))[()]


# The smallest normal float32: the clamp of log's argument (log of it is -87.3, finite).
FLOAT32_TINY = 1.1754943508222875e-38


def _clamped_sqrt(x):
    return np.sqrt(np.maximum(x, 0.0))


def _clamped_unit(function):
    return lambda x: function(np.clip(x, -1.0, 1.0))


# The largest float32: pow(0, y < 0) in the language (GLSL leaves it undefined; +infinity in IEEE).
FLOAT32_MAX = 3.4028234663852886e38


def _clamped_pow(x, y):
    """The language's pow: the base clamped to >= 0; pow(0, y) is 0 for y > 0, 1 for y = 0 and the
    largest float32 for y < 0, where GLSL leaves pow undefined (llvmpipe returns arbitrary finite
    values): the GLSL helper ``powDefined`` computes the same."""
    x, y = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
    with np.errstate(all="ignore"):
        positive = np.power(np.where(x > 0.0, x, 1.0), y)
    at_zero = np.where(y > 0.0, 0.0, np.where(y == 0.0, 1.0, FLOAT32_MAX))
    return np.where(x > 0.0, positive, at_zero)[()]


def _clamped_log(x):
    return np.log(np.maximum(x, FLOAT32_TINY))


FUNCTIONS: dict[str, Function] = {
    f.name: f
    for f in [
        Function("sin", (1,), np.sin, "sin"),
        Function("cos", (1,), np.cos, "cos"),
        Function("tan", (1,), np.tan, "tan"),
        Function("asin", (1,), _clamped_unit(np.arcsin), "asin", _domain_unit("asin"), "asin(clamp({0}, -1.0, 1.0))"),
        Function("acos", (1,), _clamped_unit(np.arccos), "acos", _domain_unit("acos"), "acos(clamp({0}, -1.0, 1.0))"),
        Function("atan", (1, 2), _atan, "atan"),
        Function("sqrt", (1,), _clamped_sqrt, "sqrt", _domain_sqrt, "sqrt(max({0}, 0.0))"),
        Function("abs", (1,), np.abs, "abs"),
        Function("min", (2,), np.minimum, "min"),
        Function("max", (2,), np.maximum, "max"),
        Function("pow", (2,), _clamped_pow, "pow", _domain_pow, "pow(max({0}, 0.0), {1})"),
        Function("exp", (1,), np.exp, "exp"),
        Function("log", (1,), _clamped_log, "log", _domain_log, "log(max({0}, 1.1754944e-38))"),
        Function("floor", (1,), np.floor, "floor"),
        Function("fract", (1,), _fract, "fract"),
        Function("clamp", (3,), lambda x, lo, hi: np.minimum(np.maximum(x, lo), hi), "clamp"),
        Function("mix", (3,), _mix, "mix"),
        Function("smoothstep", (3,), _smoothstep, "smoothstep"),
    ]
}

OPERATORS: dict[str, Function] = {
    "+": Function("+", (2,), np.add, "+"),
    "-": Function("-", (2,), np.subtract, "-"),
    "*": Function("*", (2,), np.multiply, "*"),
    "/": Function("/", (2,), np.divide, "/", _domain_div),
    "neg": Function("neg", (1,), np.negative, "-"),
}


# Folding + - * /, negation, min, max and abs on Python floats: the same IEEE double
# operations as numpy's float64 (overflow gives inf, which folding rejects; division by zero
# never gets here; min and max give the second operand when both are equal, as numpy does,
# which decides the sign of a zero), at a fraction of the cost of a numpy call per constant.
_FLOAT_ARITHMETIC: dict[str, Callable[..., float]] = {
    "+": lambda a, b: a + b,
    "-": lambda a, b: a - b,
    "*": lambda a, b: a * b,
    "/": lambda a, b: a / b,
    "neg": lambda a: -a,
    "min": lambda a, b: a if a < b else b,
    "max": lambda a, b: a if a > b else b,
    "abs": abs,
}


# A factor that changes over time is kept off 0 where the operator divides by it (scale's k):
# below this magnitude it reads as NONZERO_TINY, the operand 1e12 times smaller, where p / 0
# would be infinite and the distance times |0| NaN. p / 1e-12 stays finite, its square too, for
# points within 1e7 of the origin.
NONZERO_TINY = 1e-12


def _nonzero(x):
    x = np.asarray(x, dtype=np.float64)
    return np.where(np.abs(x) < NONZERO_TINY, NONZERO_TINY, x)[()]


# Functions the compiler writes into prepared arguments and a user cannot call.
INTERNAL: dict[str, Function] = {
    "nonzero": Function("nonzero", (1,), _nonzero, "nonzeroFactor"),
}


def _function(name: str) -> Function:
    return OPERATORS.get(name) or INTERNAL.get(name) or FUNCTIONS[name]


def nonzero(value: Expr) -> Expr:
    """``value`` kept off 0 (:data:`NONZERO_TINY`) where it changes over time; the checker rejects
    a constant or slider range that is or reaches 0, so those stay as they are."""
    return apply("nonzero", value) if uses_time(value) else value


def apply(name: str, *args: Expr) -> Expr:
    """The expression ``name(args)``, folded when every argument is constant.

    Raises :class:`FoldError` when a constant result is not a finite number.
    """
    function = _function(name)
    if all(isinstance(a, Const) for a in args):
        values = [a.value for a in args]
        problem = function.domain(*values)
        if problem:
            raise FoldError(problem)
        arithmetic = _FLOAT_ARITHMETIC.get(name)
        if arithmetic is not None:
            result = arithmetic(*values)
        else:
            with np.errstate(all="ignore"):
                result = float(function.numpy(*[np.float64(v) for v in values]))
        if not math.isfinite(result):
            raise FoldError("the result is not a finite number")
        return Const(result)
    return _simplify(name, args)


def _simplify(name: str, args: tuple[Expr, ...]) -> Expr:
    """Identities that keep time-dependent expressions short: x*1, x+0, 0*x ..."""
    if len(args) == 2:
        a, b = args
        if name == "*":
            for x, y in ((a, b), (b, a)):
                if x == Const(1.0):
                    return y
                if x == Const(0.0):
                    return x
        if name == "+":
            for x, y in ((a, b), (b, a)):
                if x == Const(0.0):
                    return y
        if name in ("-", "/") and b == Const(0.0 if name == "-" else 1.0):
            return a
    return Op(name, tuple(args))


def const(value: float) -> Const:
    return Const(float(value))


def is_constant(expr: Expr) -> bool:
    return isinstance(expr, Const)


def uses_time(expr: Expr) -> bool:
    if isinstance(expr, Time):
        return True
    if isinstance(expr, Op):
        return any(uses_time(a) for a in expr.args)
    return False


def coords_used(expr: Expr) -> set[int]:
    if isinstance(expr, Coord):
        return {expr.axis}
    if isinstance(expr, Op):
        return set().union(*(coords_used(a) for a in expr.args))
    return set()


def evaluate(expr: Expr, time: float = 0.0, point: np.ndarray | None = None):
    """Float64 value of the expression; ``point`` is an (N, dim) array for coordinates."""
    if isinstance(expr, Const):
        return expr.value
    if isinstance(expr, Time):
        return float(time)
    if isinstance(expr, RangeParam):
        return float(_PARAM_VALUES.get().get(expr.name, expr.value))
    if isinstance(expr, Coord):
        assert point is not None, "coordinates outside a deform"
        return point[..., expr.axis]
    args = [evaluate(a, time, point) for a in expr.args]
    with np.errstate(all="ignore"):
        return _function(expr.name).numpy(*args)


# --- GLSL -----------------------------------------------------------------------------

_PRECEDENCE = {"+": 1, "-": 1, "*": 2, "/": 2, "neg": 3}


@functools.lru_cache(maxsize=1 << 16)
def glsl_float(value: float) -> str:
    """A GLSL float literal: the shortest text that gives the same float32, always with a '.'.

    Non-finite values never reach GLSL (folding rejects them), and ``-0.0`` prints as ``0.0``
    (so ``0.0`` and ``-0.0`` may share the cache). A scene repeats its numbers (sizes,
    offsets, the constants of its helpers): each is formatted once.
    """
    if not math.isfinite(value):
        raise ValueError(f"non-finite value {value!r} cannot be written as GLSL")
    with np.errstate(over="ignore"):
        single = np.float32(value)
    if not np.isfinite(single):
        raise ValueError(f"{value!r} is beyond the range of a 32-bit float")
    if single == 0:
        return "0.0"
    text = np.format_float_positional(single, unique=True, trim="0")
    magnitude = abs(float(single))
    if magnitude >= 1e7 or magnitude < 1e-4 or len(text) > 12:
        text = np.format_float_scientific(single, unique=True, trim="0", exp_digits=1)
        mantissa, exponent = text.split("e")
        if "." not in mantissa:
            mantissa += ".0"
        if mantissa.endswith("."):
            mantissa += "0"
        return f"{mantissa}e{int(exponent)}"
    if text.endswith("."):
        text += "0"
    return text


# Periodic functions whose argument may be reduced modulo a period of time first.
_PERIODIC = ("sin", "cos", "tan")

TIME_PHASE = "timePhase"
TIME_PHASE_SOURCE = """// The angle k * t, computed as k * (t mod 2 pi / |k|) so that it stays small: sin, cos and tan
// of it equal those of k * t (2 pi / |k| is a period of each), and float32 keeps it exact to
// ~1e-7 where the plain product k * t at t = 1e5 is already off by up to ulp(k * t) / 2 ~ 0.016.
// The period comes split as period.x + period.y + period.z (Cody-Waite), x and y with 8
// significant bits so that n * x and n * y are exact for |n| < 65536 whole periods.
float timePhase(float t, float k, vec3 period) {
    float n = floor(t / (period.x + period.y + period.z));
    return k * (((t - n * period.x) - n * period.y) - n * period.z);
}"""

# GLSL helpers that printed expressions may call, by name: the emitter adds the ones a
# scene's expressions need (``needs`` of :func:`to_glsl`).
POW_DEFINED = "powDefined"
POW_DEFINED_SOURCE = """// pow as the language defines it where GLSL leaves it undefined (a base <= 0): the base clamped
// to >= 0, and pow(0, y) = 0 for y > 0, 1 for y = 0, the largest float32 for y < 0.
float powDefined(float x, float y) {
    return x > 0.0 ? pow(x, y) : (y > 0.0 ? 0.0 : (y == 0.0 ? 1.0 : 3.4028235e38));
}"""

SMOOTHSTEP_DEFINED = "smoothstepDefined"
SMOOTHSTEP_DEFINED_SOURCE = """// smoothstep as the language defines it for edges that vary: GLSL's formula, which reversed
// edges (e0 > e1) follow, and the step at e0 for equal edges (GLSL leaves both undefined).
float smoothstepDefined(float e0, float e1, float x) {
    float t = e0 == e1 ? step(e0, x) : clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}"""

NONZERO_FACTOR = "nonzeroFactor"
NONZERO_FACTOR_SOURCE = """// A factor that changes over time, kept off 0 where it divides (scale's k): below 1e-12 in
// magnitude it reads as 1e-12, the shape 1e12 times smaller, not p / 0 = inf and inf * 0 = NaN.
float nonzeroFactor(float k) {
    return abs(k) < 1.0e-12 ? 1.0e-12 : k;
}"""

EXPRESSION_HELPERS = {TIME_PHASE: TIME_PHASE_SOURCE, POW_DEFINED: POW_DEFINED_SOURCE,
                      SMOOTHSTEP_DEFINED: SMOOTHSTEP_DEFINED_SOURCE, NONZERO_FACTOR: NONZERO_FACTOR_SOURCE}


def time_linear(expr: Expr) -> tuple[float, Expr] | None:
    """(k, rest) with expr == k * time + rest, k a nonzero constant and rest free of time.

    None when the expression is not of that form (no time, or time other than linearly:
    ``time * time``, ``x * time``, ``sin(time)``).
    """
    split = _split_time(expr)
    if split is None or split[0] == 0.0:
        return None
    return split


def _split_time(expr: Expr) -> tuple[float, Expr] | None:
    if isinstance(expr, Time):
        return 1.0, Const(0.0)
    if not uses_time(expr):
        return 0.0, expr
    if not isinstance(expr, Op):
        return None
    name, args = expr.name, expr.args
    if name in ("+", "-"):
        left, right = _split_time(args[0]), _split_time(args[1])
        if left is None or right is None:
            return None
        if name == "+":
            return left[0] + right[0], apply("+", left[1], right[1])
        return left[0] - right[0], apply("-", left[1], right[1])
    if name == "neg":
        inner = _split_time(args[0])
        return None if inner is None else (-inner[0], apply("neg", inner[1]))
    if name == "*":
        for factor, other in ((args[0], args[1]), (args[1], args[0])):
            if isinstance(factor, Const):
                inner = _split_time(other)
                if inner is not None:
                    return factor.value * inner[0], apply("*", factor, inner[1])
        return None
    if name == "/" and isinstance(args[1], Const):
        inner = _split_time(args[0])
        return None if inner is None else (inner[0] / args[1].value, apply("/", inner[1], args[1]))
    return None


def _bits(value: float, bits: int) -> float:
    """``value`` rounded to ``bits`` significant bits (exact in float32 for bits <= 24)."""
    mantissa, exponent = math.frexp(value)
    return math.ldexp(round(mantissa * (1 << bits)), exponent - bits)


# Below this rate (radians per second) the period exceeds 1e7 s (four months of iTime):
# reducing would change nothing for any time a shader sees, and the period may not
# even be a float32.
MIN_REDUCED_RATE = 2.0 * math.pi / 1e7


def period_split(k: float) -> tuple[float, float, float]:
    """The period 2 pi / |k| as hi + mid + lo, hi and mid of 8 significant bits, lo a float32."""
    period = 2.0 * math.pi / abs(k)
    hi = _bits(period, 8)
    mid = _bits(period - hi, 8) if period != hi else 0.0
    lo = float(np.float32(period - hi - mid))
    return hi, mid, lo


@dataclass
class _Printer:
    point: str
    time: str
    needs: set | None

    def phase(self, expr: Expr) -> str:
        """An angle's GLSL, reduced modulo its period when it is linear in time."""
        split = time_linear(expr)
        if split is None:
            return self.text(expr, 0)
        k, rest = split
        if abs(k) < MIN_REDUCED_RATE:
            return self.text(expr, 0)
        if self.needs is not None:
            self.needs.add(TIME_PHASE)
        period = ", ".join(glsl_float(v) for v in period_split(k))
        reduced = f"{TIME_PHASE}({self.time}, {glsl_float(k)}, vec3({period}))"
        if rest == Const(0.0):
            return reduced
        return f"{reduced} + {self.text(rest, _PRECEDENCE['+'])}"

    def text(self, expr: Expr, parent: int) -> str:
        if isinstance(expr, Const):
            text = glsl_float(expr.value)
            return f"({text})" if text.startswith("-") and parent else text
        if isinstance(expr, Time):
            return self.time
        if isinstance(expr, RangeParam):
            return expr.uniform
        if isinstance(expr, Coord):
            return f"{self.point}.{_AXES[expr.axis]}"
        name = expr.name
        if name == "neg":
            text = "-" + self.text(expr.args[0], _PRECEDENCE["neg"])
            return f"({text})" if parent else text
        if name in _PRECEDENCE:
            own = _PRECEDENCE[name]
            left = self.text(expr.args[0], own)
            # The right operand of - and / needs parentheses at equal precedence.
            right = self.text(expr.args[1], own + (1 if name in "-/" else 0))
            text = f"{left} {name} {right}"
            return f"({text})" if parent > own else text
        if name == "nonzero":
            (value,) = (self.text(a, 0) for a in expr.args)
            if self.needs is None:
                # No helper can be added here: the same definition, inline.
                return f"(abs({value}) < 1.0e-12 ? 1.0e-12 : ({value}))"
            self.needs.add(NONZERO_FACTOR)
            return f"{NONZERO_FACTOR}({value})"
        function = FUNCTIONS[name]
        if name in _PERIODIC:
            return f"{function.glsl}({self.phase(expr.args[0])})"
        args = [self.text(a, 0) for a in expr.args]
        if name == "pow" and not (isinstance(expr.args[1], Const) and expr.args[1].value > 0.0):
            # An exponent that may be <= 0: GLSL's pow(0, y) is undefined there.
            if self.needs is None:
                # No helper can be added here: the same definition, inline.
                x, y = (f"({a})" for a in args)
                return f"({x} > 0.0 ? pow({x}, {y}) : ({y} > 0.0 ? 0.0 : ({y} == 0.0 ? 1.0 : 3.4028235e38)))"
            self.needs.add(POW_DEFINED)
            return f"{POW_DEFINED}({', '.join(args)})"
        if name == "smoothstep":
            return self.smoothstep(expr.args, args)
        if function.guard is not None and not (name in ("sqrt", "pow") and _nonnegative(expr.args[0])):
            return function.guard.format(*args)
        return f"{function.glsl}({', '.join(args)})"


    def smoothstep(self, edges_and_x, args: list[str]) -> str:
        """GLSL's smoothstep where the language's meaning is GLSL's (constant edges e0 < e1),
        its mirror image for reversed constant edges, a step for equal ones, else the helper."""
        e0, e1, _ = edges_and_x
        if isinstance(e0, Const) and isinstance(e1, Const):
            if e0.value < e1.value:
                return f"smoothstep({', '.join(args)})"
            if e0.value > e1.value:
                return f"(1.0 - smoothstep({args[1]}, {args[0]}, {args[2]}))"
            return f"step({args[0]}, {args[2]})"
        if self.needs is None:
            e0_text, e1_text, x_text = (f"({a})" for a in args)
            t = f"({e0_text} == {e1_text} ? step({e0_text}, {x_text}) : clamp(({x_text} - {e0_text}) / ({e1_text} - {e0_text}), 0.0, 1.0))"
            return f"({t} * {t} * (3.0 - 2.0 * {t}))"
        self.needs.add(SMOOTHSTEP_DEFINED)
        return f"{SMOOTHSTEP_DEFINED}({', '.join(args)})"


def _nonnegative(expr: Expr) -> bool:
    """Whether the expression is >= 0 by its form (a sum of squares, as in a vector's length)."""
    if isinstance(expr, Const):
        return expr.value >= 0
    if isinstance(expr, Op):
        if expr.name == "*" and expr.args[0] == expr.args[1]:
            return True
        if expr.name in ("+", "*"):
            return all(_nonnegative(a) for a in expr.args)
        return expr.name in ("abs", "sqrt", "exp")
    return False


def to_glsl(expr: Expr, point: str = "p", time: str = "iTime", angle: bool = False, needs: set | None = None) -> str:
    """GLSL for the expression; coordinates read ``point.x`` etc.

    ``angle``: the value is only used through sin and cos (a rotation's angle), so a
    value linear in time is reduced modulo its period like the argument of ``sin``.
    ``needs`` collects the names of :data:`EXPRESSION_HELPERS` the text calls.
    """
    printer = _Printer(point, time, needs)
    return printer.phase(expr) if angle else printer.text(expr, 0)


# --- vectors ------------------------------------------------------------------------------


NORMALIZE_TINY = 1e-18


@fast_frozen_init
@dataclass(frozen=True)
class Vec:
    items: tuple[Expr, ...]

    @property
    def dim(self) -> int:
        return len(self.items)

    @property
    def is_constant(self) -> bool:
        return all(isinstance(i, Const) for i in self.items)

    def values(self) -> tuple[float, ...]:
        assert self.is_constant
        return tuple(i.value for i in self.items)

    @staticmethod
    def splat(value: Expr, dim: int) -> "Vec":
        return Vec((value,) * dim)

    def __add__(self, other: "Vec") -> "Vec":
        return Vec(tuple(apply("+", a, b) for a, b in zip(self.items, other.items)))

    def __sub__(self, other: "Vec") -> "Vec":
        return Vec(tuple(apply("-", a, b) for a, b in zip(self.items, other.items)))

    def scaled(self, factor: Expr) -> "Vec":
        return Vec(tuple(apply("*", a, factor) for a in self.items))

    def dot(self, other: "Vec") -> Expr:
        total: Expr = Const(0.0)
        for a, b in zip(self.items, other.items):
            total = apply("+", total, apply("*", a, b))
        return total

    def length(self) -> Expr:
        return apply("sqrt", self.dot(self))

    def normalized(self) -> "Vec":
        """The unit vector; a vector that depends on time may pass through zero, so its length
        is taken as at least NORMALIZE_TINY: the zero vector normalizes to zero (not 0/0 = NaN),
        and no float32 vector normalizes to more than unit length (1e-18 is above the square
        root of the smallest normal float32, so dot(v, v) does not underflow first)."""
        return self.scaled(apply("/", Const(1.0), apply("max", self.length(), Const(NORMALIZE_TINY))))

    def evaluate(self, time: float = 0.0, point=None):
        return tuple(evaluate(i, time, point) for i in self.items)


def vec_glsl(vec: Vec, point: str = "p", time: str = "iTime", needs: set | None = None) -> str:
    items = [to_glsl(i, point, time, needs=needs) for i in vec.items]
    if len(set(items)) == 1:
        return f"vec{vec.dim}({items[0]})"
    return f"vec{vec.dim}({', '.join(items)})"


def uses_time_value(value) -> bool:
    if isinstance(value, Vec):
        return any(uses_time(i) for i in value.items)
    return uses_time(value)
