"""The catalogue: every primitive and operator of sdflang, declared once.

Each :class:`Entry` carries what every stage needs to know about one shape
constructor: its user-facing name and parameters (type, default, valid range), the
dimension of its result, its GLSL helper, its float64 reference implementation, a
one-line doc and an example. Adding a primitive is adding one entry here; the
grammar names none of them, and the checker, the reference evaluator, the GLSL
generator and the docs all read this table.

A name may have several variants (``cylinder(r)`` and ``cylinder(r, half_height)``;
``segment`` in 2D and 3D); the checker picks the variant whose parameters fit the
arguments.

Roles. An entry is one of:

* a **primitive**: ``glsl`` is ``float sdXxx(vecN p, args...)``; ``reference(p, **args)``;
* a **domain/distance operator** on one shape: ``point`` maps the outer point to the
  point at which the operand is evaluated (``vecM pXxx(vecN p, args...)``), and
  ``distance`` maps the operand's distance (``float dXxx(float d, vecN p, args...)``);
  either may be absent;
* a **combinator** of several shapes: ``combine`` folds two distances
  (``float opXxx(float a, float b, args...)``) left to right, and ``pick_first`` says
  when the result's material is the first operand's.

GLSL naming convention (stated in every generated file's banner): ``sd*`` distance to
a primitive, ``p*`` domain operators (return a point), ``d*`` distance operators,
``op*`` combinators, with a ``2``/``3`` suffix where a name exists in both dimensions.
Each helper's comment says whether the function is an exact distance or a bound.
"""

from __future__ import annotations

import functools
import math
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from typing import Callable, Iterator, Optional

import numpy as np

from . import formulas as F
from . import polygon as P
from . import rules as R
from .expr import EXPRESSION_HELPERS, NONZERO_TINY, Const, Vec, apply, nonzero, uses_time

# Parameter types.
NUMBER = "number"
VEC2 = "vec2"
VEC3 = "vec3"
SIZE2 = "size2"  # a number (splatted) or a vec2
SIZE3 = "size3"  # a number (splatted) or a vec3
SHAPE2 = "shape2"
SHAPE3 = "shape3"
SHAPES2 = "shapes2"  # one or more 2D shapes (variadic)
SHAPES3 = "shapes3"
MAP2 = "map2"  # a vec2 expression in the coordinates x, y
MAP3 = "map3"  # a vec3 expression in x, y, z
POINTS2 = "points2"  # one or more vec2 points (variadic); in the IR one vector of their coordinates

SHAPE_TYPES = {SHAPE2: 2, SHAPE3: 3, SHAPES2: 2, SHAPES3: 3}
VARIADIC_TYPES = {SHAPES2, SHAPES3, POINTS2}
MAP_TYPES = {MAP2: 2, MAP3: 3}

# Constraints on constant argument values, checked at compile time.
NONNEG = "nonneg"  # >= 0 (every component of a vector)
POSITIVE = "positive"  # > 0 (every component)
NONZERO = "nonzero"  # a number != 0, or a vector of nonzero length
WHOLE = "whole"  # a constant whole number >= 1 (every component): a count
WHOLE3 = "whole3"  # a constant whole number >= 3: the sides of a polygon
WHOLE_CONSTRAINTS = {WHOLE: 1, WHOLE3: 3}  # the constraint -> the least whole number it allows

REQUIRED = object()


@dataclass(frozen=True)
class Param:
    name: str
    type: str
    doc: str
    default: object = REQUIRED
    constraint: Optional[str] = None
    named_only: bool = False
    minimum_count: int = 1  # for variadic parameters (shapes, points)
    # An angle: the helpers use it only through sin and cos, so the generator may reduce a
    # value linear in time modulo its period (float32 precision at large time).
    angle: bool = False

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    @property
    def is_shape(self) -> bool:
        return self.type in SHAPE_TYPES


@dataclass(frozen=True)
class GlslFunction:
    """One GLSL helper: its name, its full source text, and the helpers it calls."""

    name: str
    source: str
    requires: tuple["GlslFunction", ...] = ()


@dataclass(frozen=True)
class Mapping:
    """A GLSL helper with its float64 twin, taking the prepared arguments ``args``."""

    glsl: GlslFunction
    reference: Callable
    args: tuple[str, ...] = ()
    # Distance operators only: whether the GLSL helper also takes the outer point,
    # ``dXxx(d, p, args...)`` rather than ``dXxx(d, args...)``.
    with_point: bool = False


@dataclass(frozen=True)
class Distinct:
    """A pair of points (two prepared vector arguments) that must differ for the shape to exist."""

    first: str
    second: str
    message: str


@dataclass(frozen=True)
class Entry:
    name: str
    dim: int
    kind: str  # "primitive", "operator" or "combinator"
    params: tuple[Param, ...]
    doc: str
    example: str
    primitive: Optional[Mapping] = None
    point: Optional[Mapping] = None
    distance: Optional[Mapping] = None
    combine: Optional[Mapping] = None
    # GLSL condition (on the operands ``a`` and ``b``) and its numpy twin: true where
    # the result's material is the first operand's.
    pick_first: tuple[str, Callable] | None = None
    # Combinators that blend materials (blend_union, ...): the weight in [0, 1] of the second
    # operand's material at the point, ``float wXxx(float a, float b, args...)``, and its numpy
    # twin. The shader mixes the two materials' properties by it instead of picking one.
    blend: Optional[Mapping] = None
    # Turns the user's (checked) arguments into the arguments of the GLSL helpers
    # and the reference, e.g. normalizing a plane's normal; works on expressions,
    # so it folds constants and keeps time-dependent values symbolic.
    prepare: Callable[[dict], dict] = lambda args: args
    # The argument names ``prepare`` adds (the analysis rules may read them).
    prepared_names: tuple[str, ...] = ()
    # Primitives: the parameters the GLSL helper subtracts from the point (or from its length)
    # before squaring (a segment's ends, a torus's major radius): sdflang.float32_range checks that
    # those squares fit in float32.
    squared_params: tuple[str, ...] = ()
    distinct: tuple[Distinct, ...] = ()
    # For operators whose GLSL is generated per use (deform): builds the point mapping.
    custom_point: Optional[Callable[[dict, str], Mapping]] = None
    # For primitives whose GLSL depends on the arguments (polygon: one helper per vertex count):
    # builds the primitive's mapping from the prepared arguments.
    custom_primitive: Optional[Callable[[dict], Mapping]] = None
    notes: str = ""
    # The analysis rules (exactness, Lipschitz, bounding box, anchor, symmetry: sdflang.rules),
    # checked when the entry is added.
    rules: Optional[R.Rules] = None

    @property
    def signature(self) -> str:
        parts = []
        for p in self.params:
            text = p.name + ("..." if p.type in VARIADIC_TYPES else "")
            if p.named_only:
                text = f"{p.name}: {p.type}"
            if not p.required and p.default is not None:
                text += f"={_format_default(p.default)}"
            elif not p.required:
                text += "=none"
            parts.append(text)
        return f"{self.name}({', '.join(parts)})"

    @property
    def shape_params(self) -> tuple[Param, ...]:
        return tuple(p for p in self.params if p.is_shape)

    @property
    def is_primitive(self) -> bool:
        return self.primitive is not None or self.custom_primitive is not None

    def primitive_mapping(self, prepared: dict) -> Mapping:
        """A primitive's mapping for a node's prepared arguments (the same for every node but polygon's)."""
        return self.custom_primitive(prepared) if self.custom_primitive is not None else self.primitive


def _format_default(value) -> str:
    if isinstance(value, float) and value.is_integer():
        return str(int(value))
    return str(value)


# --- float64 helpers for the reference implementations -------------------------------


def _length(v: np.ndarray) -> np.ndarray:
    return np.sqrt(np.sum(v * v, axis=-1))


def _dot(a: np.ndarray, b) -> np.ndarray:
    return np.sum(a * np.asarray(b, dtype=np.float64), axis=-1)


def _arr(v) -> np.ndarray:
    return np.asarray(v, dtype=np.float64)


def _clamp01(x: np.ndarray) -> np.ndarray:
    return np.clip(x, 0.0, 1.0)


def _box_distance(p: np.ndarray, half_size) -> np.ndarray:
    q = np.abs(p) - _arr(half_size)
    outside = _length(np.maximum(q, 0.0))
    inside = np.minimum(np.max(q, axis=-1), 0.0)
    return outside + inside


def _segment_distance(p: np.ndarray, a, b) -> np.ndarray:
    a, b = _arr(a), _arr(b)
    pa, ba = p - a, b - a
    h = _clamp01(_dot(pa, ba) / max(float(np.dot(ba, ba)), 1e-30))
    return _length(pa - ba * h[..., None])


def _line_distance(p: np.ndarray, a, b) -> np.ndarray:
    a, b = _arr(a), _arr(b)
    pa, ba = p - a, b - a
    h = _dot(pa, ba) / max(float(np.dot(ba, ba)), 1e-30)
    return _length(pa - ba * h[..., None])


def _rotate_pair(u: np.ndarray, v: np.ndarray, angle) -> tuple[np.ndarray, np.ndarray]:
    """The pair (u, v) turned by -angle: the point at which a shape turned by +angle is read."""
    c, s = np.cos(angle), np.sin(angle)
    return c * u + s * v, -s * u + c * v


def _with_columns(p: np.ndarray, i: int, j: int, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    q = np.array(p, dtype=np.float64, copy=True)
    q[..., i] = u
    q[..., j] = v
    return q


def _capped(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Distance from the signed pair (u, v) to the quadrant u, v <= 0: intersection of two slabs."""
    return np.minimum(np.maximum(u, v), 0.0) + np.sqrt(np.maximum(u, 0.0) ** 2 + np.maximum(v, 0.0) ** 2)


def _triangle_distance(p: np.ndarray, a, b, c) -> np.ndarray:
    a, b, c = _arr(a), _arr(b), _arr(c)
    unsigned = np.minimum(np.minimum(_segment_distance(p, a, b), _segment_distance(p, b, c)), _segment_distance(p, c, a))

    def cross(o, e, q):
        return (e[0] - o[0]) * (q[..., 1] - o[1]) - (e[1] - o[1]) * (q[..., 0] - o[0])

    c0, c1, c2 = cross(a, b, p), cross(b, c, p), cross(c, a, p)
    inside = ((c0 > 0) & (c1 > 0) & (c2 > 0)) | ((c0 < 0) & (c1 < 0) & (c2 < 0))
    return np.where(inside, -unsigned, unsigned)


# --- GLSL helpers shared between entries ------------------------------------------------

_GLSL_SEGMENT_H = GlslFunction(
    "segmentParameter",
    """// The parameter in [0, 1] of the point of segment a-b closest to p (0 when a == b).
float segmentParameter(vec3 pa, vec3 ba) {
    return clamp(dot(pa, ba) / max(dot(ba, ba), 1e-30), 0.0, 1.0);
}
float segmentParameter(vec2 pa, vec2 ba) {
    return clamp(dot(pa, ba) / max(dot(ba, ba), 1e-30), 0.0, 1.0);
}""",
)


def expression_helpers(names) -> tuple[GlslFunction, ...]:
    """The GLSL helpers that printed expressions call (:data:`sdflang.expr.EXPRESSION_HELPERS`)."""
    return tuple(GlslFunction(name, EXPRESSION_HELPERS[name]) for name in sorted(names))


def _vec_type(dim: int) -> str:
    return f"vec{dim}"


def _dims(dim: int, text: str) -> str:
    """Fill the placeholders of a dimension-generic GLSL text: ``@V`` vecN, ``@N`` N."""
    return text.replace("@V", _vec_type(dim)).replace("@N", str(dim))


# --- argument preparation ------------------------------------------------------------------


def _normalize_arg(name: str) -> Callable[[dict], dict]:
    def prepare(args: dict) -> dict:
        return {**args, name: args[name].normalized()}

    return prepare


def _each_component(value, function):
    return Vec(tuple(function(i) for i in value.items)) if isinstance(value, Vec) else function(value)


def _nonzero_factor(name: str) -> Callable[[dict], dict]:
    """Scale factors that change over time kept off 0 (:func:`sdflang.expr.nonzero`): scale reads
    its operand at p / k, and a factor through 0 (``sin(time)``) would make the field NaN there."""
    def prepare(args: dict) -> dict:
        return {**args, name: _each_component(args[name], nonzero)}

    return prepare


def _positive_semi_axes(args: dict) -> dict:
    """Ellipsoid radii that change over time as |r|, at least NONZERO_TINY: the formula divides by
    them (0 gives NaN) and multiplies by the least (a negative one turned the field inside out)."""
    def kept(value):
        return apply("max", apply("abs", value), Const(NONZERO_TINY)) if uses_time(value) else value

    return {**args, "radii": _each_component(args["radii"], kept)}


def _prepare_mirror_line(args: dict) -> dict:
    a, b = args["a"], args["b"]
    direction = (b - a).normalized()
    normal = Vec((apply("neg", direction.items[1]), direction.items[0]))
    return {**args, "normal": normal}


def _reduce_angle(args: dict) -> dict:
    """A constant angle beyond one turn, reduced to (-pi, pi] through its cos and sin: float32 GLSL
    cannot reduce 1e30 itself (its cos is then wrong), and the reference's float64 cos and sin of
    the reduced angle are those of the original. Angles within one turn are kept as written."""
    angle = args["angle"]
    if isinstance(angle, Const) and math.isfinite(angle.value) and abs(angle.value) > 2.0 * math.pi:
        return {**args, "angle": Const(math.atan2(math.sin(angle.value), math.cos(angle.value)))}
    return args


def _prepare_period(dim: int) -> Callable[[dict], dict]:
    def prepare(args: dict) -> dict:
        period = args["period"]
        if not isinstance(period, Vec):
            period = Vec.splat(period, dim)
        # A period that changes over time kept off 0: the fold divides by it.
        return {**args, "period": _each_component(period, nonzero)}

    return prepare



# --- analysis rules (sdflang.rules; documented in docs/analysis.md) ---------------------------
#
# Every entry declares its five rules (exactness, Lipschitz bound, bounding box, anchor,
# symmetry), each a rule object of sdflang.rules with a one-line reason; nothing is inferred
# from another rule's name. ``keeps_shape`` says whether multiplying an operand's distance by a
# positive factor leaves this node's shape unchanged (where the analysis may apply its local
# correction).


def _primitive_rules(bbox: R.Rule, symmetry: R.Rule, why_exact: str, exactness: R.RuleKind = R.EXACT_BY_FORMULA,
                     convex: bool = False) -> R.Rules:
    return R.Rules(
        exactness(why_exact),
        R.ONE_LIPSCHITZ("an exact distance changes by at most the distance moved"),
        bbox,
        R.NO_ANCHOR("a primitive reads no operand"),
        symmetry,
        convex=convex,
    )


def _isometry_rules(bbox: R.Rule, anchor: R.Rule, symmetry: R.Rule) -> R.Rules:
    return R.Rules(
        R.KEEP_CLASS("an isometry moves distances along with the shape"),
        R.KEEP_LIPSCHITZ("an isometry preserves lengths"),
        bbox,
        anchor,
        symmetry,
    )


_EVERY_AXIS = "the formula is unchanged when any coordinate is negated"


# --- the entries ----------------------------------------------------------------------------

ENTRIES: list[Entry] = []


def _add(*entries: Entry) -> None:
    for entry in entries:
        R.check_entry(entry)
    ENTRIES.extend(entries)


# 2D primitives

_add(
    Entry(
        "circle", 2, "primitive",
        (Param("r", NUMBER, "radius", constraint=NONNEG),),
        "A circle of radius r centred at the origin.",
        "circle(0.3)",
        rules=_primitive_rules(R.BALL_BOX("the disc of radius r"), R.SYMMETRIC_AXES(_EVERY_AXIS), "length(p) - r is the distance to the circle", convex=True),
        primitive=Mapping(
            GlslFunction("sdCircle", """// Circle of radius r at the origin. Exact.
float sdCircle(vec2 p, float r) {
    return length(p) - r;
}"""),
            lambda p, r: _length(p) - r,
            ("r",),
        ),
    ),
    Entry(
        "rect", 2, "primitive",
        (Param("half_size", SIZE2, "half the side lengths (a number for a square)", constraint=NONNEG),),
        "An axis-aligned rectangle centred at the origin.",
        "rect((0.3, 0.1))",
        rules=_primitive_rules(R.BOX_BOX("the rectangle itself"), R.SYMMETRIC_AXES("abs(p) makes it symmetric in both axes"), "the distance to the nearest edge outside, to the nearest side inside", convex=True),
        primitive=Mapping(
            GlslFunction("sdRect", """// Axis-aligned rectangle with half-size b at the origin. Exact.
float sdRect(vec2 p, vec2 b) {
    vec2 q = abs(p) - b;
    return length(max(q, 0.0)) + min(max(q.x, q.y), 0.0);
}"""),
            lambda p, half_size: _box_distance(p, half_size),
            ("half_size",),
        ),
    ),
    Entry(
        "triangle", 2, "primitive",
        (Param("a", VEC2, "first vertex"), Param("b", VEC2, "second vertex"), Param("c", VEC2, "third vertex")),
        "The triangle with vertices a, b, c (either orientation).",
        "triangle((-0.3, -0.2), (0.3, -0.2), (0, 0.3))",
        rules=_primitive_rules(R.HULL_BOX("the box around the vertices", "a", "b", "c"), R.SYMMETRIC_POINTS("symmetric in an axis where mirroring the vertices gives the same vertices", "a", "b", "c"), "the distance to the nearest edge, signed by the winding test", convex=True),
        squared_params=("a", "b", "c"),
        primitive=Mapping(
            GlslFunction("sdTriangle", """// Triangle with vertices a, b, c, either orientation. Exact.
float sdTriangle(vec2 p, vec2 a, vec2 b, vec2 c) {
    vec2 ab = b - a, bc = c - b, ca = a - c;
    vec2 pa = p - a, pb = p - b, pc = p - c;
    float dab = length(pa - ab * segmentParameter(pa, ab));
    float dbc = length(pb - bc * segmentParameter(pb, bc));
    float dca = length(pc - ca * segmentParameter(pc, ca));
    float unsigned_distance = min(min(dab, dbc), dca);
    float c0 = ab.x * pa.y - ab.y * pa.x;
    float c1 = bc.x * pb.y - bc.y * pb.x;
    float c2 = ca.x * pc.y - ca.y * pc.x;
    bool inside = (c0 > 0.0 && c1 > 0.0 && c2 > 0.0) || (c0 < 0.0 && c1 < 0.0 && c2 < 0.0);
    return inside ? -unsigned_distance : unsigned_distance;
}""", (_GLSL_SEGMENT_H,)),
            lambda p, a, b, c: _triangle_distance(p, a, b, c),
            ("a", "b", "c"),
        ),
    ),
)


def _line_and_segment(dim: int) -> list[Entry]:
    vec = VEC2 if dim == 2 else VEC3
    return [
        Entry(
            "line", dim, "primitive",
            (Param("a", vec, "a point of the line"), Param("b", vec, "another point of the line")),
            f"The infinite line through a and b ({dim}D); its distance is unsigned.",
            "line((0, 0), (1, 1))" if dim == 2 else "line((0, 0, 0), (0, 1, 0))",
            rules=_primitive_rules(R.LINE_BOX("infinite along the line's direction, the line's coordinate elsewhere"), R.SYMMETRIC_LINE("symmetric in an axis where the mirrored line is the same line"), "the length of the perpendicular from p to the line (unsigned)"),
            squared_params=("a", "b"),
            primitive=Mapping(
                GlslFunction(f"sdLine{dim}", _dims(dim, """// Infinite line through a and b (unsigned). Exact.
float sdLine@N(@V p, @V a, @V b) {
    @V pa = p - a, ba = b - a;
    return length(pa - ba * (dot(pa, ba) / max(dot(ba, ba), 1e-30)));
}""")),
                lambda p, a, b: _line_distance(p, a, b),
                ("a", "b"),
            ),
            distinct=(Distinct("a", "b", "a line needs two distinct points a and b"),),
        ),
        Entry(
            "segment", dim, "primitive",
            (Param("a", vec, "one end"), Param("b", vec, "the other end")),
            f"The segment from a to b ({dim}D); its distance is unsigned. a == b gives a point.",
            "segment((0, 0), (0.5, 0))" if dim == 2 else "segment((0, 0, 0), (0.5, 0, 0))",
            rules=_primitive_rules(R.HULL_BOX("the box around both ends", "a", "b"), R.SYMMETRIC_POINTS("symmetric in an axis where mirroring the ends gives the same ends", "a", "b"), "the distance to the closest point of the segment (unsigned)"),
            squared_params=("a", "b"),
            primitive=Mapping(
                GlslFunction(f"sdSegment{dim}", _dims(dim, """// Segment from a to b (unsigned; a point when a == b). Exact.
float sdSegment@N(@V p, @V a, @V b) {
    @V pa = p - a, ba = b - a;
    return length(pa - ba * segmentParameter(pa, ba));
}"""), (_GLSL_SEGMENT_H,)),
                lambda p, a, b: _segment_distance(p, a, b),
                ("a", "b"),
            ),
        ),
    ]


_add(*_line_and_segment(2), *_line_and_segment(3))

# 3D primitives

_add(
    Entry(
        "sphere", 3, "primitive",
        (Param("r", NUMBER, "radius", constraint=NONNEG),),
        "A sphere of radius r centred at the origin.",
        "sphere(0.2)",
        rules=_primitive_rules(R.BALL_BOX("the cube around the sphere"), R.SYMMETRIC_AXES(_EVERY_AXIS), "length(p) - r is the distance to the sphere", convex=True),
        primitive=Mapping(
            GlslFunction("sdSphere", """// Sphere of radius r at the origin. Exact.
float sdSphere(vec3 p, float r) {
    return length(p) - r;
}"""),
            lambda p, r: _length(p) - r,
            ("r",),
        ),
    ),
    Entry(
        "box", 3, "primitive",
        (Param("half_size", SIZE3, "half the side lengths (a number for a cube)", constraint=NONNEG),),
        "An axis-aligned box centred at the origin.",
        "box((0.3, 0.2, 0.1))",
        rules=_primitive_rules(R.BOX_BOX("the box itself"), R.SYMMETRIC_AXES("abs(p) makes it symmetric in every axis"), "the distance to the nearest face, edge or corner", convex=True),
        primitive=Mapping(
            GlslFunction("sdBox", """// Axis-aligned box with half-size b at the origin. Exact.
float sdBox(vec3 p, vec3 b) {
    vec3 q = abs(p) - b;
    return length(max(q, 0.0)) + min(max(q.x, max(q.y, q.z)), 0.0);
}"""),
            lambda p, half_size: _box_distance(p, half_size),
            ("half_size",),
        ),
    ),
    Entry(
        "plane", 3, "primitive",
        (
            Param("normal", VEC3, "the normal, pointing out of the solid side (normalized for you)", constraint=NONZERO),
            Param("offset", NUMBER, "signed distance of the plane from the origin along the normal", default=0.0),
        ),
        "The half-space dot(p, normal) <= offset: the plane with that normal, solid behind it.",
        "plane((0, 1, 0), -0.3)",
        rules=_primitive_rules(R.PLANE_BOX("a half-space: bounded on one side only when the normal is an axis"), R.SYMMETRIC_PLANE("symmetric in the axes the normal has no component along"), "dot(p, n) - offset with a unit normal is the signed distance to the plane", convex=True),
        primitive=Mapping(
            GlslFunction("sdPlane", """// Half-space behind the plane dot(p, n) = offset, n of unit length. Exact.
float sdPlane(vec3 p, vec3 n, float offset) {
    return dot(p, n) - offset;
}"""),
            lambda p, normal, offset: _dot(p, normal) - offset,
            ("normal", "offset"),
        ),
        prepare=_normalize_arg("normal"),
    ),
    Entry(
        "capsule", 3, "primitive",
        (Param("a", VEC3, "one end of the axis"), Param("b", VEC3, "the other end"), Param("r", NUMBER, "radius", constraint=NONNEG)),
        "The segment a-b inflated by r: a cylinder with hemispherical caps.",
        "capsule((0, -0.2, 0), (0, 0.2, 0), 0.1)",
        rules=_primitive_rules(R.HULL_BOX("the box around both ends grown by r", "a", "b", "r"), R.SYMMETRIC_POINTS("symmetric in an axis where mirroring the ends gives the same ends", "a", "b"), "the distance to the axis segment minus r", convex=True),
        squared_params=("a", "b"),
        primitive=Mapping(
            GlslFunction("sdCapsule", """// Capsule: the segment a-b inflated by r. Exact.
float sdCapsule(vec3 p, vec3 a, vec3 b, float r) {
    vec3 pa = p - a, ba = b - a;
    return length(pa - ba * segmentParameter(pa, ba)) - r;
}""", (_GLSL_SEGMENT_H,)),
            lambda p, a, b, r: _segment_distance(p, a, b) - r,
            ("a", "b", "r"),
        ),
    ),
    Entry(
        "torus", 3, "primitive",
        (Param("major", NUMBER, "radius of the ring's centre circle", constraint=NONNEG),
         Param("minor", NUMBER, "radius of the tube", constraint=NONNEG)),
        "A torus in the XZ plane around the Y axis.",
        "torus(0.3, 0.05)",
        rules=_primitive_rules(R.TORUS_BOX("radius major + minor around Y, height minor"), R.SYMMETRIC_AXES("a function of |p.xz| and |p.y|, symmetric in every axis"), "exact when minor <= major (checked): the distance to the tube's centre circle minus minor; for minor > major exact outside, a bound inside (the tube reaches past the axis)", R.EXACT_TORUS),
        squared_params=("major",),
        primitive=Mapping(
            GlslFunction("sdTorus", """// Torus in the XZ plane: ring radius major, tube radius minor.
// Exact for minor <= major; for minor > major exact outside, a bound inside.
float sdTorus(vec3 p, float major, float minor) {
    return length(vec2(length(p.xz) - major, p.y)) - minor;
}"""),
            lambda p, major, minor: np.sqrt((np.sqrt(p[..., 0] ** 2 + p[..., 2] ** 2) - major) ** 2 + p[..., 1] ** 2) - minor,
            ("major", "minor"),
        ),
    ),
    Entry(
        "cylinder", 3, "primitive",
        (Param("r", NUMBER, "radius", constraint=NONNEG),),
        "An infinite cylinder of radius r along the Y axis.",
        "cylinder(0.1)",
        rules=_primitive_rules(R.CYLINDER_BOX("radius r around Y, infinite along Y"), R.SYMMETRIC_AXES("a function of |p.xz|, symmetric in every axis"), "the distance to the axis minus r", convex=True),
        primitive=Mapping(
            GlslFunction("sdCylinder", """// Infinite cylinder of radius r along Y. Exact.
float sdCylinder(vec3 p, float r) {
    return length(p.xz) - r;
}"""),
            lambda p, r: np.sqrt(p[..., 0] ** 2 + p[..., 2] ** 2) - r,
            ("r",),
        ),
    ),
    Entry(
        "cylinder", 3, "primitive",
        (Param("r", NUMBER, "radius", constraint=NONNEG),
         Param("half_height", NUMBER, "half its length along Y", constraint=NONNEG)),
        "A capped cylinder of radius r along Y, from -half_height to half_height.",
        "cylinder(0.1, 0.3)",
        rules=_primitive_rules(R.CAPPED_CYLINDER_BOX("radius r around Y, height half_height"), R.SYMMETRIC_AXES("a function of |p.xz| and |p.y|, symmetric in every axis"), "the exact distance to a disc of radius r times a segment of half-length h", convex=True),
        primitive=Mapping(
            GlslFunction("sdCappedCylinder", """// Cylinder of radius r along Y, capped at y = -h and y = h. Exact.
float sdCappedCylinder(vec3 p, float r, float h) {
    vec2 q = abs(vec2(length(p.xz), p.y)) - vec2(r, h);
    return length(max(q, 0.0)) + min(max(q.x, q.y), 0.0);
}"""),
            lambda p, r, half_height: _box_distance(
                np.stack([np.sqrt(p[..., 0] ** 2 + p[..., 2] ** 2), p[..., 1]], axis=-1), (r, half_height)
            ),
            ("r", "half_height"),
        ),
    ),
)

# Isometries and scale


def _isometries(dim: int) -> list[Entry]:
    vec, shape = (VEC2, SHAPE2) if dim == 2 else (VEC3, SHAPE3)
    entries = [
        Entry(
            "translate", dim, "operator",
            (Param("s", shape, "the shape"), Param("v", vec, "the offset")),
            "The shape moved by v.",
            "translate(circle(0.3), (0.4, 0.15))" if dim == 2 else "translate(sphere(0.2), (0, 0.2, 0))",
            rules=_isometry_rules(R.TRANSLATE_BOX("the operand's box moved by v"), R.TRANSLATE_ANCHOR("the region moved back by v"), R.TRANSLATE_SYMMETRY("the operand's symmetric axes along which v is 0")),
            point=Mapping(
                GlslFunction(f"pTranslate{dim}", _dims(dim, """// Translation by t: the operand is read at p - t. An isometry.
@V pTranslate@N(@V p, @V t) {
    return p - t;
}""")),
                lambda p, v: p - _arr(v),
                ("v",),
            ),
        ),
        Entry(
            "mirror", dim, "operator",
            (Param("s", shape, "the shape"), Param("normal", vec, "normal of the mirror line/plane through the origin", constraint=NONZERO)),
            "The shape reflected across the line (2D) or plane (3D) through the origin with that normal.",
            "mirror(circle(0.1), (1, 0))" if dim == 2 else "mirror(sphere(0.1), (1, 0, 0))",
            rules=_isometry_rules(R.MIRROR_BOX("the operand's box reflected (interval arithmetic)"), R.MIRROR_ANCHOR("the region reflected (interval arithmetic)"), R.MIRROR_SYMMETRY("the operand's symmetric axes that the reflection keeps or maps onto themselves")),
            point=Mapping(
                GlslFunction(f"pMirror{dim}", _dims(dim, """// Reflection across the line/plane through the origin with unit normal n. An isometry.
@V pMirror@N(@V p, @V n) {
    return p - 2.0 * dot(p, n) * n;
}""")),
                lambda p, normal: p - 2.0 * _dot(p, normal)[..., None] * _arr(normal),
                ("normal",),
            ),
            prepare=_normalize_arg("normal"),
        ),
        Entry(
            "scale", dim, "operator",
            (Param("s", shape, "the shape"), Param("k", NUMBER, "the scale factor (negative also mirrors through the origin)", constraint=NONZERO)),
            "The shape scaled uniformly by k, with the distance correction f(p/k)*|k|.",
            "scale(circle(0.1), 2)" if dim == 2 else "scale(sphere(0.1), 2)",
            rules=R.Rules(
                R.KEEP_CLASS("f(p/k)*|k|: distances scale exactly with the shape"),
                R.KEEP_LIPSCHITZ("a uniform scale multiplies lengths and distances by the same |k|"),
                R.SCALE_BOX("the operand's box times k"),
                R.SCALE_ANCHOR("the region divided by k"),
                R.KEEP_SYMMETRY("p/k negates p_i's image when p_i is negated: the operand's symmetric axes"),
            ),
            point=Mapping(
                GlslFunction(f"pScale{dim}", _dims(dim, """// Uniform scale by k: the operand is read at p / k; that distance is off by the factor |k|,
// which dScale restores (exact where the operand is).
@V pScale@N(@V p, float k) {
    return p / k;
}""")),
                lambda p, k: p / k,
                ("k",),
            ),
            distance=Mapping(
                GlslFunction("dScale", """// Distance correction of a uniform scale: distances grow by |k|. Keeps exactness.
float dScale(float d, float k) {
    return d * abs(k);
}"""),
                lambda d, p, k: d * abs(k),
                ("k",),
            ),
            prepare=_nonzero_factor("k"),
        ),
        Entry(
            "repeat", dim, "operator",
            (Param("s", shape, "the shape, best inside one cell around the origin"),
             Param("period", SIZE2 if dim == 2 else SIZE3, "the cell size (a number, or one per axis)", constraint=POSITIVE)),
            "Infinite repetition of the shape on a grid of cells of the given size.",
            "repeat(circle(0.1), 0.5)" if dim == 2 else "repeat(sphere(0.1), 0.5)",
            rules=R.Rules(
                R.REPEAT_CLASS("exact copies only if the shape fits its cell and is mirror-symmetric in it (its declared symmetry); else a neighbouring copy can be nearer than the folded one"),
                R.REPEAT_LIPSCHITZ("1 (the operand's) for a symmetric shape inside its cell; (c/2 + e)/(c/2 - e) for an asymmetric one with extent e from the cell centre; unbounded if it leaves its cell"),
                R.REPEAT_BOX("infinite: the copies fill space"),
                R.REPEAT_ANCHOR("the cell around the origin: every point is folded into it"),
                R.KEEP_SYMMETRY("folding into a cell centred at the origin keeps the operand's symmetric axes"),
            ),
            point=Mapping(
                GlslFunction(f"pRepeat{dim}", _dims(dim, """// Infinite repetition with cell size c: the point folded into the cell around the origin.
// Exact when the operand is exact, inside its cell and symmetric about the cell's mid-planes;
// otherwise a neighbour cell's copy can be nearer than the own one: an overestimate.
@V pRepeat@N(@V p, @V c) {
    return p - c * round(p / c);
}""")),
                lambda p, period: p - _arr(period) * np.round(p / _arr(period)),
                ("period",),
            ),
            prepare=_prepare_period(dim),
        ),
    ]
    return entries


_add(*_isometries(2), *_isometries(3))

_add(
    Entry(
        "rotate", 2, "operator",
        (Param("s", SHAPE2, "the shape"), Param("angle", NUMBER, "angle in radians, counter-clockwise", angle=True)),
        "The 2D shape rotated counter-clockwise by angle about the origin.",
        "rotate(rect(0.3), pi/4)",
        rules=_isometry_rules(R.ROTATE_BOX("the operand's box turned by the angle (interval arithmetic)", 0, 1), R.ROTATE_ANCHOR("the region turned back by the angle", 0, 1), R.ROTATE_SYMMETRY("for a multiple of a quarter turn (judged by its cos and sin) the operand's axes, swapped for odd turns", 0, 1)),
        prepare=_reduce_angle,
        point=Mapping(
            GlslFunction("pRotate", """// Counter-clockwise rotation by a: the operand is read at R(-a) p. An isometry.
vec2 pRotate(vec2 p, float a) {
    float c = cos(a), s = sin(a);
    return vec2(c * p.x + s * p.y, -s * p.x + c * p.y);
}"""),
            lambda p, angle: np.stack(_rotate_pair(p[..., 0], p[..., 1], angle), axis=-1),
            ("angle",),
        ),
    ),
    Entry(
        "mirror", 2, "operator",
        (Param("s", SHAPE2, "the shape"), Param("a", VEC2, "a point of the mirror line"), Param("b", VEC2, "another point of the mirror line")),
        "The 2D shape reflected across the line through a and b.",
        "mirror(circle(0.1), (0, 0.5), (1, 0.5))",
        rules=_isometry_rules(R.MIRROR_LINE_BOX("the operand's box reflected across the line (interval arithmetic)"), R.MIRROR_LINE_ANCHOR("the region reflected across the line"), R.MIRROR_LINE_SYMMETRY("the operand's symmetric axes that the reflection keeps")),
        point=Mapping(
            GlslFunction("pMirrorLine", """// Reflection across the line through a with unit normal n. An isometry.
vec2 pMirrorLine(vec2 p, vec2 a, vec2 n) {
    vec2 q = p - a;
    return p - 2.0 * dot(q, n) * n;
}"""),
            lambda p, a, normal: p - 2.0 * _dot(p - _arr(a), normal)[..., None] * _arr(normal),
            ("a", "normal"),
        ),
        prepare=_prepare_mirror_line,
        prepared_names=("normal",),
        distinct=(Distinct("a", "b", "a mirror line needs two distinct points a and b"),),
    ),
)


def _rotation(name: str, i: int, j: int) -> Entry:
    axes = "xyz"
    first, second = axes[i].upper(), axes[j].upper()
    u, v = f"p.{axes[i]}", f"p.{axes[j]}"
    components = {i: f"c * {u} + s * {v}", j: f"-s * {u} + c * {v}"}
    others = [k for k in range(3) if k not in (i, j)][0]
    components[others] = f"p.{axes[others]}"
    body = ", ".join(components[k] for k in range(3))
    return Entry(
        name, 3, "operator",
        (Param("s", SHAPE3, "the shape"), Param("angle", NUMBER, f"angle in radians, from +{first} towards +{second}", angle=True)),
        f"The shape rotated by angle in the {first}{second} plane, from +{first} towards +{second}.",
        f"{name}(box(0.3), pi/4)",
        rules=_isometry_rules(R.ROTATE_BOX("the operand's box turned by the angle (interval arithmetic)", i, j), R.ROTATE_ANCHOR("the region turned back by the angle", i, j), R.ROTATE_SYMMETRY("for a multiple of a quarter turn (judged by its cos and sin) the operand's axes, swapped for odd turns", i, j)),
        prepare=_reduce_angle,
        point=Mapping(
            GlslFunction(f"p{name[0].upper()}{name[1:]}", f"""// Rotation in the {first}{second} plane by a, from +{first} towards +{second}: the operand is read at R(-a) p. An isometry.
vec3 p{name[0].upper()}{name[1:]}(vec3 p, float a) {{
    float c = cos(a), s = sin(a);
    return vec3({body});
}}"""),
            lambda p, angle, i=i, j=j: _with_columns(p, i, j, *_rotate_pair(p[..., i], p[..., j], angle)),
            ("angle",),
        ),
    )


_add(_rotation("rotXY", 0, 1), _rotation("rotYZ", 1, 2), _rotation("rotXZ", 0, 2))

# Combinators


def _combinators(dim: int) -> list[Entry]:
    shapes = SHAPES2 if dim == 2 else SHAPES3
    example_shapes = "circle(0.3), translate(circle(0.2), (0.3, 0))" if dim == 2 else "sphere(0.3), translate(box(0.2), (0.3, 0, 0))"
    smooth_k = Param("k", NUMBER, "the blend radius", default=0.1, constraint=POSITIVE, named_only=True)
    return [
        Entry(
            "union", dim, "combinator",
            (Param("shapes", shapes, "the shapes"),),
            "Everything inside any of the shapes: min of the distances.",
            f"union({example_shapes})",
            rules=R.Rules(
                R.UNION_CLASS("exact outside (the nearest operand is the nearest surface); inside, min ignores the other operands' overlap: a bound"),
                R.LARGEST_LIPSCHITZ("min of L-Lipschitz functions is L-Lipschitz, L the largest"),
                R.UNION_BOX("the box around the operands' boxes"),
                R.SAME_ANCHOR("the operands are read where the union is"),
                R.COMMON_SYMMETRY("the axes every operand is symmetric in"),
            ),
            combine=Mapping(
                GlslFunction("opUnion", """// Union: min of the distances. Exact outside, a bound inside.
float opUnion(float a, float b) {
    return min(a, b);
}"""),
                lambda a, b: np.minimum(a, b),
            ),
            pick_first=("{a} <= {b}", lambda a, b: a <= b),
        ),
        Entry(
            "intersect", dim, "combinator",
            (Param("shapes", shapes, "the shapes"),),
            "What is inside all of the shapes: max of the distances.",
            f"intersect({example_shapes})",
            rules=R.Rules(
                R.INTERSECT_CLASS("exact inside (every surface is farther than the nearest one); outside, max can miss corners: a bound"),
                R.LARGEST_LIPSCHITZ("max of L-Lipschitz functions is L-Lipschitz, L the largest"),
                R.INTERSECT_BOX("the common part of the operands' boxes"),
                R.SAME_ANCHOR("the operands are read where the intersection is"),
                R.COMMON_SYMMETRY("the axes every operand is symmetric in"),
            ),
            combine=Mapping(
                GlslFunction("opIntersect", """// Intersection: max of the distances. Exact inside, a bound outside.
float opIntersect(float a, float b) {
    return max(a, b);
}"""),
                lambda a, b: np.maximum(a, b),
            ),
            pick_first=("{a} >= {b}", lambda a, b: a >= b),
        ),
        Entry(
            "subtract", dim, "combinator",
            (Param("shapes", shapes, "the shape to cut from, then the shapes cut away", minimum_count=2),),
            "The first shape minus the others: max(a, -b).",
            f"subtract({example_shapes})",
            rules=R.Rules(
                R.SUBTRACT_CLASS("intersect with the inverted cutters: bound outside, exact inside only where the cutters are exact outside"),
                R.LARGEST_LIPSCHITZ("max(a, -b) is L-Lipschitz when a and b are, L the largest"),
                R.SUBTRACT_BOX("within the first shape's box"),
                R.SAME_ANCHOR("the operands are read where the difference is"),
                R.COMMON_SYMMETRY("the axes every operand is symmetric in"),
            ),
            combine=Mapping(
                GlslFunction("opSubtract", """// Subtraction a minus b: max(a, -b). A bound.
float opSubtract(float a, float b) {
    return max(a, -b);
}"""),
                lambda a, b: np.maximum(a, -b),
            ),
            pick_first=("{a} >= -{b}", lambda a, b: a >= -b),
        ),
        Entry(
            "smooth_union", dim, "combinator",
            (Param("shapes", shapes, "the shapes"), smooth_k),
            "Union with a smooth fillet of radius k (polynomial smooth min); each point takes one operand's material (blend_union mixes them).",
            f"smooth_union({example_shapes}, k: 0.1)",
            rules=R.Rules(
                R.SMOOTH_CLASS("the fillet moves the surface: at best a bound on both sides"),
                R.LARGEST_LIPSCHITZ("the blend's partial derivatives are >= 0 and sum to 1: L is the operands' largest"),
                R.SMOOTH_UNION_BOX("the operands' boxes grown by (n-1)*k/4, the most the blend lowers min"),
                R.SAME_ANCHOR("the operands are read where the blend is, and in its blend zone"),
                R.COMMON_SYMMETRY("the axes every operand is symmetric in"),
                keeps_shape=False,
            ),
            combine=Mapping(
                GlslFunction("opSmoothUnion", """// Smooth union with blend radius k (quadratic polynomial smooth min). A bound.
float opSmoothUnion(float a, float b, float k) {
    float h = max(k - abs(a - b), 0.0) / max(k, 1e-30);  // k -> 0 (animated): the sharp union, not 0/0
    return min(a, b) - h * h * k * 0.25;
}"""),
                lambda a, b, k: np.minimum(a, b) - (np.maximum(k - np.abs(a - b), 0.0) / max(k, 1e-30)) ** 2 * k * 0.25,
                ("k",),
            ),
            pick_first=("{a} <= {b}", lambda a, b: a <= b),
        ),
        Entry(
            "smooth_intersect", dim, "combinator",
            (Param("shapes", shapes, "the shapes"), smooth_k),
            "Intersection with a smooth edge of radius k (polynomial smooth max); each point takes one operand's material (blend_intersect mixes them).",
            f"smooth_intersect({example_shapes}, k: 0.1)",
            rules=R.Rules(
                R.SMOOTH_CLASS("the rounded edge moves the surface: at best a bound on both sides"),
                R.LARGEST_LIPSCHITZ("the blend's partial derivatives are >= 0 and sum to 1: L is the operands' largest"),
                R.SMOOTH_INTERSECT_BOX("within the common part of the operands' boxes (the blend only raises max)"),
                R.SAME_ANCHOR("the operands are read where the blend is, and in its blend zone"),
                R.COMMON_SYMMETRY("the axes every operand is symmetric in"),
                keeps_shape=False,
            ),
            combine=Mapping(
                GlslFunction("opSmoothIntersect", """// Smooth intersection with blend radius k (quadratic polynomial smooth max). A bound.
float opSmoothIntersect(float a, float b, float k) {
    float h = max(k - abs(a - b), 0.0) / max(k, 1e-30);  // k -> 0 (animated): the sharp intersection
    return max(a, b) + h * h * k * 0.25;
}"""),
                lambda a, b, k: np.maximum(a, b) + (np.maximum(k - np.abs(a - b), 0.0) / max(k, 1e-30)) ** 2 * k * 0.25,
                ("k",),
            ),
            pick_first=("{a} >= {b}", lambda a, b: a >= b),
        ),
        Entry(
            "smooth_subtract", dim, "combinator",
            (Param("shapes", shapes, "the shape to cut from, then the shapes cut away", minimum_count=2), smooth_k),
            "The first shape minus the others with a smooth edge of radius k; each point takes one operand's material (blend_subtract mixes them).",
            f"smooth_subtract({example_shapes}, k: 0.1)",
            rules=R.Rules(
                R.SMOOTH_CLASS("the rounded edge moves the surface: at best a bound on both sides"),
                R.LARGEST_LIPSCHITZ("the blend's partial derivatives are >= 0 and sum to 1: L is the operands' largest"),
                R.SMOOTH_SUBTRACT_BOX("within the first shape's box (the blend only raises max)"),
                R.SAME_ANCHOR("the operands are read where the blend is, and in its blend zone"),
                R.COMMON_SYMMETRY("the axes every operand is symmetric in"),
                keeps_shape=False,
            ),
            combine=Mapping(
                GlslFunction("opSmoothSubtract", """// Smooth subtraction a minus b with blend radius k: smooth max of a and -b. A bound.
float opSmoothSubtract(float a, float b, float k) {
    float h = max(k - abs(a + b), 0.0) / max(k, 1e-30);  // k -> 0 (animated): the sharp subtraction
    return max(a, -b) + h * h * k * 0.25;
}"""),
                lambda a, b, k: np.maximum(a, -b) + (np.maximum(k - np.abs(a + b), 0.0) / max(k, 1e-30)) ** 2 * k * 0.25,
                ("k",),
            ),
            pick_first=("{a} >= -{b}", lambda a, b: a >= -b),
        ),
    ]


# The smooth min of the catalogue, min(a, b) - k h^2 / 4 with h = max(k - |a - b|, 0) / k, is the
# classical mix(a, b, w) - k w (1 - w) with w = clamp(0.5 + 0.5 (a - b) / k, 0, 1): expand both for
# |a - b| < k; outside, w is 0 or 1 and both are min(a, b). That w is also the blend's partial
# derivative in b (1 - w the one in a): b's share of the blend at the point, and the weight of b's
# material. Smooth max(a, b) = -smin(-a, -b) and the smooth subtraction smax(a, -b) = -smin(-a, b)
# give their weights by the same substitution.
_BLEND_WEIGHTS = {
    "smooth_union": ("wSmoothUnion", "the smooth union of a and b", "(a - b)",
                     lambda a, b, k: _clamp01(0.5 + 0.5 * (a - b) / max(k, 1e-30))),
    "smooth_intersect": ("wSmoothIntersect", "the smooth intersection of a and b", "(b - a)",
                         lambda a, b, k: _clamp01(0.5 + 0.5 * (b - a) / max(k, 1e-30))),
    "smooth_subtract": ("wSmoothSubtract", "the smooth subtraction a minus b (b's material on the cut)", "-(a + b)",
                        lambda a, b, k: _clamp01(0.5 - 0.5 * (a + b) / max(k, 1e-30))),
}


_BLEND_EXAMPLES = {
    2: "{name}(circle(0.3) @ id 1, translate(circle(0.2), (0.3, 0)) @ id 2, k: 0.1)",
    3: "{name}(sphere(0.3) @ id 1, translate(box(0.2), (0.3, 0, 0)) @ id 2, k: 0.1)",
}


def _blending(smooth: Entry) -> Entry:
    """``blend_union`` (...) from ``smooth_union`` (...): the same field, materials mixed by the blend's weight."""
    function, what, difference, reference = _BLEND_WEIGHTS[smooth.name]
    name = smooth.name.replace("smooth_", "blend_")
    weight = GlslFunction(function, f"""// The weight in [0, 1] of b's material in {what} with blend radius k: the
// smooth min's mix factor w (min(a, b) - k h^2 / 4 = mix(a, b, w) - k w (1 - w)), 0 or 1 beyond the blend.
float {function}(float a, float b, float k) {{
    return clamp(0.5 + 0.5 * {difference} / max(k, 1e-30), 0.0, 1.0);
}}""")
    return replace(
        smooth, name=name,
        doc=f"The field of {smooth.name}, with the operands' materials mixed across the blend by its weight: the "
            "colour runs smoothly through the blend instead of switching at the seam.",
        example=_BLEND_EXAMPLES[smooth.dim].format(name=name),
        blend=Mapping(weight, reference, ("k",)),
    )


def _blending_combinators(dim: int) -> list[Entry]:
    smooth = [entry for entry in _combinators(dim) if entry.name in _BLEND_WEIGHTS]
    return [_blending(entry) for entry in smooth]


_add(*_combinators(2), *_combinators(3), *_blending_combinators(2), *_blending_combinators(3))

# Distance operators


_GLSL_INFLATE = GlslFunction("dInflate", """// Inflation by r: the surface moves out by r (in for r < 0). Where the operand is exact:
// for r >= 0 exact outside (and inside a convex operand), a bound inside; for r < 0 exact
// inside, a bound outside.
float dInflate(float d, float r) {
    return d - r;
}""")


def _distance_operators(dim: int) -> list[Entry]:
    shape = SHAPE2 if dim == 2 else SHAPE3
    base = "circle(0.2)" if dim == 2 else "sphere(0.2)"
    return [
        Entry(
            "invert", dim, "operator",
            (Param("s", shape, "the shape"),),
            "Inside and outside swapped: -f (the thesis's inversion).",
            f"invert({base})",
            rules=R.Rules(
                R.INVERT_CLASS("-f: the surface stays, inside and outside swap their classes"),
                R.KEEP_LIPSCHITZ("|-f(a) - -f(b)| = |f(a) - f(b)|"),
                R.INVERT_BOX("infinite: the outside becomes the solid"),
                R.SAME_ANCHOR("the operand is read at the same points"),
                R.KEEP_SYMMETRY("-f has the operand's symmetric axes"),
            ),
            distance=Mapping(
                GlslFunction("dInvert", """// Inversion: inside and outside swap. Exact where the operand is.
float dInvert(float d) {
    return -d;
}"""),
                lambda d, p: -d,
            ),
        ),
        Entry(
            "inflate", dim, "operator",
            (Param("s", shape, "the shape"), Param("r", NUMBER, "how far the surface moves out (negative: in)")),
            "The shape grown by r with rounded edges: f - r.",
            f"inflate({'rect(0.2)' if dim == 2 else 'box(0.2)'}, 0.05)",
            rules=R.Rules(
                R.INFLATE_CLASS("f - r: exact on the side the surface moves away from (outside for r > 0); a bound on the other side"),
                R.KEEP_LIPSCHITZ("subtracting a constant keeps the Lipschitz constant"),
                R.INFLATE_BOX("the operand's box at level r"),
                R.SAME_ANCHOR("the operand is read at the same points, at its level r"),
                R.KEEP_SYMMETRY("f - r has the operand's symmetric axes"),
                keeps_shape=False,
            ),
            distance=Mapping(
                _GLSL_INFLATE,
                lambda d, p, r: d - r,
                ("r",),
            ),
        ),
        Entry(
            "onion", dim, "operator",
            (Param("s", shape, "the shape"), Param("thickness", NUMBER, "half the thickness of the shell", constraint=NONNEG)),
            "A shell of the given half-thickness around the shape's surface: |f| - thickness.",
            f"onion({base}, 0.01)",
            rules=R.Rules(
                R.ONION_CLASS("|f| - t: exact outside the shell where the operand is exact on both sides; a bound inside the shell"),
                R.KEEP_LIPSCHITZ("|f| - t has the operand's Lipschitz constant"),
                R.ONION_BOX("the operand's box at level t"),
                R.SAME_ANCHOR("the operand is read at the same points, within t of its surface"),
                R.KEEP_SYMMETRY("|f| - t has the operand's symmetric axes"),
                keeps_shape=False,
            ),
            distance=Mapping(
                GlslFunction("dOnion", """// Onion: a shell of half-thickness t around the surface. Exact outside where the operand is exact.
float dOnion(float d, float t) {
    return abs(d) - t;
}"""),
                lambda d, p, thickness: np.abs(d) - thickness,
                ("thickness",),
            ),
        ),
    ]


_add(*_distance_operators(2), *_distance_operators(3))

# 2D -> 3D operators and twist

_add(
    Entry(
        "revolve", 3, "operator",
        (Param("s", SHAPE2, "the 2D profile, in (distance from the Y axis, height)"),
         Param("offset", NUMBER, "distance of the profile's origin from the axis", default=0.0)),
        "The 2D shape revolved around the Y axis: f2((length(p.xz) - offset, p.y)).",
        "revolve(circle(0.05), 0.3)",
        rules=R.Rules(
            R.REVOLVE_CLASS("(|p.xz| - offset, y) maps the distance in 3D to the distance in the profile's half-plane; profile parts past the axis (u < -offset) don't exist in 3D, so there it is only a bound"),
            R.KEEP_LIPSCHITZ("the map (|p.xz| - offset, y) is 1-Lipschitz"),
            R.REVOLVE_BOX("radius u_max + offset around Y, the profile's height"),
            R.REVOLVE_ANCHOR("the region in (distance from the axis - offset, height)"),
            R.REVOLVE_SYMMETRY("symmetric in X and Z (a function of |p.xz|), and in Y where the profile is"),
        ),
        point=Mapping(
            GlslFunction("pRevolve", """// Revolution around Y: the 2D operand is read at (distance from the axis - offset, height).
// Exact where the operand is, if the profile lies where u >= -offset (on the axis's positive
// side) or is symmetric about u = -offset; a part of the profile beyond the axis is not revolved.
vec2 pRevolve(vec3 p, float offset) {
    return vec2(length(p.xz) - offset, p.y);
}"""),
            lambda p, offset: np.stack([np.sqrt(p[..., 0] ** 2 + p[..., 2] ** 2) - offset, p[..., 1]], axis=-1),
            ("offset",),
        ),
    ),
    Entry(
        "extrude", 3, "operator",
        (Param("s", SHAPE2, "the 2D shape, in the XY plane"),),
        "The 2D shape extruded infinitely along Z.",
        "extrude(circle(0.1))",
        rules=R.Rules(
            R.KEEP_CLASS("the distance to an infinite extrusion is the 2D distance of p.xy"),
            R.KEEP_LIPSCHITZ("the projection to p.xy is 1-Lipschitz"),
            R.EXTRUDE_BOX("the profile's box in XY, infinite along Z"),
            R.EXTRUDE_ANCHOR("the region's XY part"),
            R.EXTRUDE_SYMMETRY("symmetric in Z (|z| or none), and in X, Y where the profile is"),
        ),
        point=Mapping(
            GlslFunction("pExtrude", """// Extrusion along Z: the 2D operand is read at p.xy. Exact where the operand is (the finite extrusion adds dExtrude).
vec2 pExtrude(vec3 p) {
    return p.xy;
}"""),
            lambda p: p[..., :2],
        ),
    ),
    Entry(
        "extrude", 3, "operator",
        (Param("s", SHAPE2, "the 2D shape, in the XY plane"), Param("half_height", NUMBER, "half the depth along Z", constraint=NONNEG)),
        "The 2D shape extruded along Z from -half_height to half_height.",
        "extrude(rect((0.2, 0.05)), 0.1)",
        rules=R.Rules(
            R.KEEP_CLASS("the 2D distance and |z| - h are orthogonal: their capped combination is the exact distance to the product shape"),
            R.KEEP_LIPSCHITZ("the capped combination is 1-Lipschitz in (d, |z| - h)"),
            R.EXTRUDE_BOX("the profile's box in XY, half_height along Z", "half_height"),
            R.EXTRUDE_ANCHOR("the region's XY part"),
            R.EXTRUDE_SYMMETRY("symmetric in Z (|z| or none), and in X, Y where the profile is"),
        ),
        point=Mapping(
            GlslFunction("pExtrude", """// Extrusion along Z: the 2D operand is read at p.xy. Exact where the operand is (the finite extrusion adds dExtrude).
vec2 pExtrude(vec3 p) {
    return p.xy;
}"""),
            lambda p: p[..., :2],
        ),
        distance=Mapping(
            GlslFunction("dExtrude", """// Finite extrusion: caps the 2D distance d at |z| = h. Exact where the operand is.
float dExtrude(float d, vec3 p, float h) {
    vec2 w = vec2(d, abs(p.z) - h);
    return min(max(w.x, w.y), 0.0) + length(max(w, 0.0));
}"""),
            lambda d, p, half_height: _capped(d, np.abs(p[..., 2]) - half_height),
            ("half_height",),
            with_point=True,
        ),
    ),
    Entry(
        "twist", 3, "operator",
        (Param("s", SHAPE3, "the shape"), Param("k", NUMBER, "turn rate in radians per unit of height")),
        "The shape twisted about Y: the cross-section at height y turned by k*y from +X towards +Z.",
        "twist(box(0.2), 10)",
        rules=R.Rules(
            R.TWIST_CLASS("the untwisting map is not an isometry: distances can be overestimated"),
            R.TWIST_LIPSCHITZ("the untwisting map's Jacobian is a shear of size k*R (R: the surface's largest distance from the Y axis); its largest singular value is (kR + sqrt(4 + (kR)^2))/2"),
            R.TWIST_BOX("turning about Y keeps the distance from the axis: radius R, the operand's heights"),
            R.TWIST_ANCHOR("turning about Y keeps the radius: the region's radius and heights"),
            R.NO_SYMMETRY("the turn by k*y breaks the mirror symmetries (not tracked)"),
            local=R.TWIST_LOCAL("at distance rho from the Y axis the Jacobian's shear is k*rho: sigma(k*rho) in every direction, sqrt(1 + (s c)^2 + 2 s c sqrt(1 - c^2)) along a unit direction v (s = k*rho, c = |v_y|), with rho <= min(rho(p) + |d|, max(rho(p), R)) on the way to the surface"),
        ),
        point=Mapping(
            GlslFunction("pTwist", """// Twist about Y: the section at height y is turned by k*y from +X towards +Z.
// Not an isometry: distances can be overestimated (see the analysis).
vec3 pTwist(vec3 p, float k) {
    float a = k * p.y;
    float c = cos(a), s = sin(a);
    return vec3(c * p.x + s * p.z, p.y, -s * p.x + c * p.z);
}"""),
            lambda p, k: _with_columns(p, 0, 2, *_rotate_pair(p[..., 0], p[..., 2], k * p[..., 1])),
            ("k",),
        ),
    ),
)


def _deform_point(dim: int) -> Callable[[dict, str], Mapping]:
    from .expr import vec_glsl

    def build(args: dict, name: str) -> Mapping:
        mapping: Vec = args["map"]
        vec = _vec_type(dim)
        needs: set = set()
        source = f"""// Deformation: the operand is read at the user's map of the point. Not exact in general.
{vec} {name}({vec} p) {{
    return {vec_glsl(mapping, point="p", needs=needs)};
}}"""
        def reference(p: np.ndarray, time: float = 0.0) -> np.ndarray:
            components = mapping.evaluate(time, p)
            return np.stack([np.broadcast_to(np.asarray(c, dtype=np.float64), p.shape[:-1]) for c in components], axis=-1)

        return Mapping(GlslFunction(name, source, expression_helpers(needs)), reference)

    return build


def _deforms() -> list[Entry]:
    return [
        Entry(
            "deform", dim, "operator",
            (Param("s", SHAPE2 if dim == 2 else SHAPE3, "the shape"),
             Param("map", MAP2 if dim == 2 else MAP3, "a vector expression in the point's coordinates " + ("x, y" if dim == 2 else "x, y, z"))),
            "The shape read at an arbitrary warp of the point, given as an expression in its coordinates.",
            "deform(circle(0.1), (x * cos(y * pi), y * sin(y * pi)))" if dim == 2 else "deform(sphere(0.2), (x, y + 0.1 * sin(10 * x), z))",
            rules=R.Rules(
                R.DEFORM_CLASS("an arbitrary map: a bound where its Jacobian's norm is <= 1, an overestimate elsewhere"),
                R.DEFORM_LIPSCHITZ("L_s * sup ||J_g||: symbolic derivatives of the map bounded by interval arithmetic cell by cell over the region where the surface can be (spectral norm of |J|)"),
                R.DEFORM_BOX("the cells (branch and bound) whose image under the map meets the operand's box"),
                R.DEFORM_ANCHOR("the image of the region under the map (interval arithmetic)"),
                R.NO_SYMMETRY("an arbitrary map: no symmetry is known"),
            ),
            custom_point=_deform_point(dim),
        )
        for dim in (2, 3)
    ]


_add(*_deforms())


# --- Quilez-style 2D primitives (issue 17; float64 references in sdflang.formulas) -------------

_GLSL_SEGMENT_DISTANCE = GlslFunction(
    "segmentDistance2",
    """// Distance from p to the segment a-b (a point when a == b). Exact.
float segmentDistance2(vec2 p, vec2 a, vec2 b) {
    vec2 pa = p - a, ba = b - a;
    return length(pa - ba * segmentParameter(pa, ba));
}""",
    (_GLSL_SEGMENT_H,),
)

_GLSL_REGULAR_POLYGON = GlslFunction("sdRegularPolygon", """// Regular n-gon of circumradius r, a vertex on +Y. Exact: folded into the chamber between a
// vertex ray and the next edge's midpoint ray (angle phi from the midpoint ray), the half edge
// is u = r cos(pi/n), 0 <= v <= r sin(pi/n) in (u, v) = |p| (cos phi, sin phi).
float sdRegularPolygon(vec2 p, float r, float n) {
    float sector = 6.283185307 / n;
    float theta = atan(p.x, p.y);
    float phi = 3.141592654 / n - abs(theta - sector * round(theta / sector));
    float len = length(p);
    float du = len * cos(phi) - r * cos(3.141592654 / n);
    float dv = max(len * sin(phi) - r * sin(3.141592654 / n), 0.0);
    return length(vec2(du, dv)) * sign(du);
}""")

_GLSL_TRAPEZOID = GlslFunction("sdTrapezoid", """// Trapezoid with half-width r1 at y = -h and r2 at y = h. Exact: for x >= 0 the nearest of the
// bottom half edge, the slanted side and the top half edge; inside below the top, above the
// bottom and on the axis side of the slanted side.
float sdTrapezoid(vec2 p, float r1, float r2, float h) {
    vec2 q = vec2(abs(p.x), p.y);
    float d = min(min(segmentDistance2(q, vec2(0.0, -h), vec2(r1, -h)),
                      segmentDistance2(q, vec2(r1, -h), vec2(r2, h))),
                  segmentDistance2(q, vec2(r2, h), vec2(0.0, h)));
    float cross = (r2 - r1) * (q.y + h) - 2.0 * h * (q.x - r1);
    return (abs(q.y) < h && cross > 0.0) ? -d : d;
}""", (_GLSL_SEGMENT_DISTANCE,))

_GLSL_ARC_CURVE = GlslFunction("arcCurveDistance", """// Unsigned distance to the arc of radius r within angle a of +Y (a clamped to [0, pi]). Exact:
// within the arc's angle the nearest point is radial, beyond it the nearer end.
float arcCurveDistance(vec2 p, float r, float a) {
    a = clamp(a, 0.0, 3.141592654);
    p.x = abs(p.x);
    vec2 end = r * vec2(sin(a), cos(a));
    return atan(p.x, p.y) < a ? abs(length(p) - r) : length(p - end);
}""")


_GLSL_PIE = GlslFunction("sdPie", """// Sector of the disc of radius r within angle a of +Y. Exact: for x >= 0 the nearest of the
// radius to the end r (sin a, cos a) and the arc; inside where |p| < r and the angle is below a.
float sdPie(vec2 p, float r, float a) {
    a = clamp(a, 0.0, 3.141592654);
    p.x = abs(p.x);
    float d = min(segmentDistance2(p, vec2(0.0), r * vec2(sin(a), cos(a))), arcCurveDistance(p, r, a));
    return (length(p) < r && atan(p.x, p.y) < a) ? -d : d;
}""", (_GLSL_SEGMENT_DISTANCE, _GLSL_ARC_CURVE))

_GLSL_RHOMBUS = GlslFunction("sdRhombus", """// Rhombus with vertices (+-b.x, 0), (0, +-b.y). Exact: in the first quadrant the distance to
// the edge (b.x, 0)-(0, b.y), inside where b.y x + b.x y < b.x b.y.
float sdRhombus(vec2 p, vec2 b) {
    vec2 q = abs(p);
    float d = segmentDistance2(q, vec2(b.x, 0.0), vec2(0.0, b.y));
    return b.y * q.x + b.x * q.y < b.x * b.y ? -d : d;
}""", (_GLSL_SEGMENT_DISTANCE,))

def _pointed_symmetry_reason(what: str) -> str:
    return f"{what}: symmetric in X (a function of |x|)"


_add(
    Entry(
        "ellipse", 2, "primitive",
        (Param("radii", SIZE2, "the semi-axes along X and Y (a number for a circle)", constraint=POSITIVE),),
        "An axis-aligned ellipse centred at the origin.",
        "ellipse((0.4, 0.2))",
        rules=_primitive_rules(
            R.FORMULA_BOX("the rectangle of the semi-axes", ("radii",), lambda c, r: ((-r[0] - c, -r[1] - c), (r[0] + c, r[1] + c))),
            R.SYMMETRIC_AXES(_EVERY_AXIS),
            "the distance to the closest point of the curve, found by bisection on its angle parameter", convex=True),
        primitive=Mapping(
            GlslFunction("sdEllipse", """// Ellipse with semi-axes r. Exact (to float precision): in the first quadrant the closest
// point e(t) = (r.x cos t, r.y sin t) is where g(t) = (p - e) . e'(t) changes from + to - on
// [0, pi/2] (g(0) = r.y y >= 0, g(pi/2) = -r.x x <= 0), found by bisection.
float sdEllipse(vec2 p, vec2 r) {
    p = abs(p);
    float lo = 0.0, hi = 1.570796327;
    for (int i = 0; i < 24; i++) {
        float t = 0.5 * (lo + hi);
        float c = cos(t), s = sin(t);
        float g = (r.x * r.x - r.y * r.y) * s * c - r.x * p.x * s + r.y * p.y * c;
        if (g > 0.0) lo = t; else hi = t;
    }
    float t = 0.5 * (lo + hi);
    float d = length(p - r * vec2(cos(t), sin(t)));
    vec2 w = p * r.yx;
    return dot(w, w) < r.x * r.x * r.y * r.y ? -d : d;
}"""),
            lambda p, radii: F.ellipse(p, radii),
            ("radii",),
        ),
    ),
    Entry(
        "rounded_rect", 2, "primitive",
        (Param("half_size", SIZE2, "half the side lengths (a number for a square)", constraint=NONNEG),
         Param("r", NUMBER, "the corner radius (at most the smaller half side)", constraint=NONNEG)),
        "An axis-aligned rectangle with rounded corners, centred at the origin.",
        "rounded_rect((0.4, 0.2), 0.08)",
        rules=_primitive_rules(R.BOX_BOX("the rectangle itself"), R.SYMMETRIC_AXES("abs(p) makes it symmetric in both axes"),
                               "the rectangle of half-size b - r inflated by r: a convex shape, exact on both sides", convex=True),
        primitive=Mapping(
            GlslFunction("sdRoundedRect", """// Rectangle of half-size b with corners rounded by r (clamped to the smaller half side).
// Exact: the rectangle of half-size b - r inflated by r.
float sdRoundedRect(vec2 p, vec2 b, float r) {
    r = min(max(r, 0.0), min(b.x, b.y));
    vec2 q = abs(p) - b + r;
    return length(max(q, 0.0)) + min(max(q.x, q.y), 0.0) - r;
}"""),
            lambda p, half_size, r: F.rounded_rect(p, half_size, r),
            ("half_size", "r"),
        ),
    ),
    Entry(
        "regular_polygon", 2, "primitive",
        (Param("r", NUMBER, "circumradius (centre to a vertex)", constraint=NONNEG),
         Param("n", NUMBER, "the number of sides, a whole number >= 3", constraint=WHOLE3)),
        "A regular polygon with n sides and circumradius r, a vertex pointing along +Y.",
        "regular_polygon(0.3, 5)",
        rules=_primitive_rules(R.BALL_BOX("the disc of the circumradius"), R.SYMMETRIC_AXES(_pointed_symmetry_reason("mirror-symmetric about the Y axis through a vertex"), 0),
                               "the distance to the half edge of its chamber of the dihedral fold", convex=True),
        primitive=Mapping(_GLSL_REGULAR_POLYGON, lambda p, r, n: F.regular_polygon(p, r, n), ("r", "n")),
    ),
    Entry(
        "equilateral_triangle", 2, "primitive",
        (Param("r", NUMBER, "circumradius (centre to a vertex)", constraint=NONNEG),),
        "An equilateral triangle centred at the origin with circumradius r, a vertex pointing along +Y.",
        "equilateral_triangle(0.3)",
        rules=_primitive_rules(R.BALL_BOX("the disc of the circumradius"), R.SYMMETRIC_AXES(_pointed_symmetry_reason("mirror-symmetric about the Y axis through a vertex"), 0),
                               "the regular polygon with 3 sides", convex=True),
        primitive=Mapping(
            GlslFunction("sdEquilateralTriangle", """// Equilateral triangle of circumradius r, a vertex on +Y: the regular 3-gon. Exact.
float sdEquilateralTriangle(vec2 p, float r) {
    return sdRegularPolygon(p, r, 3.0);
}""", (_GLSL_REGULAR_POLYGON,)),
            lambda p, r: F.regular_polygon(p, r, 3.0),
            ("r",),
        ),
    ),
    Entry(
        "isosceles_triangle", 2, "primitive",
        (Param("half_base", NUMBER, "half the base's length", constraint=NONNEG),
         Param("height", NUMBER, "the height of the apex above the base", constraint=NONNEG)),
        "An isosceles triangle with its base from (-half_base, 0) to (half_base, 0) and its apex at (0, height).",
        "isosceles_triangle(0.2, 0.5)",
        rules=_primitive_rules(
            R.FORMULA_BOX("the base's width, from the base up to the apex", ("half_base", "height"), lambda c, w, h: ((-w - c, -c), (w + c, h + c))),
            R.SYMMETRIC_AXES(_pointed_symmetry_reason("mirror-symmetric about the Y axis"), 0),
            "a trapezoid with a top of width 0: the nearest of its edges, signed by the inside test", convex=True),
        primitive=Mapping(
            GlslFunction("sdIsoscelesTriangle", """// Isosceles triangle, base (-w, 0)-(w, 0), apex (0, h): the trapezoid (w, 0) of half-height
// h/2 moved up by h/2. Exact.
float sdIsoscelesTriangle(vec2 p, float w, float h) {
    return sdTrapezoid(p - vec2(0.0, 0.5 * h), w, 0.0, 0.5 * h);
}""", (_GLSL_TRAPEZOID,)),
            lambda p, half_base, height: F.isosceles_triangle(p, half_base, height),
            ("half_base", "height"),
        ),
    ),
    Entry(
        "trapezoid", 2, "primitive",
        (Param("r1", NUMBER, "half the width at the bottom (y = -half_height)", constraint=NONNEG),
         Param("r2", NUMBER, "half the width at the top (y = half_height)", constraint=NONNEG),
         Param("half_height", NUMBER, "half the height", constraint=NONNEG)),
        "An isosceles trapezoid centred at the origin, with horizontal bottom and top edges.",
        "trapezoid(0.3, 0.15, 0.2)",
        rules=_primitive_rules(
            R.FORMULA_BOX("the wider edge's width, the height", ("r1", "r2", "half_height"),
                          lambda c, r1, r2, h: ((-max(r1, r2) - c, -h - c), (max(r1, r2) + c, h + c))),
            R.SYMMETRIC_AXES(_pointed_symmetry_reason("mirror-symmetric about the Y axis"), 0),
            "the nearest of its edges, signed by the inside test", convex=True),
        primitive=Mapping(_GLSL_TRAPEZOID, lambda p, r1, r2, half_height: F.trapezoid(p, r1, r2, half_height), ("r1", "r2", "half_height")),
    ),
    Entry(
        "rhombus", 2, "primitive",
        (Param("half_diagonals", SIZE2, "half the diagonals along X and Y", constraint=NONNEG),),
        "A rhombus centred at the origin with its vertices on the axes.",
        "rhombus((0.4, 0.2))",
        rules=_primitive_rules(R.FORMULA_BOX("the rectangle of the half diagonals", ("half_diagonals",),
                                             lambda c, b: ((-b[0] - c, -b[1] - c), (b[0] + c, b[1] + c))),
                               R.SYMMETRIC_AXES("abs(p) makes it symmetric in both axes"),
                               "in the first quadrant the distance to its one edge, signed by the side of that edge", convex=True),
        primitive=Mapping(
            _GLSL_RHOMBUS,
            lambda p, half_diagonals: F.rhombus(p, half_diagonals),
            ("half_diagonals",),
        ),
    ),
    Entry(
        "star", 2, "primitive",
        (Param("r", NUMBER, "the radius of the points", constraint=POSITIVE),
         Param("n", NUMBER, "the number of points, a whole number >= 3", constraint=WHOLE3),
         Param("inner", NUMBER, "the radius of the notches between the points", constraint=POSITIVE)),
        "A star with n points at radius r and notches at radius inner, a point along +Y.",
        "star(0.4, 5, 0.18)",
        rules=_primitive_rules(R.FORMULA_BOX("the disc of the larger radius", ("r", "inner"), lambda c, r, ri: ((-max(r, ri) - c,) * 2, (max(r, ri) + c,) * 2)),
                               R.SYMMETRIC_AXES(_pointed_symmetry_reason("mirror-symmetric about the Y axis through a point"), 0),
                               "the distance to the edge of its chamber of the dihedral fold, signed by that edge's side"),
        primitive=Mapping(
            GlslFunction("sdStar", """// Star with n points at radius r, notches at radius ri. Exact: folded into the chamber [0, pi/n]
// from a point's ray, the boundary is the segment from (0, r) to ri (sin(pi/n), cos(pi/n)),
// the origin's side of it inside.
float sdStar(vec2 p, float r, float n, float ri) {
    float sector = 6.283185307 / n;
    float theta = atan(p.x, p.y);
    float folded = abs(theta - sector * round(theta / sector));
    vec2 q = length(p) * vec2(sin(folded), cos(folded));
    vec2 a = vec2(0.0, r);
    vec2 b = ri * vec2(sin(3.141592654 / n), cos(3.141592654 / n));
    float d = segmentDistance2(q, a, b);
    vec2 ab = b - a, qa = q - a;
    return ab.x * qa.y - ab.y * qa.x < 0.0 ? -d : d;
}""", (_GLSL_SEGMENT_DISTANCE,)),
            lambda p, r, n, inner: F.star(p, r, n, inner),
            ("r", "n", "inner"),
        ),
    ),
    Entry(
        "pie", 2, "primitive",
        (Param("r", NUMBER, "radius", constraint=NONNEG),
         Param("angle", NUMBER, "half the opening angle about +Y, in radians (0 to pi)")),
        "A sector of the disc of radius r: the part within angle of +Y.",
        "pie(0.4, 0.8)",
        rules=_primitive_rules(R.BALL_BOX("the disc of radius r"), R.SYMMETRIC_AXES(_pointed_symmetry_reason("mirror-symmetric about the Y axis"), 0),
                               "the nearest of its two radii and its arc, signed by the inside test"),
        primitive=Mapping(
            _GLSL_PIE,
            lambda p, r, angle: F.pie(p, r, angle),
            ("r", "angle"),
        ),
    ),
    Entry(
        "arc", 2, "primitive",
        (Param("r", NUMBER, "radius of the arc's centre line", constraint=NONNEG),
         Param("angle", NUMBER, "half the arc's angle about +Y, in radians (0 to pi)"),
         Param("thickness", NUMBER, "half the arc's width", constraint=NONNEG)),
        "An arc of the circle of radius r within angle of +Y, of half-width thickness, with round ends.",
        "arc(0.3, 2.0, 0.04)",
        rules=_primitive_rules(R.FORMULA_BOX("the disc of radius r + thickness", ("r", "thickness"), lambda c, r, t: ((-r - t - c,) * 2, (r + t + c,) * 2)),
                               R.SYMMETRIC_AXES(_pointed_symmetry_reason("mirror-symmetric about the Y axis"), 0),
                               "the distance to the arc minus the thickness: exact outside; inside while the thickness is at most the arc's reach (r, or r sin(angle) past a half turn), else a bound",
                               lambda why: R.ARC_CLASS(why, "r", "angle", "thickness")),
        primitive=Mapping(
            GlslFunction("sdArc", """// Arc of radius r within angle a of +Y, half-width t, round ends: the distance to the arc minus t.
// Exact outside; inside exact while t <= the arc's reach (r, r sin a for pi/2 < a < pi), else a bound.
float sdArc(vec2 p, float r, float a, float t) {
    return arcCurveDistance(p, r, a) - t;
}""", (_GLSL_ARC_CURVE,)),
            lambda p, r, angle, thickness: F.arc(p, r, angle, thickness),
            ("r", "angle", "thickness"),
        ),
    ),
    Entry(
        "vesica", 2, "primitive",
        (Param("r", NUMBER, "radius of the two discs", constraint=NONNEG),
         Param("d", NUMBER, "distance of each disc's centre from the origin along X", constraint=NONNEG)),
        "The lens where the discs of radius r centred at (-d, 0) and (d, 0) overlap (tips on the Y axis).",
        "vesica(0.4, 0.25)",
        rules=_primitive_rules(R.FORMULA_BOX("the lens's width and its tips", ("r", "d"),
                                             lambda c, r, d: ((-max(r - d, 0.0) - c, -r - c), (max(r - d, 0.0) + c, r + c))),
                               R.SYMMETRIC_AXES(_EVERY_AXIS),
                               "in the first quadrant the distance to one circle's arc, or to the tip beyond it", convex=True),
        primitive=Mapping(
            GlslFunction("sdVesica", """// Lens of the discs of radius r centred at (+-d, 0). Exact: in the first quadrant the boundary
// is the arc of the disc centred at c = (-d, 0) up to the tip (0, h), h = sqrt(r^2 - d^2);
// points beyond the ray c -> tip are nearest to the tip. d >= r: only the origin is left.
float sdVesica(vec2 p, float r, float d) {
    p = abs(p);
    float h2 = r * r - d * d;
    if (h2 <= 0.0) return length(p);
    float h = sqrt(h2);
    return d * p.y - h * (p.x + d) > 0.0 ? length(p - vec2(0.0, h)) : length(p + vec2(d, 0.0)) - r;
}"""),
            lambda p, r, d: F.vesica(p, r, d),
            ("r", "d"),
        ),
    ),
    Entry(
        "bezier", 2, "primitive",
        (Param("a", VEC2, "the start"), Param("b", VEC2, "the control point"), Param("c", VEC2, "the end")),
        "The quadratic Bezier curve from a to c pulled towards b; its distance is unsigned.",
        "bezier((-0.4, -0.2), (0, 0.5), (0.4, -0.2))",
        rules=_primitive_rules(R.HULL_BOX("the box around the control points (the curve lies in their convex hull)", "a", "b", "c"),
                               R.SYMMETRIC_CURVE("symmetric in an axis where mirroring keeps b and swaps or keeps the ends"),
                               "the nearest of the cubic's roots (closed form, polished by Newton steps) and the ends"),
        squared_params=("a", "b", "c"),
        primitive=Mapping(
            GlslFunction("sdBezier", """// Quadratic Bezier curve from a via b to c (unsigned). Exact (to float precision): with u = b - a,
// w = a - 2b + c, e = a - p, the closest t solves t^3 w.w + 3t^2 u.w + t (2u.u + e.w) + e.u = 0:
// Cardano's one real root or the cosine formula's three, each polished by two Newton steps,
// and the ends. A straight curve (w = 0) is the segment a-c.
float bezierDistanceAt(float t, vec2 e, vec2 u, vec2 w) {
    t = clamp(t, 0.0, 1.0);
    for (int i = 0; i < 2; i++) {
        vec2 point = e + 2.0 * t * u + t * t * w;
        vec2 slope = u + t * w;
        float derivative = 2.0 * dot(slope, slope) + dot(point, w);
        if (derivative > 0.0) t = clamp(t - dot(point, slope) / derivative, 0.0, 1.0);
    }
    return length(e + 2.0 * t * u + t * t * w);
}
float sdBezier(vec2 p, vec2 a, vec2 b, vec2 c) {
    vec2 u = b - a, w = a - 2.0 * b + c, e = a - p;
    float ww = dot(w, w);
    if (ww <= 1e-10 * max(dot(u, u), 1e-30)) return segmentDistance2(p, a, c);
    float kx = dot(u, w) / ww;
    float ky = (2.0 * dot(u, u) + dot(e, w)) / (3.0 * ww);
    float kz = dot(e, u) / ww;
    float p3 = ky - kx * kx;
    float q2 = 0.5 * (kx * (2.0 * kx * kx - 3.0 * ky) + kz);
    float disc = q2 * q2 + p3 * p3 * p3;
    float best = min(bezierDistanceAt(0.0, e, u, w), bezierDistanceAt(1.0, e, u, w));
    if (disc >= 0.0) {
        float x = -q2 - (q2 >= 0.0 ? sqrt(disc) : -sqrt(disc));
        float s = sign(x) * pow(abs(x), 1.0 / 3.0);
        float t = (s != 0.0 ? s - p3 / s : 0.0) - kx;
        return min(best, bezierDistanceAt(t, e, u, w));
    }
    float m = sqrt(max(-p3, 0.0));
    float phi = acos(clamp(-q2 / max(m * m * m, 1e-30), -1.0, 1.0)) / 3.0;
    for (int k = 0; k < 3; k++) {
        best = min(best, bezierDistanceAt(2.0 * m * cos(phi - float(k) * 2.094395102) - kx, e, u, w));
    }
    return best;
}""", (_GLSL_SEGMENT_DISTANCE,)),
            lambda p, a, b, c: F.bezier(p, a, b, c),
            ("a", "b", "c"),
        ),
    ),
)


# --- Quilez-style 3D primitives (issue 17; float64 references in sdflang.formulas) -------------

_GLSL_SEGMENT_DISTANCE3 = GlslFunction(
    "segmentDistance3",
    """// Distance from p to the segment a-b (a point when a == b). Exact.
float segmentDistance3(vec3 p, vec3 a, vec3 b) {
    vec3 pa = p - a, ba = b - a;
    return length(pa - ba * segmentParameter(pa, ba));
}""",
    (_GLSL_SEGMENT_H,),
)

_GLSL_TRIANGLE3 = GlslFunction("triangleDistance3", """// Unsigned distance to the triangle a, b, c in 3D. Exact: the plane's distance where the point's
// projection lies on the inner side of all three edges, else the nearest edge's.
float triangleDistance3(vec3 p, vec3 a, vec3 b, vec3 c) {
    vec3 n = cross(b - a, a - c);
    float edges = min(min(segmentDistance3(p, a, b), segmentDistance3(p, b, c)), segmentDistance3(p, c, a));
    float nn = dot(n, n);
    if (nn == 0.0) return edges;
    float s1 = dot(p - a, cross(b - a, n)), s2 = dot(p - b, cross(c - b, n)), s3 = dot(p - c, cross(a - c, n));
    bool inside = min(min(s1, s2), s3) >= 0.0 || max(max(s1, s2), s3) <= 0.0;
    return inside ? abs(dot(p - a, n)) / sqrt(nn) : edges;
}""", (_GLSL_SEGMENT_DISTANCE3,))

_GLSL_CAPPED = GlslFunction("cappedPair", """// Distance to the quadrant u, v <= 0 from the signed pair (u, v): the exact distance to the
// product of two shapes whose exact distances are u and v (orthogonal directions).
float cappedPair(float u, float v) {
    return min(max(u, v), 0.0) + length(max(vec2(u, v), 0.0));
}""")


_GLSL_CAPPED_CONE = GlslFunction("sdCappedCone", """// Capped cone about Y: radius r1 at y = -h, r2 at y = h. Exact: the trapezoid profile revolved.
float sdCappedCone(vec3 p, float r1, float r2, float h) {
    return sdTrapezoid(vec2(length(p.xz), p.y), r1, r2, h);
}""", (_GLSL_TRAPEZOID,))


def _box3(function: Callable[..., tuple]) -> Callable:
    """A FORMULA_BOX function from per-axis (lo, hi) extents without c, grown by c."""
    def box(c, *values):
        lo, top = function(*values)
        return tuple(v - c for v in lo), tuple(v + c for v in top)
    return box


_add(
    Entry(
        "ellipsoid", 3, "primitive",
        (Param("radii", SIZE3, "the semi-axes along X, Y and Z (a number for a sphere)", constraint=POSITIVE),),
        "An axis-aligned ellipsoid centred at the origin (a bound, not an exact distance).",
        "ellipsoid((0.4, 0.2, 0.3))",
        rules=_primitive_rules(
            R.FORMULA_BOX("f <= c is the ellipsoid of radii r (1 + c / min r)", ("radii",),
                          lambda c, r: (tuple(-v * (1.0 + c / min(r)) for v in r), tuple(v * (1.0 + c / min(r)) for v in r))),
            R.SYMMETRIC_AXES(_EVERY_AXIS),
            "(|p / r| - 1) min(r): |p / r| is 1/min(r)-Lipschitz and 1 on the surface, so this never exceeds the distance; exact only for a sphere",
            R.BOUND_BY_FORMULA, convex=True),
        primitive=Mapping(
            GlslFunction("sdEllipsoid", """// Ellipsoid with semi-axes r. A bound: |p / r| is 1/min(r)-Lipschitz and 1 on the surface, so
// (|p / r| - 1) min(r) never exceeds the distance on either side (exact for a sphere).
float sdEllipsoid(vec3 p, vec3 r) {
    return (length(p / r) - 1.0) * min(r.x, min(r.y, r.z));
}"""),
            lambda p, radii: F.ellipsoid(p, radii),
            ("radii",),
        ),
        prepare=_positive_semi_axes,
    ),
    Entry(
        "octahedron", 3, "primitive",
        (Param("r", NUMBER, "the distance from the centre to each vertex", constraint=NONNEG),),
        "The regular octahedron |x| + |y| + |z| <= r.",
        "octahedron(0.4)",
        rules=_primitive_rules(R.BALL_BOX("the cube through its vertices"), R.SYMMETRIC_AXES(_EVERY_AXIS),
                               "in the first octant the distance to its one face, signed by x + y + z - r", convex=True),
        primitive=Mapping(
            GlslFunction("sdOctahedron", """// Octahedron |x| + |y| + |z| <= r. Exact: in the first octant the distance to the face with
// vertices r e_x, r e_y, r e_z, signed by x + y + z - r.
float sdOctahedron(vec3 p, float r) {
    vec3 q = abs(p);
    float d = triangleDistance3(q, vec3(r, 0.0, 0.0), vec3(0.0, r, 0.0), vec3(0.0, 0.0, r));
    return q.x + q.y + q.z - r < 0.0 ? -d : d;
}""", (_GLSL_TRIANGLE3,)),
            lambda p, r: F.octahedron(p, r),
            ("r",),
        ),
    ),
    Entry(
        "rounded_box", 3, "primitive",
        (Param("half_size", SIZE3, "half the side lengths (a number for a cube)", constraint=NONNEG),
         Param("r", NUMBER, "the edge radius (at most the smallest half side)", constraint=NONNEG)),
        "An axis-aligned box with rounded edges and corners, centred at the origin.",
        "rounded_box((0.3, 0.2, 0.25), 0.05)",
        rules=_primitive_rules(R.BOX_BOX("the box itself"), R.SYMMETRIC_AXES("abs(p) makes it symmetric in every axis"),
                               "the box of half-size b - r inflated by r: a convex shape, exact on both sides", convex=True),
        primitive=Mapping(
            GlslFunction("sdRoundedBox", """// Box of half-size b with edges rounded by r (clamped to the smallest half side).
// Exact: the box of half-size b - r inflated by r.
float sdRoundedBox(vec3 p, vec3 b, float r) {
    r = min(max(r, 0.0), min(b.x, min(b.y, b.z)));
    vec3 q = abs(p) - b + r;
    return length(max(q, 0.0)) + min(max(q.x, max(q.y, q.z)), 0.0) - r;
}"""),
            lambda p, half_size, r: F.rounded_box(p, half_size, r),
            ("half_size", "r"),
        ),
    ),
    Entry(
        "box_frame", 3, "primitive",
        (Param("half_size", SIZE3, "half the side lengths of the box whose edges it is", constraint=NONNEG),
         Param("thickness", NUMBER, "half the side of the bars' square section", constraint=NONNEG)),
        "The 12 edges of a box as square bars: a wireframe box.",
        "box_frame((0.3, 0.25, 0.2), 0.03)",
        rules=_primitive_rules(R.BOX_BOX("the box itself"), R.SYMMETRIC_AXES("abs(p) makes it symmetric in every axis"),
                               "the union (min) of the three bars at the first octant's corner: exact outside, a bound inside where bars overlap",
                               R.EXACT_OUTSIDE),
        primitive=Mapping(
            GlslFunction("sdBoxFrame", """// The 12 edge bars (square section of half-side e, clamped to the smallest half side) of the
// box of half-size b. Exact outside, a bound inside: in the first octant the union of the three
// bars at the corner b (the other nine are their mirror images).
float sdBoxFrame(vec3 p, vec3 b, float e) {
    e = min(max(e, 0.0), min(b.x, min(b.y, b.z)));
    vec3 q = abs(p);
    vec3 x = abs(q - vec3(0.0, b.y - e, b.z - e)) - vec3(b.x, e, e);
    vec3 y = abs(q - vec3(b.x - e, 0.0, b.z - e)) - vec3(e, b.y, e);
    vec3 z = abs(q - vec3(b.x - e, b.y - e, 0.0)) - vec3(e, e, b.z);
    float dx = length(max(x, 0.0)) + min(max(x.x, max(x.y, x.z)), 0.0);
    float dy = length(max(y, 0.0)) + min(max(y.x, max(y.y, y.z)), 0.0);
    float dz = length(max(z, 0.0)) + min(max(z.x, max(z.y, z.z)), 0.0);
    return min(dx, min(dy, dz));
}"""),
            lambda p, half_size, thickness: F.box_frame(p, half_size, thickness),
            ("half_size", "thickness"),
        ),
    ),
    Entry(
        "capped_cone", 3, "primitive",
        (Param("r1", NUMBER, "radius at the bottom (y = -half_height)", constraint=NONNEG),
         Param("r2", NUMBER, "radius at the top (y = half_height)", constraint=NONNEG),
         Param("half_height", NUMBER, "half its height along Y", constraint=NONNEG)),
        "A cone cut flat at both ends: radius r1 at y = -half_height, r2 at y = half_height.",
        "capped_cone(0.3, 0.1, 0.25)",
        rules=_primitive_rules(
            R.FORMULA_BOX("the larger radius around Y, the height", ("r1", "r2", "half_height"),
                          _box3(lambda r1, r2, h: ((-max(r1, r2), -h, -max(r1, r2)), (max(r1, r2), h, max(r1, r2))))),
            R.SYMMETRIC_AXES("a function of |p.xz| and y: symmetric in X and Z", 0, 2),
            "the trapezoid profile revolved about Y (a profile symmetric about the axis): its 2D distance is the 3D one", convex=True),
        primitive=Mapping(
            _GLSL_CAPPED_CONE,
            lambda p, r1, r2, half_height: F.capped_cone(p, r1, r2, half_height),
            ("r1", "r2", "half_height"),
        ),
    ),
    Entry(
        "cone", 3, "primitive",
        (Param("r", NUMBER, "radius of the base", constraint=NONNEG),
         Param("height", NUMBER, "height of the apex above the base", constraint=NONNEG)),
        "A cone about Y standing on its base: the base disc of radius r at y = 0, the apex at (0, height, 0).",
        "cone(0.3, 0.5)",
        rules=_primitive_rules(
            R.FORMULA_BOX("radius r around Y, from the base up to the apex", ("r", "height"),
                          _box3(lambda r, h: ((-r, 0.0, -r), (r, h, r)))),
            R.SYMMETRIC_AXES("a function of |p.xz| and y: symmetric in X and Z", 0, 2),
            "the triangle profile revolved about Y (a profile symmetric about the axis)", convex=True),
        primitive=Mapping(
            GlslFunction("sdCone", """// Cone about Y: base disc of radius r at y = 0, apex (0, h, 0). Exact: the capped cone (r, 0) of
// half-height h/2 moved up by h/2.
float sdCone(vec3 p, float r, float h) {
    return sdCappedCone(p - vec3(0.0, 0.5 * h, 0.0), r, 0.0, 0.5 * h);
}""", (_GLSL_CAPPED_CONE,)),
            lambda p, r, height: F.cone(p, r, height),
            ("r", "height"),
        ),
    ),
    Entry(
        "round_cone", 3, "primitive",
        (Param("r1", NUMBER, "radius of the ball at the origin", constraint=NONNEG),
         Param("r2", NUMBER, "radius of the ball at (0, height, 0)", constraint=NONNEG),
         Param("height", NUMBER, "distance between the two balls' centres along Y", constraint=NONNEG)),
        "The convex hull of two balls on the Y axis: a cone with rounded ends.",
        "round_cone(0.2, 0.08, 0.4)",
        rules=_primitive_rules(
            R.FORMULA_BOX("the larger ball's radius around Y, from the lower ball's bottom to the upper ball's top", ("r1", "r2", "height"),
                          _box3(lambda r1, r2, h: ((-max(r1, r2), min(-r1, h - r2), -max(r1, r2)), (max(r1, r2), max(r1, h + r2), max(r1, r2))))),
            R.SYMMETRIC_AXES("a function of |p.xz| and y: symmetric in X and Z", 0, 2),
            "the convex hull's profile: the nearest of the lower ball, the tangent line and the upper ball, by the normal lines at the tangent points", convex=True),
        primitive=Mapping(
            GlslFunction("sdRoundCone", """// Convex hull of the balls r1 at the origin and r2 at (0, h, 0). Exact: in (rho, y) the outer
// tangent's unit normal is n = (sqrt(1 - s^2), s), s = (r1 - r2) / h; below the lower ball's normal
// line the lower ball is nearest, above the upper one's the upper ball, between the tangent.
float sdRoundCone(vec3 p, float r1, float r2, float h) {
    vec2 q = vec2(length(p.xz), p.y);
    float first = length(q) - r1;
    float second = length(q - vec2(0.0, h)) - r2;
    if (h <= abs(r1 - r2)) return min(first, second);
    float s = (r1 - r2) / h;
    float c = sqrt(1.0 - s * s);
    float along = -s * q.x + c * q.y;
    if (along < 0.0) return first;
    if (along > h * c) return second;
    return c * q.x + s * q.y - r1;
}"""),
            lambda p, r1, r2, height: F.round_cone(p, r1, r2, height),
            ("r1", "r2", "height"),
        ),
    ),
    Entry(
        "hex_prism", 3, "primitive",
        (Param("r", NUMBER, "circumradius of the hexagon (in XY, a vertex on +Y)", constraint=NONNEG),
         Param("half_height", NUMBER, "half its length along Z", constraint=NONNEG)),
        "A hexagonal prism: the regular hexagon in XY extruded along Z.",
        "hex_prism(0.3, 0.2)",
        rules=_primitive_rules(
            R.FORMULA_BOX("the hexagon's disc, the length", ("r", "half_height"), _box3(lambda r, h: ((-r, -r, -h), (r, r, h)))),
            R.SYMMETRIC_AXES("a hexagon with a vertex on +Y is symmetric in X and Y; |z| in Z"),
            "the exact hexagon and the slab |z| <= h are orthogonal: their capped pair is exact", convex=True),
        primitive=Mapping(
            GlslFunction("sdHexPrism", """// Hexagonal prism: the regular hexagon of circumradius r in XY (vertex on +Y), |z| <= h. Exact.
float sdHexPrism(vec3 p, float r, float h) {
    return cappedPair(sdRegularPolygon(p.xy, r, 6.0), abs(p.z) - h);
}""", (_GLSL_REGULAR_POLYGON, _GLSL_CAPPED)),
            lambda p, r, half_height: F.prism(p, r, 6.0, half_height),
            ("r", "half_height"),
        ),
    ),
    Entry(
        "tri_prism", 3, "primitive",
        (Param("r", NUMBER, "circumradius of the triangle (in XY, a vertex on +Y)", constraint=NONNEG),
         Param("half_height", NUMBER, "half its length along Z", constraint=NONNEG)),
        "A triangular prism: the equilateral triangle in XY extruded along Z.",
        "tri_prism(0.3, 0.2)",
        rules=_primitive_rules(
            R.FORMULA_BOX("the triangle's disc, the length", ("r", "half_height"), _box3(lambda r, h: ((-r, -r, -h), (r, r, h)))),
            R.SYMMETRIC_AXES("symmetric in X (a vertex on +Y) and in Z", 0, 2),
            "the exact triangle and the slab |z| <= h are orthogonal: their capped pair is exact", convex=True),
        primitive=Mapping(
            GlslFunction("sdTriPrism", """// Triangular prism: the equilateral triangle of circumradius r in XY (vertex on +Y), |z| <= h. Exact.
float sdTriPrism(vec3 p, float r, float h) {
    return cappedPair(sdRegularPolygon(p.xy, r, 3.0), abs(p.z) - h);
}""", (_GLSL_REGULAR_POLYGON, _GLSL_CAPPED)),
            lambda p, r, half_height: F.prism(p, r, 3.0, half_height),
            ("r", "half_height"),
        ),
    ),
    Entry(
        "capped_torus", 3, "primitive",
        (Param("major", NUMBER, "radius of the ring's centre circle (in XZ)", constraint=NONNEG),
         Param("minor", NUMBER, "radius of the tube", constraint=NONNEG),
         Param("angle", NUMBER, "half the ring's angle about +X, in radians (0 to pi)")),
        "The part of a torus within angle of +X, with round ends: a C-shaped ring.",
        "capped_torus(0.3, 0.06, 2.2)",
        rules=_primitive_rules(
            R.FORMULA_BOX("the torus's box", ("major", "minor"), _box3(lambda R_, m: ((-R_ - m, -m, -R_ - m), (R_ + m, m, R_ + m)))),
            R.SYMMETRIC_AXES("symmetric in Y and in Z (the arc is centred on +X)", 1, 2),
            "the distance to the ring's arc minus the tube radius: exact outside; inside while minor is within the arc's reach (major, or major sin(angle) past a half turn), else a bound",
            lambda why: R.ARC_CLASS(why, "major", "angle", "minor")),
        primitive=Mapping(
            GlslFunction("sdCappedTorus", """// The ring of radius R in XZ within angle a of +X, tube radius r, round ends: the distance to the
// arc (its in-plane distance and the height) minus r. Exact outside; inside exact while r is
// within the arc's reach (R, R sin a for pi/2 < a < pi), else a bound.
float sdCappedTorus(vec3 p, float R, float r, float a) {
    return length(vec2(arcCurveDistance(p.zx, R, a), p.y)) - r;
}""", (_GLSL_ARC_CURVE,)),
            lambda p, major, minor, angle: F.capped_torus(p, major, minor, angle),
            ("major", "minor", "angle"),
        ),
    ),
    Entry(
        "link", 3, "primitive",
        (Param("half_length", NUMBER, "half the length of the straight sides (along Y)", constraint=NONNEG),
         Param("major", NUMBER, "radius of the end half circles (in XY)", constraint=NONNEG),
         Param("minor", NUMBER, "radius of the tube", constraint=NONNEG)),
        "A chain link: a torus in the XY plane stretched along Y by straight sides.",
        "link(0.15, 0.15, 0.05)",
        rules=_primitive_rules(
            R.FORMULA_BOX("the stadium's box grown by the tube", ("half_length", "major", "minor"),
                          _box3(lambda le, R_, m: ((-R_ - m, -le - R_ - m, -m), (R_ + m, le + R_ + m, m)))),
            R.SYMMETRIC_AXES(_EVERY_AXIS),
            "the distance to the stadium curve minus the tube radius: exact when minor <= major (checked; the curve's reach), else exact outside and a bound inside",
            R.EXACT_TORUS),
        primitive=Mapping(
            GlslFunction("sdLink", """// Chain link: the stadium curve in XY (half circles of radius R at y = +-le joined by straight
// sides) thickened by r. Exact for r <= R; for r > R exact outside, a bound inside.
float sdLink(vec3 p, float le, float R, float r) {
    vec2 q = vec2(p.x, max(abs(p.y) - le, 0.0));
    return length(vec2(length(q) - R, p.z)) - r;
}"""),
            lambda p, half_length, major, minor: F.link(p, half_length, major, minor),
            ("half_length", "major", "minor"),
        ),
    ),
    Entry(
        "pyramid", 3, "primitive",
        (Param("half_base", NUMBER, "half the side of the square base", constraint=NONNEG),
         Param("height", NUMBER, "height of the apex above the base", constraint=NONNEG)),
        "A pyramid with a square base of half-side half_base at y = 0 and its apex at (0, height, 0).",
        "pyramid(0.3, 0.4)",
        rules=_primitive_rules(
            R.FORMULA_BOX("the base's square, from the base up to the apex", ("half_base", "height"),
                          _box3(lambda b, h: ((-b, 0.0, -b), (b, h, b)))),
            R.SYMMETRIC_AXES("symmetric in X and Z (a square base about Y)", 0, 2),
            "in the chamber 0 <= z <= x of its symmetries the nearest of the base's and a side's triangle, signed by the inside test", convex=True),
        primitive=Mapping(
            GlslFunction("sdPyramid", """// Pyramid: square base of half-side b at y = 0, apex (0, h, 0). Exact: in the chamber 0 <= z <= x
// of its symmetries (x -> -x, z -> -z, x <-> z) the nearest of the base's triangle (0, 0, 0),
// (b, 0, 0), (b, 0, b) and the side's (b, 0, 0), (b, 0, b), (0, h, 0); inside above the base and
// below the side's plane h x + b y = h b.
float sdPyramid(vec3 p, float b, float h) {
    vec2 xz = abs(p.xz);
    vec3 q = vec3(max(xz.x, xz.y), p.y, min(xz.x, xz.y));
    float d = min(triangleDistance3(q, vec3(0.0), vec3(b, 0.0, 0.0), vec3(b, 0.0, b)),
                  triangleDistance3(q, vec3(b, 0.0, 0.0), vec3(b, 0.0, b), vec3(0.0, h, 0.0)));
    return (q.y > 0.0 && h * q.x + b * q.y < h * b) ? -d : d;
}""", (_GLSL_TRIANGLE3,)),
            lambda p, half_base, height: F.pyramid(p, half_base, height),
            ("half_base", "height"),
        ),
    ),
    Entry(
        "solid_angle", 3, "primitive",
        (Param("r", NUMBER, "radius of the ball", constraint=NONNEG),
         Param("angle", NUMBER, "half the opening angle about +Y, in radians (0 to pi)")),
        "The part of the ball of radius r within angle of the +Y axis (a cone with a spherical cap).",
        "solid_angle(0.4, 0.6)",
        rules=_primitive_rules(R.BALL_BOX("the ball of radius r"), R.SYMMETRIC_AXES("a function of |p.xz| and y: symmetric in X and Z", 0, 2),
                               "the pie profile revolved about Y (a profile symmetric about the axis)"),
        primitive=Mapping(
            GlslFunction("sdSolidAngle", """// The part of the ball of radius r within angle a of +Y. Exact: the pie profile revolved about Y.
float sdSolidAngle(vec3 p, float r, float a) {
    return sdPie(vec2(length(p.xz), p.y), r, a);
}""", (_GLSL_PIE,)),
            lambda p, r, angle: F.solid_angle(p, r, angle),
            ("r", "angle"),
        ),
    ),
    Entry(
        "rhombus", 3, "primitive",
        (Param("half_diagonals", VEC2, "half the diagonals along X and Z", constraint=NONNEG),
         Param("half_height", NUMBER, "half its height along Y", constraint=NONNEG),
         Param("r", NUMBER, "radius of the rounded vertical edges", default=0.0, constraint=NONNEG)),
        "A rhombus in the XZ plane (vertices on the axes), its vertical edges rounded by r, extruded along Y.",
        "rhombus((0.3, 0.2), 0.1, 0.03)",
        rules=_primitive_rules(
            R.FORMULA_BOX("the rhombus grown by r, the height", ("half_diagonals", "half_height", "r"),
                          _box3(lambda b, h, r: ((-b[0] - r, -h, -b[1] - r), (b[0] + r, h, b[1] + r)))),
            R.SYMMETRIC_AXES(_EVERY_AXIS),
            "the rhombus inflated by r (convex: exact both sides) and the slab |y| <= h are orthogonal: their capped pair is exact", convex=True),
        primitive=Mapping(
            GlslFunction("sdRhombus3", """// Rhombus with half diagonals b along X and Z, vertical edges rounded by r, |y| <= h. Exact: the
// 2D rhombus inflated by r capped by the slab.
float sdRhombus3(vec3 p, vec2 b, float h, float r) {
    return cappedPair(sdRhombus(p.xz, b) - r, abs(p.y) - h);
}""", (_GLSL_RHOMBUS, _GLSL_CAPPED)),
            lambda p, half_diagonals, half_height, r: F.rhombus3(p, half_diagonals, half_height, r),
            ("half_diagonals", "half_height", "r"),
        ),
    ),
    Entry(
        "vertical_capsule", 3, "primitive",
        (Param("half_height", NUMBER, "half the length of its axis along Y", constraint=NONNEG),
         Param("r", NUMBER, "radius", constraint=NONNEG)),
        "A capsule along the Y axis: the segment from (0, -half_height, 0) to (0, half_height, 0) inflated by r.",
        "vertical_capsule(0.2, 0.1)",
        rules=_primitive_rules(
            R.FORMULA_BOX("radius r around Y, the axis grown by r", ("half_height", "r"), _box3(lambda h, r: ((-r, -h - r, -r), (r, h + r, r)))),
            R.SYMMETRIC_AXES(_EVERY_AXIS),
            "the distance to the axis segment minus r", convex=True),
        primitive=Mapping(
            GlslFunction("sdVerticalCapsule", """// Capsule along Y: the segment (0, -h, 0)-(0, h, 0) inflated by r. Exact.
float sdVerticalCapsule(vec3 p, float h, float r) {
    p.y -= clamp(p.y, -h, h);
    return length(p) - r;
}"""),
            lambda p, half_height, r: F.vertical_capsule(p, half_height, r),
            ("half_height", "r"),
        ),
    ),
)


# --- issue 17's operators ----------------------------------------------------------------------


def _prepare_sizes(dim: int, *names: str) -> Callable[[dict], dict]:
    """Sizes given as one number splatted to a vector (the helpers take vectors)."""
    def prepare(args: dict) -> dict:
        out = dict(args)
        for name in names:
            if not isinstance(out[name], Vec):
                out[name] = Vec.splat(out[name], dim)
        return out

    return prepare


def _operators_17(dim: int) -> list[Entry]:
    vec, shape, size = (VEC2, SHAPE2, SIZE2) if dim == 2 else (VEC3, SHAPE3, SIZE3)
    base = "circle(0.2)" if dim == 2 else "sphere(0.2)"
    axes = "xy" if dim == 2 else "xyz"
    min_k = "min(abs(k.x), abs(k.y))" if dim == 2 else "min(abs(k.x), min(abs(k.y), abs(k.z)))"
    entries = [
        Entry(
            "round", dim, "operator",
            (Param("s", shape, "the shape"), Param("r", NUMBER, "the rounding radius: how far the surface moves out (negative: in)")),
            "The shape with its edges rounded by r: the surface moved out by r (the same as inflate).",
            f"round({'rect(0.2)' if dim == 2 else 'box(0.2)'}, 0.05)",
            rules=R.Rules(
                R.INFLATE_CLASS("f - r: exact on the side the surface moves away from (outside for r > 0); a bound on the other side"),
                R.KEEP_LIPSCHITZ("subtracting a constant keeps the Lipschitz constant"),
                R.INFLATE_BOX("the operand's box at level r"),
                R.SAME_ANCHOR("the operand is read at the same points, at its level r"),
                R.KEEP_SYMMETRY("f - r has the operand's symmetric axes"),
                keeps_shape=False,
            ),
            distance=Mapping(_GLSL_INFLATE, lambda d, p, r: d - r, ("r",)),
        ),
        Entry(
            "scale", dim, "operator",
            (Param("s", shape, "the shape"), Param("factors", vec, "the scale factor along each axis", constraint=POSITIVE)),
            "The shape scaled by the factors k along each axis; its distance is f(p / k) * min(|k|), a bound.",
            "scale(circle(0.2), (2, 1))" if dim == 2 else "scale(sphere(0.2), (1, 2, 1.5))",
            rules=R.Rules(
                R.SCALE_VECTOR_CLASS("f(p / k) min(|k|): p / k moves by at most |dp| / min(|k|), so it never exceeds the distance; exact when every factor is the same"),
                R.KEEP_LIPSCHITZ("min(|k|) f(p / k) has the operand's Lipschitz constant: the factor min(|k|) cancels p / k's stretch"),
                R.SCALE_VECTOR_BOX("the operand's box at level c / min(|k|), times k"),
                R.SCALE_VECTOR_ANCHOR("the region divided by k"),
                R.KEEP_SYMMETRY("p / k negates p_i's image when p_i is negated: the operand's symmetric axes"),
            ),
            point=Mapping(
                GlslFunction(f"pScaleVec{dim}", _dims(dim, """// Non-uniform scale by k: the operand is read at p / k (dScaleVec restores a distance bound).
@V pScaleVec@N(@V p, @V k) {
    return p / k;
}""")),
                lambda p, factors: p / _arr(factors),
                ("factors",),
            ),
            distance=Mapping(
                GlslFunction(f"dScaleVec{dim}", _dims(dim, f"""// Distance of a non-uniform scale: d * min(|k|). A bound (exact for equal factors): p / k moves
// by at most |dp| / min(|k|). A factor that turns negative over time mirrors the shape.
float dScaleVec@N(float d, @V k) {{
    return d * {min_k};
}}""")),
                lambda d, p, factors: d * float(np.min(np.abs(_arr(factors)))),
                ("factors",),
            ),
            prepare=_nonzero_factor("factors"),
        ),
        Entry(
            "elongate", dim, "operator",
            (Param("s", shape, "the shape, best symmetric about the origin"),
             Param("h", size, "how far the shape is pulled apart along each axis (a number for all)", constraint=NONNEG)),
            "The shape cut at the origin's planes and pulled apart by h, the gap filled by the cut's extrusion: f(p - clamp(p, -h, h)).",
            "elongate(circle(0.1), (0.2, 0))" if dim == 2 else "elongate(sphere(0.1), (0.2, 0, 0.1))",
            rules=R.Rules(
                R.ELONGATE_CLASS("p - clamp(p, -h, h) is 1-Lipschitz: a bound inside; outside the operand's class when it is a convex primitive symmetric in the pulled axes (its nearest point keeps their signs), else a bound"),
                R.KEEP_LIPSCHITZ("p - clamp(p, -h, h) is 1-Lipschitz"),
                R.ELONGATE_BOX("the operand's box grown by h"),
                R.ELONGATE_ANCHOR("the region mapped by p - clamp(p, -h, h) (non-decreasing per axis)"),
                R.KEEP_SYMMETRY("p - clamp(p, -h, h) commutes with negating a coordinate"),
            ),
            point=Mapping(
                GlslFunction(f"pElongate{dim}", _dims(dim, """// Elongation by h: the operand is read at p - clamp(p, -h, h). 1-Lipschitz: a bound.
@V pElongate@N(@V p, @V h) {
    return p - clamp(p, -h, h);
}""")),
                lambda p, h: p - np.clip(p, -_arr(h), _arr(h)),
                ("h",),
            ),
            prepare=_prepare_sizes(dim, "h"),
        ),
        Entry(
            "repeat", dim, "operator",
            (Param("s", shape, "the shape, best inside one cell around the origin"),
             Param("period", size, "the cell size (a number, or one per axis)", constraint=POSITIVE),
             Param("count", size, "the number of copies along each axis (a whole number, or one per axis)", constraint=WHOLE)),
            "count copies of the shape per axis, period apart, centred at the origin.",
            "repeat(circle(0.05), 0.2, 3)" if dim == 2 else "repeat(sphere(0.05), 0.2, (3, 1, 2))",
            rules=R.Rules(
                R.REPEAT_CLASS("exact copies only if the shape fits its cell and is mirror-symmetric in it (its declared symmetry); else a neighbouring copy can be nearer than the folded one"),
                R.REPEAT_LIPSCHITZ("as the infinite repeat: 1 for a symmetric shape inside its cell; (c/2 + e)/(c/2 - e) for an asymmetric one; unbounded if it leaves its cell"),
                R.FINITE_REPEAT_BOX("the operand's box spread over the copies: period (count - 1) / 2 each way"),
                R.FINITE_REPEAT_ANCHOR("the central cell, and beyond the array's ends the region's offset from the outermost copies"),
                R.KEEP_SYMMETRY("the copies are centred at the origin: the operand's symmetric axes"),
            ),
            point=Mapping(
                GlslFunction(f"pRepeatFinite{dim}", _dims(dim, """// Finite repetition: n copies per axis, c apart, centred at the origin; the point is folded
// into the nearest copy's cell (the outermost cells reach to infinity). Exact when the operand
// is exact, inside its cell and symmetric about the cell's mid-planes; otherwise a neighbour's
// copy can be nearer than the own one: an overestimate.
@V pRepeatFinite@N(@V p, @V c, @V n) {
    @V h = 0.5 * (n - 1.0);
    return p - c * (clamp(round(p / c + h), @V(0.0), n - 1.0) - h);
}""")),
                lambda p, period, count: p - _arr(period) * (np.clip(np.round(p / _arr(period) + 0.5 * (_arr(count) - 1.0)), 0.0, _arr(count) - 1.0) - 0.5 * (_arr(count) - 1.0)),
                ("period", "count"),
            ),
            prepare=_prepare_sizes(dim, "period", "count"),
        ),
        Entry(
            "repeat_polar", dim, "operator",
            (Param("s", shape, "the shape, best inside its sector around +X" + ("" if dim == 2 else " (in the XZ plane)")),
             Param("n", NUMBER, "the number of copies around the " + ("origin" if dim == 2 else "Y axis"), constraint=WHOLE)),
            "n copies of the shape turned evenly about the " + ("origin" if dim == 2 else "Y axis") + ": the point is folded into the sector around +X.",
            "repeat_polar(translate(circle(0.08), (0.3, 0)), 6)" if dim == 2 else "repeat_polar(translate(sphere(0.08), (0.3, 0, 0)), 5)",
            rules=R.Rules(
                R.POLAR_CLASS("exact if the shape is mirror-symmetric about its sector's middle line (its declared symmetry) and inside its sector; symmetric but cut by the sector edges: a bound; else an overestimate"),
                R.POLAR_LIPSCHITZ("1 (the operand's) for a shape symmetric about its sector's middle; else its distance jumps at the sector edges: unbounded"),
                R.POLAR_BOX("the disc of the operand box's farthest corner " + ("" if dim == 2 else "in XZ, its heights along Y")),
                R.POLAR_ANCHOR("the disc of the region's radius (turning keeps the radius)"),
                R.POLAR_SYMMETRY("a shape symmetric about +X gives copies symmetric about X's axis line, and about the other axis for even n"),
            ),
            point=Mapping(
                GlslFunction(f"pRepeatPolar{dim}", """// Polar repetition: n copies about the origin; the point turned into the sector around +X.
// Exact for an exact operand symmetric about +X inside its sector; a bound when symmetric but cut
// by the sector's edges; otherwise its distance jumps at the edges (an overestimate).
vec2 pRepeatPolar2(vec2 p, float n) {
    float sector = 6.283185307 / n;
    float a = atan(p.y, p.x);
    a -= sector * round(a / sector);
    return length(p) * vec2(cos(a), sin(a));
}""" if dim == 2 else """// Polar repetition: n copies about the Y axis; the point turned in XZ into the sector around +X.
// Exact for an exact operand symmetric about the XY plane inside its sector; a bound when
// symmetric but cut by the sector's edges; otherwise its distance jumps at the edges (an overestimate).
vec3 pRepeatPolar3(vec3 p, float n) {
    float sector = 6.283185307 / n;
    float a = atan(p.z, p.x);
    a -= sector * round(a / sector);
    float rho = length(p.xz);
    return vec3(rho * cos(a), p.y, rho * sin(a));
}"""),
                (lambda p, n: _polar_fold(p, n, 0, 1)) if dim == 2 else (lambda p, n: _polar_fold(p, n, 0, 2)),
                ("n",),
            ),
        ),
    ]
    for axis, letter in enumerate(axes):
        entries.append(Entry(
            f"fold_{letter}", dim, "operator",
            (Param("s", shape, f"the shape; its part at {letter} >= 0 is kept"),),
            f"The shape's part at {letter} >= 0 and its mirror image across the {letter} = 0 {'line' if dim == 2 else 'plane'}: a symmetry fold.",
            f"fold_{letter}(translate({base}, ({', '.join('0.3' if k == axis else '0' for k in range(dim))})))",
            rules=R.Rules(
                R.FOLD_CLASS(f"the operand's class where it lies in {letter} >= 0 (inside: where it does not touch the mirror); an operand crossing the mirror is read where it is cut off: a bound", axis),
                R.KEEP_LIPSCHITZ(f"abs({letter}) is 1-Lipschitz"),
                R.FOLD_BOX(f"the operand's box at {letter} >= 0 and its mirror image", axis),
                R.FOLD_ANCHOR(f"the region folded to {letter} >= 0", axis),
                R.FOLD_SYMMETRY(f"symmetric in {letter.upper()}, and in the operand's other symmetric axes", axis),
            ),
            point=Mapping(
                GlslFunction(f"pFold{letter.upper()}{dim}", _dims(dim, f"""// Symmetry fold: the operand is read at {letter} = |{letter}|. An isometry on each side: exact where
// the operand lies in {letter} >= 0, a bound where it crosses the mirror.
@V pFold{letter.upper()}@N(@V p) {{
    p.{letter} = abs(p.{letter});
    return p;
}}""")),
                lambda p, axis=axis: _folded(p, axis),
            ),
        ))
    return entries


def _folded(p: np.ndarray, axis: int) -> np.ndarray:
    q = np.array(p, dtype=np.float64, copy=True)
    q[..., axis] = np.abs(q[..., axis])
    return q


def _polar_fold(p: np.ndarray, n: float, i: int, j: int) -> np.ndarray:
    """The point turned about the origin of the (i, j) plane into the sector around +i."""
    sector = 2.0 * math.pi / n
    a = np.arctan2(p[..., j], p[..., i])
    a = a - sector * np.round(a / sector)
    rho = np.hypot(p[..., i], p[..., j])
    return _with_columns(p, i, j, rho * np.cos(a), rho * np.sin(a))


_add(*_operators_17(2), *_operators_17(3))

_add(
    Entry(
        "bend", 3, "operator",
        (Param("s", SHAPE3, "the shape, best along X"), Param("k", NUMBER, "the bend rate in radians per unit of x")),
        "The shape bent in the XY plane: the point at x is read turned by -k*x about Z (a bar along X curls into an arc).",
        "bend(box((0.4, 0.05, 0.1)), 1.5)",
        rules=R.Rules(
            R.BEND_CLASS("the bending map is not an isometry: distances can be overestimated (exact only for k = 0)"),
            R.BEND_LIPSCHITZ("the map's Jacobian is R(-kx) [[1 - k y, 0], [k x, 1]]; over |x|, |y| <= R (R: the surface's largest distance from the Z axis, which bending keeps) its largest singular value is that of [[1 + kR, 0], [kR, 1]]"),
            R.BEND_BOX("bending about Z keeps the distance from the axis: radius R in XY, the operand's Z range"),
            R.BEND_ANCHOR("bending about Z keeps the radius: the region's radius in XY and its Z range"),
            R.NO_SYMMETRY("the turn by k*x breaks the mirror symmetries (not tracked)"),
        ),
        point=Mapping(
            GlslFunction("pBend", """// Bend in the XY plane: the point at x is read turned by -k x about Z.
// Not an isometry: distances can be overestimated (see the analysis).
vec3 pBend(vec3 p, float k) {
    float a = k * p.x;
    float c = cos(a), s = sin(a);
    return vec3(c * p.x + s * p.y, -s * p.x + c * p.y, p.z);
}"""),
            lambda p, k: _with_columns(p, 0, 1, *_rotate_pair(p[..., 0], p[..., 1], k * p[..., 0])),
            ("k",),
        ),
    ),
)


# --- polygon from a point list (issue 17; the derivation in sdflang.polygon) ---------------------


@functools.lru_cache(maxsize=None)
def _polygon_helper(count: int) -> Mapping:
    glsl = GlslFunction(f"sdPolygon{count}", P.glsl_source(count), (_GLSL_SEGMENT_H,))
    return Mapping(glsl, P.reference, P.vertex_names(count))


def _polygon_mapping(prepared: dict) -> Mapping:
    return _polygon_helper(len(prepared["points"].items) // 2)


_add(
    Entry(
        "polygon", 2, "primitive",
        (Param("points", POINTS2, "the vertices in order", minimum_count=P.MINIMUM_POINTS),),
        "The polygon through the points in order, either orientation, convex or not (a chain that crosses "
        "itself is filled by the even-odd rule).",
        "polygon((-0.3, -0.25), (0.3, -0.25), (0.05, 0), (0.3, 0.25), (-0.3, 0.25))",
        rules=_primitive_rules(R.POLYGON_BOX("the box around the vertices"),
                               R.SYMMETRIC_POLYGON("symmetric in an axis where the mirrored vertices are the same "
                                                   "chain, from any vertex, in either direction"),
                               "the distance to the nearest edge, negative where the crossing number is odd"),
        squared_params=("points",),
        custom_primitive=_polygon_mapping,
        prepare=P.prepare,
    ),
)

# --- lookups -------------------------------------------------------------------------------------

CATALOGUE: dict[str, tuple[Entry, ...]] = {}
for _entry in ENTRIES:
    CATALOGUE[_entry.name] = CATALOGUE.get(_entry.name, ()) + (_entry,)


def register(entry: Entry) -> None:
    """Add an entry to the catalogue (checked as at load: :func:`sdflang.rules.check_entry`)."""
    R.check_entry(entry)
    ENTRIES.append(entry)
    CATALOGUE[entry.name] = CATALOGUE.get(entry.name, ()) + (entry,)


def unregister(entry: Entry) -> None:
    """Remove an entry that :func:`register` added."""
    ENTRIES.remove(entry)
    remaining = tuple(e for e in CATALOGUE.get(entry.name, ()) if e is not entry)
    if remaining:
        CATALOGUE[entry.name] = remaining
    else:
        CATALOGUE.pop(entry.name, None)


@contextmanager
def registered(*entries: Entry) -> Iterator[None]:
    """The entries in the catalogue for the duration of a ``with`` block (tests of new entries)."""
    added = []
    try:
        for entry in entries:
            register(entry)
            added.append(entry)
        yield
    finally:
        for entry in reversed(added):
            unregister(entry)


def variants(name: str) -> tuple[Entry, ...]:
    return CATALOGUE.get(name, ())


def names() -> list[str]:
    return sorted(CATALOGUE)
