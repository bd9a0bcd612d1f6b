"""Numeric expressions of the scene IR: constants, ``time``, point coordinates and operations.

An :class:`Expr` is what a numeric argument becomes after checking. Building one
through :func:`apply` folds it at once when every operand is constant, so a value
without ``time`` or coordinates is always a :class:`Const`. Each expression can be
evaluated in float64 (numpy, for the reference evaluator) and written as GLSL.
Vectors are :class:`Vec` tuples of expressions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Union

import numpy as np


class FoldError(ValueError):
    """Raised when a constant expression has no finite value (division by zero, sqrt(-1), ...)."""


@dataclass(frozen=True)
class Const:
    value: float


@dataclass(frozen=True)
class Time:
    """Shadertoy's ``iTime``: seconds since the shader started."""


@dataclass(frozen=True)
class Coord:
    """A coordinate of the point being evaluated (x, y or z), used inside ``deform``."""

    axis: int


@dataclass(frozen=True)
class Op:
    name: str
    args: tuple["Expr", ...]


Expr = Union[Const, Time, Coord, Op]

_AXES = "xyz"


@dataclass(frozen=True)
class Function:
    """A math function of the language: arities, float64 semantics and GLSL spelling."""

    name: str
    arities: tuple[int, ...]
    numpy: Callable
    glsl: str
    domain: Callable[..., str | None] = lambda *args: None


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


FUNCTIONS: dict[str, Function] = {
    f.name: f
    for f in [
        Function("sin", (1,), np.sin, "sin"),
        Function("cos", (1,), np.cos, "cos"),
        Function("tan", (1,), np.tan, "tan"),
        Function("asin", (1,), np.arcsin, "asin", _domain_unit("asin")),
        Function("acos", (1,), np.arccos, "acos", _domain_unit("acos")),
        Function("atan", (1, 2), _atan, "atan"),
        Function("sqrt", (1,), np.sqrt, "sqrt", _domain_sqrt),
        Function("abs", (1,), np.abs, "abs"),
        Function("min", (2,), np.minimum, "min"),
        Function("max", (2,), np.maximum, "max"),
        Function("pow", (2,), np.power, "pow", _domain_pow),
        Function("exp", (1,), np.exp, "exp"),
        Function("log", (1,), np.log, "log", _domain_log),
        Function("floor", (1,), np.floor, "floor"),
        Function("fract", (1,), _fract, "fract"),
        Function("clamp", (3,), lambda x, lo, hi: np.minimum(np.maximum(x, lo), hi), "clamp"),
        Function("mix", (3,), _mix, "mix"),
    ]
}

_OPERATORS: dict[str, Function] = {
    "+": Function("+", (2,), np.add, "+"),
    "-": Function("-", (2,), np.subtract, "-"),
    "*": Function("*", (2,), np.multiply, "*"),
    "/": Function("/", (2,), np.divide, "/", _domain_div),
    "neg": Function("neg", (1,), np.negative, "-"),
}


def _function(name: str) -> Function:
    return _OPERATORS.get(name) or FUNCTIONS[name]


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
    if isinstance(expr, Coord):
        assert point is not None, "coordinates outside a deform"
        return point[..., expr.axis]
    args = [evaluate(a, time, point) for a in expr.args]
    with np.errstate(all="ignore"):
        return _function(expr.name).numpy(*args)


# --- GLSL -----------------------------------------------------------------------------

_PRECEDENCE = {"+": 1, "-": 1, "*": 2, "/": 2, "neg": 3}


def glsl_float(value: float) -> str:
    """A GLSL float literal: the shortest text that gives the same float32, always with a '.'.

    Non-finite values never reach GLSL (folding rejects them), and ``-0.0`` prints as ``0.0``.
    """
    if not math.isfinite(value):
        raise ValueError(f"non-finite value {value!r} cannot be written as GLSL")
    single = np.float32(value)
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


def to_glsl(expr: Expr, point: str = "p", time: str = "iTime") -> str:
    """GLSL for the expression; coordinates read ``point.x`` etc."""
    return _glsl(expr, point, time, 0)


def _glsl(expr: Expr, point: str, time: str, parent: int) -> str:
    if isinstance(expr, Const):
        text = glsl_float(expr.value)
        return f"({text})" if text.startswith("-") and parent else text
    if isinstance(expr, Time):
        return time
    if isinstance(expr, Coord):
        return f"{point}.{_AXES[expr.axis]}"
    name = expr.name
    if name == "neg":
        text = "-" + _glsl(expr.args[0], point, time, _PRECEDENCE["neg"])
        return f"({text})" if parent else text
    if name in _PRECEDENCE:
        own = _PRECEDENCE[name]
        left = _glsl(expr.args[0], point, time, own)
        # The right operand of - and / needs parentheses at equal precedence.
        right = _glsl(expr.args[1], point, time, own + (1 if name in "-/" else 0))
        text = f"{left} {name} {right}"
        return f"({text})" if parent > own else text
    args = ", ".join(_glsl(a, point, time, 0) for a in expr.args)
    return f"{FUNCTIONS[name].glsl}({args})"


# --- vectors ------------------------------------------------------------------------------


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
        return self.scaled(apply("/", Const(1.0), self.length()))

    def evaluate(self, time: float = 0.0, point=None):
        return tuple(evaluate(i, time, point) for i in self.items)


def vec_glsl(vec: Vec, point: str = "p", time: str = "iTime") -> str:
    items = [to_glsl(i, point, time) for i in vec.items]
    if len(set(items)) == 1:
        return f"vec{vec.dim}({items[0]})"
    return f"vec{vec.dim}({', '.join(items)})"


def uses_time_value(value) -> bool:
    if isinstance(value, Vec):
        return any(uses_time(i) for i in value.items)
    return uses_time(value)
