"""``param NAME = VALUE in [LOW, HIGH] step STEP``: named numbers that may vary over a range.

A scene uses a param like a let. It is checked one of two ways (:class:`ParamMode`):

* as a constant (the ``shadertoy`` and ``sdf`` targets, ``render``, ``bench``): the param is
  :class:`~sdflang.expr.Const` of its value, so the shader is the one of ``let NAME = VALUE``;
  ``--param NAME=VALUE`` (``values``) puts another value of the range in;
* over its range (``check``, ``watch``): the param is a :class:`~sdflang.expr.RangeParam`,
  which the analysis takes over [LOW, HIGH] by interval arithmetic, so its exactness
  classes, Lipschitz bounds, boxes and corrections hold for every value of the range, and
  which GLSL reads from a uniform (``sdfParam0``, ``sdfParam1``, ... in declaration order;
  no name of the user's reaches GLSL).

A file with params is always checked over the ranges first (:func:`sdflang.compiler.front_end`):
what cannot vary (a material id, a setting that must be a constant) is an error there, so a
file that compiles also works with every slider position.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Mapping, Optional

from . import syntax as sx
from .source import Span
from .source_map import Chunk

UNIFORM_PREFIX = "sdfParam"


@dataclass(frozen=True)
class ParamMode:
    """How a check reads the file's params: over their ranges (``vary``), or as constants at
    their values, where ``values`` (name -> number) replaces the declared ones."""

    vary: bool = False
    values: Mapping[str, float] = field(default_factory=dict)


CONSTANT = ParamMode()
OVER_RANGES = ParamMode(vary=True)


@dataclass(frozen=True)
class ParamDeclaration:
    """A checked ``param`` statement: its value (as declared or as ``--param`` gave it), its
    range and step, where it is written and the uniform that carries it where it varies."""

    name: str
    value: float
    low: float
    high: float
    step: Optional[float]
    uniform: str
    span: Span
    name_span: Span

    def as_json(self) -> dict:
        return {"name": self.name, "value": self.value, "low": self.low, "high": self.high, "step": self.step,
                "uniform": self.uniform, "line": self.span.line, "column": self.span.column}


def uniform_name(index: int) -> str:
    return f"{UNIFORM_PREFIX}{index}"


def declares_params(module: sx.Module) -> bool:
    return any(isinstance(statement, sx.ParamStatement) for statement in module.statements)


def names_read(node: sx.Expression) -> set[str]:
    """The names an expression of the syntax tree reads (every field of every node walked)."""
    found, stack = set(), [node]
    while stack:
        current = stack.pop()
        if isinstance(current, sx.Name):
            found.add(current.name)
        elif isinstance(current, (tuple, list)):
            stack.extend(current)
        elif dataclasses.is_dataclass(current) and not isinstance(current, Span):
            stack.extend(getattr(current, f.name) for f in dataclasses.fields(current))
    return found


def params_read(value) -> list:
    """The :class:`~sdflang.expr.RangeParam` leaves a number or vector reads, each once."""
    from .expr import Op, RangeParam, Vec

    found: dict = {}
    stack = list(value.items) if isinstance(value, Vec) else [value]
    while stack:
        current = stack.pop()
        if isinstance(current, RangeParam):
            found.setdefault(current.name, current)
        elif isinstance(current, Op):
            stack.extend(current.args)
    return sorted(found.values(), key=lambda p: p.name)


def why_not_constant(value, default: str) -> str:
    """Why a value is no constant: the param it reads and its range, else ``default``."""
    read = params_read(value)
    if not read:
        return default
    first = read[0]
    return f"param '{first.name}' varies over [{first.low:g}, {first.high:g}] (a let binds a constant)"


def reads_only_params(expr) -> bool:
    """Whether an expression reads params and nothing else that varies (no time, no coordinates)."""
    from .expr import Const, Op, RangeParam

    found, stack = False, [expr]
    while stack:
        current = stack.pop()
        if isinstance(current, RangeParam):
            found = True
        elif isinstance(current, Op):
            stack.extend(current.args)
        elif not isinstance(current, Const):
            return False
    return found


def value_range(expr) -> tuple[float, float]:
    """The interval of an expression's values over its params' ranges (interval arithmetic),
    its ends as the float32 values the GPU reads: the outward rounding of the enclosure
    (:mod:`sdflang.interval`, 1e-300 and an ulp) must not make ``0.1 * [0, 1]`` negative."""
    import numpy as np

    from . import interval

    enclosure = interval.evaluate(expr)
    with np.errstate(over="ignore"):
        return float(np.float32(enclosure.lo)), float(np.float32(enclosure.hi))


def parse_assignment(text: str) -> tuple[str, float]:
    """``NAME=VALUE`` of ``--param`` as (name, value); ValueError with the reason otherwise."""
    name, equals, value = text.partition("=")
    name = name.strip()
    if not equals or not name.isidentifier() or not name.isascii():
        raise ValueError(f"--param takes NAME=VALUE (e.g. --param radius=0.3), not {text!r}")
    try:
        number = float(value)
    except ValueError:
        raise ValueError(f"--param {name}: {value.strip()!r} is not a number") from None
    if not math.isfinite(number):
        raise ValueError(f"--param {name}: the value must be a finite number, not {value.strip()!r}")
    return name, number


def unknown_names(values: Mapping[str, float], declared: tuple[ParamDeclaration, ...]) -> Optional[str]:
    """Why ``--param`` names that the scene does not declare are refused, or None."""
    names = [d.name for d in declared]
    unknown = [name for name in values if name not in names]
    if not unknown:
        return None
    has = f"its params are {', '.join(names)}" if names else "it declares no param"
    return f"--param {unknown[0]}: the scene has no param '{unknown[0]}' ({has})"


def uniform_chunks(params: tuple[ParamDeclaration, ...], vary: bool) -> list[Chunk]:
    """The uniform declarations of the params where they vary (none where they are constants)."""
    if not vary:
        return []
    return [Chunk(f"uniform float {p.uniform};  // {p.span.line}:{p.span.column} param {p.name} in "
                  f"[{p.low:g}, {p.high:g}]", p.span) for p in params]
