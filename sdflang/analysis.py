"""The exactness and Lipschitz analysis: how good is each node's distance, and how to march it.

For every node of a checked scene the analysis computes, from the rules each catalogue
entry declares (:class:`sdflang.catalogue.Rules`, one line of reason each; the table is
``docs/analysis.md``):

* its **class** inside and outside the shape: ``exact`` (the true signed Euclidean
  distance), ``bound`` (never larger in magnitude than the true distance, right sign:
  safe to march at full step) or ``overestimate`` (can be larger: needs a smaller step);
* **L**, an upper bound of its Lipschitz constant, in the form the marcher needs:
  ``|f(p) - f(q)| <= L |p - q|`` for every point p and every q on the node's surface (or
  in the region its ancestors read, see "anchors" below). With q the surface point
  nearest p, ``|f(p)| <= L d(p, surface)``: ``f / L`` is a bound. L is 1 for exact and
  bound fields;
* a **bounding box** (interval arithmetic over the parameters; ``time`` ranges over all
  values), infinite where the shape is (planes, lines, cylinders, repeat, invert).

Parameters that depend on ``time`` are bounded over all time (sin and cos of it lie in
[-1, 1]); where a bound is infinite over time (``twist(s, time)``) the correction is
computed at run time from the current parameters: an expression on ``iTime``.

Local correction. Where a subtree overestimates, its distance is divided by its own L
before it is combined with the rest (:meth:`SceneAnalysis.corrections`, through the
``corrections`` hook of :class:`sdflang.emit_sdf.SdfEmitter`). A factor is applied only
where it cannot change the shape: not below an operator that reads distance values
(``inflate``, ``onion``, the smooth combinators: ``Rules.keeps_shape`` is false), whose
own result is corrected instead. Exact parts keep full steps.

Anchors. ``inflate``, ``onion`` and the smooth combinators read their operands at
points that are not on the operands' own surfaces (level sets, blend zones). Their
operands are therefore analysed with an *anchor box*: the region where those points
lie, mapped into the operand's coordinates. Only ``twist`` and ``deform`` have an L that
depends on the region (the radius R, the Jacobian's range); they widen it to cover the
anchor box.

API for the shader and other callers::

    from sdflang import analysis
    result = analysis.analyse(scene)          # SceneAnalysis
    result.exactness                          # "exact" | "bound" | "overestimate" (as written)
    result.lipschitz                          # float, inf (unbounded) ; L of the scene as written
    result.corrections("auto")                # {id(node): factor} for emit_scene_functions and
                                              # reference.distance: an Expr (1/L, maybe on time)
                                              # or a GuardedCorrection (deforms, see below)
    result.corrections("global")              # {} (and for a number: {})
    result.step_factor("auto")                # StepFactor(value=1.0, glsl="1.0", warning=None)
    result.step_factor("global")              # 1/L for every step (GLSL on iTime if L is)
    result.step_factor(0.9)                   # the number, with a warning when > 1/L
    result.sdf_exactness("auto")              # "exact" | "bound" | "corrected" | "overestimate"
    result.diagnostics                        # warnings at the operators' spans
    result.to_json()                          # the `sdflang check --json` fields

Policies: ``"auto"`` (local correction, global factor 1, the default), ``"global"`` (no
local correction; one factor 1/L for every step: the thesis's k, computed), or a number
(no local correction; that factor, accepted with a warning if larger than 1/L).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional, Sequence, Union

import numpy as np

from . import interval as iv
from .catalogue import Rules
from .diagnostics import Diagnostic
from .expr import Const, Expr, Vec, apply, evaluate, glsl_float, to_glsl
from .scene import Material, Scene, SceneNode, ShapeNode, walk

EXACT = "exact"
BOUND = "bound"
OVER = "overestimate"
_RANK = {EXACT: 0, BOUND: 1, OVER: 2}

INF = math.inf
# Bounds within this of 1 are 1: the margin the interval arithmetic adds for float rounding.
ROUNDING = 1e-8

# Half the side of the region searched for a deform's surface when the map's preimage
# cannot be shown to be bounded (scene units; the camera of the examples sits within 3).
DEFORM_EXTENT = 4.0
# The margin around a deform's surface box over which its Jacobian is bounded (outside it
# the guard applies): the larger of an absolute and a relative size.
GUARD_MARGIN = 0.05
GUARD_MARGIN_RELATIVE = 0.25
# Branch-and-bound depth of that search (cells per axis: 2**depth) and cells per axis
# over which a deform's Jacobian is bounded.
DEFORM_DEPTH = {2: 9, 3: 6}
JACOBIAN_CELLS = {2: 96, 3: 24}
OUTER_DEPTH = {2: 5, 3: 4}


def worst(*classes: str) -> str:
    return max(classes, key=lambda c: _RANK[c])


def sigma_shear(s: float) -> float:
    """The largest singular value of the shear [[1, 0], [s, 1]]: (s + sqrt(4 + s^2)) / 2."""
    return (s + math.sqrt(4.0 + s * s)) / 2.0


# --- boxes ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class Box:
    """An axis-aligned box [lo, hi] (ends may be infinite; empty when some lo > hi)."""

    lo: tuple[float, ...]
    hi: tuple[float, ...]

    @property
    def dim(self) -> int:
        return len(self.lo)

    @staticmethod
    def everything(dim: int) -> "Box":
        return Box((-INF,) * dim, (INF,) * dim)

    @staticmethod
    def empty(dim: int) -> "Box":
        return Box((INF,) * dim, (-INF,) * dim)

    @staticmethod
    def from_intervals(items: Sequence[iv.Interval]) -> "Box":
        return Box(tuple(float(i.lo) for i in items), tuple(float(i.hi) for i in items))

    @property
    def is_empty(self) -> bool:
        return any(a > b for a, b in zip(self.lo, self.hi))

    @property
    def is_bounded(self) -> bool:
        return self.is_empty or all(math.isfinite(v) for v in self.lo + self.hi)

    def intervals(self) -> list[iv.Interval]:
        assert not self.is_empty
        return [iv.Interval.of(a, b) for a, b in zip(self.lo, self.hi)]

    def union(self, other: "Box") -> "Box":
        if self.is_empty:
            return other
        if other.is_empty:
            return self
        return Box(tuple(map(min, self.lo, other.lo)), tuple(map(max, self.hi, other.hi)))

    def intersect(self, other: "Box") -> "Box":
        box = Box(tuple(map(max, self.lo, other.lo)), tuple(map(min, self.hi, other.hi)))
        return Box.empty(self.dim) if box.is_empty else box

    def expand(self, margin: float) -> "Box":
        if self.is_empty:
            return self
        return Box(tuple(v - margin for v in self.lo), tuple(v + margin for v in self.hi))

    def magnitude(self, axis: int) -> float:
        return max(abs(self.lo[axis]), abs(self.hi[axis]))

    def radius_y(self) -> float:
        """The largest distance from the Y axis of a point of the (3D) box."""
        if self.is_empty:
            return 0.0
        return math.hypot(self.magnitude(0), self.magnitude(2))

    def to_json(self):
        if self.is_empty:
            return None
        finite = lambda v: v if math.isfinite(v) else None  # noqa: E731
        return [[finite(v) for v in self.lo], [finite(v) for v in self.hi]]

    def __str__(self) -> str:
        return " x ".join(f"[{a:.3g}, {b:.3g}]" for a, b in zip(self.lo, self.hi))


def _union_all(boxes: Sequence[Box], dim: int) -> Box:
    out = Box.empty(dim)
    for box in boxes:
        out = out.union(box)
    return out


def _intersect_all(boxes: Sequence[Box], dim: int) -> Box:
    out = Box.everything(dim)
    for box in boxes:
        out = out.intersect(box)
    return out


# --- parameters as intervals -------------------------------------------------------------


def _interval(value: Expr) -> iv.Interval:
    return iv.evaluate(value)


def _number(node: ShapeNode, name: str) -> iv.Interval:
    return _interval(node.prepared_argument(name))


def _vector(node: ShapeNode, name: str) -> list[iv.Interval]:
    value = node.prepared_argument(name)
    return [_interval(item) for item in value.items]


def _constant(node: ShapeNode, name: str) -> Optional[float]:
    value = node.prepared_argument(name)
    return value.value if isinstance(value, Const) else None


def _constant_vector(node: ShapeNode, name: str) -> Optional[tuple[float, ...]]:
    value = node.prepared_argument(name)
    return value.values() if isinstance(value, Vec) and value.is_constant else None


def _hi(i: iv.Interval) -> float:
    return float(i.hi)


def _mag(i: iv.Interval) -> float:
    return float(i.magnitude)


# --- results --------------------------------------------------------------------------------


@dataclass(frozen=True)
class NodeAnalysis:
    """What the analysis knows about one node (the subtree as written, uncorrected)."""

    node: SceneNode
    inside: str
    outside: str
    # L as an expression: a Const, an expression on time (bounded at run time only), or
    # None when no finite bound exists.
    lipschitz_expr: Optional[Expr]
    bbox: Box
    # The factor this node's own rule multiplies into L (twist, deform, repeat), as an
    # expression, and the words that explain it; None for nodes that add none.
    own_factor: Optional[Expr] = None
    explanation: str = ""
    symmetric: frozenset = frozenset()
    # deform: the box within which L holds for the field as written (None: everywhere);
    # region_limited: this node's L holds only near some descendant deform's surface.
    region: Optional[Box] = None
    region_limited: bool = False

    @property
    def lipschitz(self) -> float:
        """L as a number: its bound over all time; inf when unbounded."""
        return _sup(self.lipschitz_expr)

    @property
    def exactness(self) -> str:
        return worst(self.inside, self.outside)

    @property
    def span(self):
        return self.node.span

    @property
    def op(self) -> str:
        return self.node.entry.name if isinstance(self.node, ShapeNode) else "@ id"


def _sup(expr: Optional[Expr]) -> float:
    if expr is None:
        return INF
    if isinstance(expr, Const):
        return expr.value
    return _hi(iv.evaluate(expr))


def _bounded_over_time(expr: Optional[Expr]) -> Optional[Expr]:
    """A constant L where the expression's bound over all time is finite, else the expression."""
    if expr is None or isinstance(expr, Const):
        return expr
    top = _sup(expr)
    return Const(top) if math.isfinite(top) else expr


def _times(a: Optional[Expr], b: Optional[Expr]) -> Optional[Expr]:
    if a is None or b is None:
        return None
    return _bounded_over_time(apply("*", a, b))


def _largest(items: Sequence[Optional[Expr]]) -> Optional[Expr]:
    if any(i is None for i in items):
        return None
    out = items[0]
    for item in items[1:]:
        out = apply("max", out, item)
    return _bounded_over_time(out)


ONE = Const(1.0)


@dataclass(frozen=True)
class GuardedCorrection:
    """A local correction with a guard box, for a deform whose Jacobian is bounded only near
    its surface: inside the box [lo, hi] grown by ``margin`` the distance is multiplied by
    ``factor`` (1/L, L bounded over that grown box, where every segment from a point to the
    surface stays); outside it the distance to [lo, hi] with the field's sign, which never
    exceeds the distance to the surface because the surface lies inside [lo, hi].

    The GLSL generator and the reference evaluator apply it through :meth:`glsl_call` and
    :meth:`apply` (the ``corrections`` hook accepts it besides plain factors).
    """

    factor: Expr
    lo: tuple
    hi: tuple
    margin: float

    def _centre_half(self):
        centre = tuple((a + b) / 2 for a, b in zip(self.lo, self.hi))
        # float32 rounding never shrinks the box: half-sizes grow by a relative 1e-6.
        half = tuple((b - a) / 2 * (1 + 1e-6) + 1e-7 for a, b in zip(self.lo, self.hi))
        return centre, half

    def apply(self, distance, points, time: float):
        centre, half = self._centre_half()
        q = np.abs(points - np.asarray(centre)) - np.asarray(half)
        outside = np.sqrt(np.sum(np.maximum(q, 0.0) ** 2, axis=-1))
        factor = float(np.asarray(evaluate(self.factor, time)))
        return np.where(np.max(q, axis=-1) > self.margin, np.sign(distance) * outside, distance * factor)

    def helper(self, dim: int):
        from .catalogue import GlslFunction

        components = "max(q.x, q.y)" if dim == 2 else "max(max(q.x, q.y), q.z)"
        return GlslFunction(f"dGuard{dim}", f"""// Local Lipschitz correction with a guard box (centre c, half-size h): within the box grown
// by m, the distance d times f = 1/L (L bounded over that grown box); outside, the distance to
// the box with d's sign, a bound because the surface lies inside the box.
float dGuard{dim}(float d, vec{dim} p, float f, vec{dim} c, vec{dim} h, float m) {{
    vec{dim} q = abs(p - c) - h;
    return {components} > m ? sign(d) * length(max(q, 0.0)) : d * f;
}}""")

    def glsl_call(self, distance: str, point: str) -> str:
        centre, half = self._centre_half()
        dim = len(centre)
        vec = lambda values: f"vec{dim}({', '.join(glsl_float(v) for v in values)})"  # noqa: E731
        factor = glsl_float(self.factor.value) if isinstance(self.factor, Const) else f"({to_glsl(self.factor)})"
        return f"dGuard{dim}({distance}, {point}, {factor}, {vec(centre)}, {vec(half)}, {glsl_float(self.margin)})"

    @property
    def value(self) -> float:
        return _sup(self.factor)



@dataclass(frozen=True)
class StepFactor:
    """The factor on every marching step: a number when one exists, and its GLSL."""

    value: Optional[float]
    glsl: str
    warning: Optional[str] = None


Policy = Union[str, float, int]


@dataclass
class SceneAnalysis:
    scene: Scene
    nodes: list[NodeAnalysis]
    by_id: dict
    # Local corrections (policy auto): id(node) -> factor expression (1 / L).
    local: dict
    diagnostics: list[Diagnostic]

    @property
    def root(self) -> NodeAnalysis:
        return self.by_id[id(self.scene.root)]

    @property
    def exactness(self) -> str:
        return self.root.exactness

    @property
    def lipschitz(self) -> float:
        return self.root.lipschitz

    @property
    def bbox(self) -> Box:
        return self.root.bbox

    def node(self, node: SceneNode) -> NodeAnalysis:
        return self.by_id[id(node)]

    def corrections(self, policy: Policy = "auto") -> dict:
        return dict(self.local) if policy == "auto" else {}

    def _global_factor(self) -> tuple[Optional[float], str]:
        expr = self.root.lipschitz_expr
        if expr is None:
            return None, "1.0"
        if isinstance(expr, Const):
            value = 1.0 / max(expr.value, 1.0)
            return value, glsl_float(value)
        return None, f"(1.0 / max({to_glsl(expr)}, 1.0))"

    def step_factor(self, policy: Policy = "auto") -> StepFactor:
        if policy == "auto":
            unbounded = any(a.lipschitz_expr is None for a in self.nodes)
            warning = ("the scene's Lipschitz bound is unbounded (see the warnings); no step factor makes it safe"
                       if unbounded else None)
            return StepFactor(1.0, "1.0", warning)
        value, glsl = self._global_factor()
        if policy == "global":
            warning = None
            if self.root.lipschitz_expr is None:
                warning = "the scene's Lipschitz bound is unbounded; no global step factor makes it safe"
            elif value is None:
                warning = ("the scene's Lipschitz bound grows without limit over time, so no constant global "
                           "factor exists; the shader uses the local correction instead")
            return StepFactor(value, glsl, warning)
        number = float(policy)
        if not number > 0.0:
            raise ValueError(f"a step factor must be a positive number, got {policy!r}")
        warning = None
        safe = value if value is not None else 0.0
        if value is None or number > value * (1 + 1e-12):
            shown = f"{safe:.3g}" if value is not None else "none (unbounded or time-dependent L)"
            warning = (f"step factor {number:g} is larger than the safe one ({shown}): "
                       "expect artefacts (rays through thin parts, landing inside)")
        return StepFactor(number, glsl_float(number), warning)

    def sdf_exactness(self, policy: Policy = "auto") -> str:
        """What the generated sceneSDF is: exact, bound, corrected (a bound by local
        correction), or overestimate (policy global/number: the marcher's factor handles it)."""
        root = self.root
        if root.lipschitz <= 1.0:
            return root.exactness
        if policy == "auto" and all(a.lipschitz_expr is not None for a in self.nodes):
            return "corrected"
        return OVER

    def banner(self, policy: Policy = "auto") -> str:
        """One line for the generated file's banner."""
        kind = self.sdf_exactness(policy)
        if kind == EXACT:
            return "Analysis: sceneSDF is the exact signed distance."
        if kind == BOUND:
            return "Analysis: sceneSDF is a bound of the distance (never larger): safe at full step."
        if kind == "corrected":
            shown = f"{self.lipschitz:.3g}" if math.isfinite(self.lipschitz) else "a time-dependent bound"
            return (f"Analysis: sceneSDF is corrected to a bound: the parts that overestimate (L up to {shown})\n"
                    "// are divided by their Lipschitz bound L (the lines marked 'Lipschitz correction').")
        return "Analysis: sceneSDF overestimates distances (no local correction): march with a step factor."

    def to_json(self) -> dict:
        step = self.step_factor("auto")
        global_step = self.step_factor("global")
        return {
            "exactness": self.exactness,
            "lipschitz": _json_number(self.lipschitz),
            "step_factor": step.value,
            "global_step_factor": global_step.value,
            "sdf": self.sdf_exactness("auto"),
            "bbox": self.bbox.to_json(),
            "nodes": [
                {
                    "op": a.op,
                    "line": a.span.line,
                    "column": a.span.column,
                    "exactness": {"inside": a.inside, "outside": a.outside},
                    "lipschitz": _json_number(a.lipschitz),
                    "bbox": a.bbox.to_json(),
                    "correction": _json_number(_factor_value(self.local[id(a.node)])) if id(a.node) in self.local else None,
                }
                for a in self.nodes
            ],
        }


def _factor_value(factor) -> float:
    return factor.value if isinstance(factor, GuardedCorrection) else _sup(factor)


def _json_number(value: float):
    return round(value, 6) if math.isfinite(value) else None


# --- the analyser -------------------------------------------------------------------------


class _Analyser:
    def __init__(self, scene: Scene):
        self.scene = scene
        self._solid: dict = {}
        self._band: dict = {}
        self.results: dict = {}
        self.local: dict = {}
        self.diagnostics: list[Diagnostic] = []
        self.warned: set = set()
        # deform nodes: the box within which their L holds; and, where the surface is
        # known to lie inside a box, that box and the margin of the guard.
        self.regions: dict = {}
        self.guards: dict = {}
        # L of each node with its operands corrected where they could be.
        self.corrected_l: dict = {}

    # --- bounding boxes at a level c >= 0 ------------------------------------------------
    #
    # solid(n, c) contains {p : f(p) <= c}, band(n, c) contains {p : |f(p)| <= c}.

    def solid(self, node: SceneNode, c: float) -> Box:
        c = max(c, 0.0)
        key = (id(node), c)
        if key not in self._solid:
            self._solid[key] = _widen(self._box(node, c, solid=True))
        return self._solid[key]

    def band(self, node: SceneNode, c: float) -> Box:
        c = max(c, 0.0)
        key = (id(node), c)
        if key not in self._band:
            self._band[key] = _widen(self._box(node, c, solid=False).intersect(self.solid(node, c)))
        return self._band[key]

    def _box(self, node: SceneNode, c: float, solid: bool) -> Box:
        if isinstance(node, Material):
            return self.solid(node.shape, c) if solid else self.band(node.shape, c)
        rule = node.entry.rules.bbox
        method = getattr(self, "_box_" + rule.kind)
        return method(node, c, solid, rule.args)

    def _child(self, node: ShapeNode, c: float, solid: bool, index: int = 0) -> Box:
        child = node.children[index]
        return self.solid(child, c) if solid else self.band(child, c)

    # primitives

    def _box_ball(self, node, c, solid, args):
        r = _hi(_number(node, "r")) + c
        return Box((-r,) * node.dim, (r,) * node.dim)

    def _box_box(self, node, c, solid, args):
        h = [_hi(i) + c for i in _vector(node, "half_size")]
        return Box(tuple(-v for v in h), tuple(h))

    def _box_hull(self, node, c, solid, args):
        points = [_vector(node, name) for name in args if name != "r"]
        grow = c + (_hi(_number(node, "r")) if "r" in args else 0.0)
        lo = tuple(min(float(p[i].lo) for p in points) - grow for i in range(node.dim))
        hi = tuple(max(float(p[i].hi) for p in points) + grow for i in range(node.dim))
        return Box(lo, hi)

    def _box_line(self, node, c, solid, args):
        a, b = _vector(node, "a"), _vector(node, "b")
        lo, hi = [], []
        for i in range(node.dim):
            fixed = float(a[i].lo) == float(a[i].hi) == float(b[i].lo) == float(b[i].hi)
            lo.append(float(a[i].lo) - c if fixed else -INF)
            hi.append(float(a[i].hi) + c if fixed else INF)
        return Box(tuple(lo), tuple(hi))

    def _box_plane(self, node, c, solid, args):
        n = _constant_vector(node, "normal")
        offset = _number(node, "offset")
        box = Box.everything(3)
        if n is None:
            return box
        axes = [i for i, v in enumerate(n) if v != 0.0]
        if len(axes) != 1:
            return box
        i = axes[0]
        sign = 1.0 if n[i] > 0 else -1.0
        # sign * p_i <= offset + c (solid); |sign * p_i - offset| <= c (band)
        top = _hi(offset) + c
        bottom = float(offset.lo) - c
        lo, hi = list(box.lo), list(box.hi)
        if sign > 0:
            hi[i] = top
            if not solid:
                lo[i] = bottom
        else:
            lo[i] = -top
            if not solid:
                hi[i] = -bottom
        return Box(tuple(lo), tuple(hi))

    def _box_torus(self, node, c, solid, args):
        minor = _hi(_number(node, "minor")) + c
        ring = _hi(_number(node, "major")) + minor
        return Box((-ring, -minor, -ring), (ring, minor, ring))

    def _box_cylinder(self, node, c, solid, args):
        r = _hi(_number(node, "r")) + c
        return Box((-r, -INF, -r), (r, INF, r))

    def _box_capped_cylinder(self, node, c, solid, args):
        r = _hi(_number(node, "r")) + c
        h = _hi(_number(node, "half_height")) + c
        return Box((-r, -h, -r), (r, h, r))

    # point maps (the node's box from the operand's: the inverse of the point map)

    def _mapped(self, node, c, solid, function: Callable[[list], list]) -> Box:
        inner = self._child(node, c, solid)
        if inner.is_empty:
            return inner
        return Box.from_intervals(function(inner.intervals()))

    def _box_translate(self, node, c, solid, args):
        v = _vector(node, "v")
        return self._mapped(node, c, solid, lambda x: [a + b for a, b in zip(x, v)])

    def _box_mirror(self, node, c, solid, args):
        n = _vector(node, "normal")
        return self._mapped(node, c, solid, lambda x: _reflect(x, n, None))

    def _box_mirror_line(self, node, c, solid, args):
        n, a = _vector(node, "normal"), _vector(node, "a")
        return self._mapped(node, c, solid, lambda x: _reflect(x, n, a))

    def _box_scale(self, node, c, solid, args):
        # f = |k| f_s(p / k): the level c is the operand's level c / |k|.
        k = _number(node, "k")
        if bool(k.contains_zero()):
            return Box.everything(node.dim)
        inner = self._child(node, c / float(min(abs(k.lo), abs(k.hi))), solid)
        if inner.is_empty:
            return inner
        return Box.from_intervals([x * k for x in inner.intervals()])

    def _box_rotate(self, node, c, solid, args):
        i, j = args
        angle = _number(node, "angle")
        return self._mapped(node, c, solid, lambda x: _rotate(x, i, j, angle, +1))

    def _box_repeat(self, node, c, solid, args):
        inner = self._child(node, c, solid)
        return inner if inner.is_empty else Box.everything(node.dim)

    def _box_revolve(self, node, c, solid, args):
        profile = self._child(node, c, solid)
        if profile.is_empty:
            return Box.empty(3)
        rho = max(profile.hi[0] + _hi(_number(node, "offset")), 0.0)
        return Box((-rho, profile.lo[1], -rho), (rho, profile.hi[1], rho))

    def _box_extrude(self, node, c, solid, args):
        profile = self._child(node, c, solid)
        if profile.is_empty:
            return Box.empty(3)
        h = _hi(_number(node, "half_height")) + c if args else INF
        return Box((profile.lo[0], profile.lo[1], -h), (profile.hi[0], profile.hi[1], h))

    def _box_twist(self, node, c, solid, args):
        inner = self._child(node, c, solid)
        if inner.is_empty:
            return inner
        rho = inner.radius_y()
        return Box((-rho, inner.lo[1], -rho), (rho, inner.hi[1], rho))

    def _box_deform(self, node, c, solid, args):
        target = self._child(node, c, solid)
        return self._deform_region(node, target)[0]

    # combinators and distance operators

    def _box_union(self, node, c, solid, args):
        return _union_all([self._child(node, c, solid, i) for i in range(len(node.children))], node.dim)

    def _box_intersect(self, node, c, solid, args):
        solids = _intersect_all([self.solid(ch, c) for ch in node.children], node.dim)
        if solid:
            return solids
        return solids.intersect(_union_all([self.band(ch, c) for ch in node.children], node.dim))

    def _box_subtract(self, node, c, solid, args):
        first = self.solid(node.children[0], c)
        if solid:
            return first
        return first.intersect(_union_all([self.band(ch, c) for ch in node.children], node.dim))

    def _blend(self, node) -> float:
        k = max(_hi(_number(node, "k")), 0.0)
        return (len(node.children) - 1) * k / 4.0

    def _box_smooth_union(self, node, c, solid, args):
        e = self._blend(node)
        return _union_all([self._child(node, c + e, solid, i) for i in range(len(node.children))], node.dim)

    def _box_smooth_intersect(self, node, c, solid, args):
        solids = _intersect_all([self.solid(ch, c) for ch in node.children], node.dim)
        if solid:
            return solids
        e = self._blend(node)
        return solids.intersect(_union_all([self.band(ch, c + e) for ch in node.children], node.dim))

    def _box_smooth_subtract(self, node, c, solid, args):
        first = self.solid(node.children[0], c)
        if solid:
            return first
        e = self._blend(node)
        return first.intersect(_union_all([self.band(ch, c + e) for ch in node.children], node.dim))

    def _box_invert(self, node, c, solid, args):
        return Box.everything(node.dim) if solid else self.band(node.children[0], c)

    def _box_inflate(self, node, c, solid, args):
        r = _number(node, "r")
        if solid:
            return self.solid(node.children[0], c + _hi(r))
        return self.band(node.children[0], c + _mag(r))

    def _box_onion(self, node, c, solid, args):
        return self.band(node.children[0], c + _hi(_number(node, "thickness")))

    # --- deform: where the surface can be -------------------------------------------------

    def _deform_region(self, node: ShapeNode, target: Box) -> tuple[Box, bool]:
        """(box, contained): the box around the points whose image lies in ``target``;
        ``contained`` is false when they may extend beyond the searched region."""
        key = ("deform", id(node), target)
        if key in self._solid:
            return self._solid[key]
        dim = node.dim
        components = node.prepared_argument("map").items
        if target.is_empty:
            result = (Box.empty(dim), True)
            self._solid[key] = result
            return result
        lo = np.full((1, dim), -DEFORM_EXTENT)
        hi = np.full((1, dim), DEFORM_EXTENT)
        for _ in range(DEFORM_DEPTH[dim]):
            keep = _meets(components, lo, hi, target)
            lo, hi = lo[keep], hi[keep]
            if len(lo) == 0:
                break
            lo, hi = _split(lo, hi)
        if len(lo):
            keep = _meets(components, lo, hi, target)
            lo, hi = lo[keep], hi[keep]
        if len(lo) == 0:
            box = Box.empty(dim)
        else:
            box = Box(tuple(lo.min(axis=0)), tuple(hi.max(axis=0)))
        # Outside the searched cube: cells of a grid whose outer layers reach to infinity
        # (each axis cut into [-inf, -E], pieces of [-E, E], [E, inf]); the surface is
        # contained when no outer cell's image meets the target.
        pieces = 2 ** OUTER_DEPTH[dim]
        edges = np.concatenate([[-INF], np.linspace(-DEFORM_EXTENT, DEFORM_EXTENT, pieces + 1), [INF]])
        index = np.stack(np.meshgrid(*[np.arange(len(edges) - 1)] * dim, indexing="ij"), axis=-1).reshape(-1, dim)
        outer = np.any((index == 0) | (index == len(edges) - 2), axis=1)
        index = index[outer]
        cell_lo, cell_hi = edges[index], edges[index + 1]
        meets = _meets(components, cell_lo, cell_hi, target)
        contained = not meets.any()
        unbounded = box
        if not contained:
            unbounded = box.union(Box(tuple(cell_lo[meets].min(axis=0)), tuple(cell_hi[meets].max(axis=0))))
        result_box = box if contained else unbounded
        self._solid[key] = (result_box, contained)
        # The part found inside the searched cube: where the Jacobian is bounded when the
        # surface is not contained.
        self._solid[("deform-searched", id(node), target)] = box
        return result_box, contained

    # --- the per-node rules --------------------------------------------------------------

    def analyse(self, node: SceneNode, anchor: Optional[Box], scalable: bool) -> NodeAnalysis:
        """Analyse ``node`` (and its subtree). ``anchor``: the region (node coordinates)
        where ancestors read this node's values besides its own surface; ``scalable``: a
        positive factor on this node's distance keeps every ancestor's shape."""
        if isinstance(node, Material):
            inner = self.analyse(node.shape, anchor, scalable)
            result = NodeAnalysis(node, inner.inside, inner.outside, inner.lipschitz_expr, inner.bbox,
                                  symmetric=inner.symmetric, region_limited=inner.region_limited)
            self.results[id(node)] = result
            self.corrected_l[id(node)] = self.corrected_l[id(node.shape)]
            return result
        rules: Rules = node.entry.rules
        keeps = rules.keeps_shape
        child_anchor = self._child_anchor(node, anchor)
        children = [self.analyse(child, child_anchor, scalable and keeps) for child in node.children]
        inside, outside = self._exactness(node, rules.exactness, children)
        raw, corrected_in, factor, explanation = self._lipschitz(node, rules.lipschitz, children, anchor)
        symmetric = self._symmetry(node, children)
        limited = any(c.region_limited for c in children) or (id(node) in self.regions and raw is not None)
        result = NodeAnalysis(node, inside, outside, raw, self.solid(node, 0.0), factor, explanation, symmetric,
                              self.regions.get(id(node)), limited)
        self.results[id(node)] = result
        # The L of this node given that its operands were corrected where they could be.
        self.corrected_l[id(node)] = corrected_in
        if scalable and corrected_in is not None and _sup(corrected_in) > 1.0:
            factor = _reciprocal(corrected_in)
            if id(node) in self.guards:
                box, margin = self.guards[id(node)]
                factor = GuardedCorrection(factor, box.lo, box.hi, margin)
            self.local[id(node)] = factor
            self.corrected_l[id(node)] = ONE
        elif id(node) in self.guards and not scalable:
            # No guard where an operator above reads the values: the bound holds near the surface.
            self.warn(f"deform: an operator above it reads its distances, so its bound holds only within "
                      f"{self.regions[id(node)]}", node)
        return result

    def _child_anchor(self, node: ShapeNode, anchor: Optional[Box]) -> Optional[Box]:
        """The anchor box of the operands, in their coordinates."""
        rules = node.entry.rules
        if not node.children:
            return None
        if not rules.keeps_shape:
            own = self.band(node, 0.0)
            anchor = own if anchor is None else anchor.union(own)
        if anchor is None:
            return None
        kind = rules.bbox.kind
        if kind in ("union", "intersect", "subtract", "smooth_union", "smooth_intersect", "smooth_subtract",
                    "invert", "inflate", "onion"):
            return anchor
        if anchor.is_empty:
            return anchor
        if not anchor.is_bounded:
            return Box.everything(node.children[0].dim)
        x = anchor.intervals()
        if kind == "translate":
            return Box.from_intervals([a - b for a, b in zip(x, _vector(node, "v"))])
        if kind == "mirror":
            return Box.from_intervals(_reflect(x, _vector(node, "normal"), None))
        if kind == "mirror_line":
            return Box.from_intervals(_reflect(x, _vector(node, "normal"), _vector(node, "a")))
        if kind == "scale":
            k = _number(node, "k")
            return Box.from_intervals([a / k for a in x])
        if kind == "rotate":
            i, j = rules.bbox.args
            return Box.from_intervals(_rotate(x, i, j, _number(node, "angle"), -1))
        if kind == "repeat":
            period = _vector(node, "period")
            return Box(tuple(-_hi(p) / 2 for p in period), tuple(_hi(p) / 2 for p in period))
        if kind == "revolve":
            rho = iv.Interval.of(0.0, math.hypot(anchor.magnitude(0), anchor.magnitude(2)))
            return Box.from_intervals([rho - _number(node, "offset"), x[1]])
        if kind == "extrude":
            return Box.from_intervals(x[:2])
        if kind == "twist":
            rho = anchor.radius_y()
            return Box((-rho, anchor.lo[1], -rho), (rho, anchor.hi[1], rho))
        if kind == "deform":
            values = [iv.evaluate(item, x) for item in node.prepared_argument("map").items]
            return Box.from_intervals(values)
        raise AssertionError(kind)

    def _exactness(self, node: ShapeNode, rule, children: list[NodeAnalysis]) -> tuple[str, str]:
        kind = rule.kind
        if kind == "exact":
            return EXACT, EXACT
        if kind == "keep":
            return children[0].inside, children[0].outside
        if len(children) == 1 and kind in ("union", "intersect", "smooth"):
            return children[0].inside, children[0].outside
        ins = [c.inside for c in children]
        outs = [c.outside for c in children]
        if kind == "union":
            return worst(BOUND, *ins), worst(*outs)
        if kind == "intersect":
            return worst(*ins), worst(BOUND, *outs)
        if kind == "subtract":
            # a minus b = intersect(a, invert(b)): b's outside class counts inside.
            first, rest = children[0], children[1:]
            inside = worst(first.inside, *(c.outside for c in rest))
            return inside, worst(BOUND, first.outside, *(c.inside for c in rest))
        if kind == "smooth":
            return worst(BOUND, *ins, *outs), worst(BOUND, *ins, *outs)
        if kind == "invert":
            return children[0].outside, children[0].inside
        child = children[0]
        if kind == "inflate":
            r = _number(node, "r")
            both = worst(BOUND, child.inside, child.outside)
            if float(r.lo) > 0.0:
                return both, child.outside
            if float(r.hi) < 0.0:
                return child.inside, both
            if float(r.lo) == float(r.hi) == 0.0:
                return child.inside, child.outside
            return both, both
        if kind == "onion":
            both = worst(child.inside, child.outside)
            return worst(BOUND, both), both
        if kind == "revolve":
            profile = self.band(node.children[0], 0.0)
            crosses = profile.is_empty is False and profile.lo[0] + float(_number(node, "offset").lo) < 0.0
            if crosses:
                return worst(BOUND, child.inside), worst(BOUND, child.outside)
            return child.inside, child.outside
        if kind == "twist":
            k = _number(node, "k")
            if float(k.lo) == float(k.hi) == 0.0:
                return child.inside, child.outside
            return OVER, OVER
        if kind == "deform":
            top = _sup(self._deform_factor(node)[0])
            if top <= 1.0 + ROUNDING:
                return worst(BOUND, child.inside), worst(BOUND, child.outside)
            return OVER, OVER
        if kind == "repeat":
            factor, _ = self._repeat_factor(node, children[0], None)
            if factor == 1.0:
                return child.inside, child.outside
            return OVER, OVER
        raise AssertionError(kind)

    def _lipschitz(self, node: ShapeNode, rule, children: list[NodeAnalysis], anchor: Optional[Box]):
        """(L as written, L with corrected operands, own factor, explanation)."""
        kind = rule.kind
        raw_children = [c.lipschitz_expr for c in children]
        corrected_children = [self.corrected_l[id(c.node)] for c in children]
        if kind == "one":
            return ONE, ONE, None, ""
        if kind in ("keep", "max"):
            return _largest(raw_children), _largest(corrected_children), None, ""
        if kind == "twist":
            factor, explanation = self._twist_factor(node, anchor)
        elif kind == "deform":
            factor, explanation = self._deform_factor(node, anchor)
        elif kind == "repeat":
            value, explanation = self._repeat_factor(node, children[0], anchor)
            factor = None if value is None else Const(value)
        else:
            raise AssertionError(kind)
        if isinstance(factor, Const) and factor.value <= 1.0 + ROUNDING:
            # No overestimate from this node's own rule (k = 0, a contracting map, ...).
            return raw_children[0], corrected_children[0], None, ""
        return _times(raw_children[0], factor), _times(corrected_children[0], factor), factor, explanation

    def _twist_factor(self, node: ShapeNode, anchor: Optional[Box]) -> tuple[Optional[Expr], str]:
        # The surface of the twist lies within the operand's radius (turning about Y keeps it).
        region = self.band(node.children[0], 0.0)
        if anchor is not None:
            region = region.union(anchor)
        radius = region.radius_y()
        k_expr = node.prepared_argument("k")
        k = _mag(_number(node, "k"))
        if not math.isfinite(radius):
            return None, f"twist: its shape reaches infinitely far from the Y axis, so no Lipschitz bound exists"
        if math.isfinite(k):
            value = sigma_shear(k * radius)
            shown = f"k={_fmt(k)}" if isinstance(k_expr, Const) else f"k up to {_fmt(k)} over time"
            return Const(value), (f"twist({shown}) can overestimate distances by up to {value:.3g}x "
                                  f"(Lipschitz bound over its radius {radius:.2g})")
        # k unbounded over time: the bound at the current k, computed at run time.
        kr = apply("*", apply("abs", k_expr), Const(radius))
        value = apply("/", apply("+", kr, apply("sqrt", apply("+", Const(4.0), apply("*", kr, kr)))), Const(2.0))
        return value, (f"twist(k={to_glsl(k_expr, time='time')}): k is unbounded over time; it can overestimate "
                       f"distances by (kR + sqrt(4 + (kR)^2))/2 with R = {radius:.2g}, computed at run time")

    def _deform_factor(self, node: ShapeNode, anchor: Optional[Box] = None) -> tuple[Optional[Expr], str]:
        key = ("deform-factor", id(node), anchor)
        if key in self._solid:
            return self._solid[key]
        result = self._compute_deform_factor(node, anchor)
        self._solid[key] = result
        return result

    def _compute_deform_factor(self, node: ShapeNode, anchor: Optional[Box]) -> tuple[Optional[Expr], str]:
        dim = node.dim
        components = node.prepared_argument("map").items
        # 1. A global bound: the Jacobian over all of space (infinite intervals).
        _, jac = iv.jacobian(components, [iv.Interval.of(np.array([-INF]), np.array([INF])) for _ in range(dim)])
        global_bound = float(iv.spectral_bound(jac)[0])
        if math.isfinite(global_bound) and global_bound <= 1.0 + ROUNDING:
            return Const(global_bound), ""
        # 2. Over the region where the surface can be (and the anchor), cell by cell.
        target = self.band(node.children[0], 0.0)
        region, contained = self._deform_region(node, target)
        searched = self._solid.get(("deform-searched", id(node), target), region)
        if anchor is not None:
            region = region.union(anchor)
            searched = searched.union(anchor) if searched.is_bounded else searched
        box = region if region.is_bounded else searched
        if box.is_empty:
            return ONE, ""
        if not box.is_bounded:
            if math.isfinite(global_bound):
                return Const(global_bound), _deform_words(global_bound, "everywhere")
            return None, "deform: its map's Jacobian is unbounded where its surface can be; no Lipschitz bound exists"
        # The Jacobian is bounded over the box around the surface grown by a margin: there
        # segments from a point to the surface stay inside. Outside it, a guard (see
        # GuardedCorrection) steps by the distance to the box instead.
        margin = max(GUARD_MARGIN, GUARD_MARGIN_RELATIVE * max(h - l for l, h in zip(box.lo, box.hi)))
        # (a guard needs the surface inside the box; without one, no margin helps)
        grown = box.expand(margin) if contained else box
        regional = _jacobian_bound(components, grown)
        if math.isfinite(global_bound) and global_bound <= regional:
            return Const(global_bound), _deform_words(global_bound, "everywhere")
        if not math.isfinite(regional):
            return None, ("deform: its map's derivative is unbounded (a jump, or a parameter unbounded over time) "
                          "where its surface can be; no Lipschitz bound exists")
        self.regions[id(node)] = grown
        if contained:
            self.guards[id(node)] = (box, margin)
            where = f"over {grown}, around where its surface can be; outside it the distance to that box is used"
        else:
            where = (f"over {grown}, where its surface can be; its surface extends beyond |coordinates| <= "
                     f"{DEFORM_EXTENT:g}, and the bound is not guaranteed outside that box")
        return Const(regional), _deform_words(regional, where)

    def _repeat_factor(self, node: ShapeNode, child: NodeAnalysis, anchor: Optional[Box]) -> tuple[Optional[float], str]:
        inner = self.band(node.children[0], 0.0).union(self.solid(node.children[0], 0.0))
        period = _vector(node, "period")
        if inner.is_empty:
            return 1.0, ""
        half = [float(p.lo) / 2.0 for p in period]
        extent = [inner.magnitude(i) for i in range(node.dim)]
        shown = ", ".join(_fmt(float(p.lo)) for p in period)
        if any(e >= h for e, h in zip(extent, half)):
            return None, (f"repeat(period={shown}): the shape (box {inner}) does not fit in its cell, so it is cut "
                          "at the cell faces and its distance jumps there; no step factor makes it safe")
        if all(i in child.symmetric for i in range(node.dim)):
            return 1.0, ""
        if anchor is not None:
            return None, (f"repeat(period={shown}): the shape is not mirror-symmetric in its cell, so its distance "
                          "jumps at the cell faces, and an operator above it reads those values; no Lipschitz bound exists")
        ratio = max((h + e) / (h - e) for e, h in zip(extent, half))
        return ratio, (f"repeat(period={shown}) can overestimate distances by up to {ratio:.3g}x (the shape is not "
                       "mirror-symmetric in its cell: a neighbouring copy can be nearer than its own)")

    def _symmetry(self, node: ShapeNode, children: list[NodeAnalysis]) -> frozenset:
        """Axes i with f(p) = f(p with p_i negated) (used by repeat's rule)."""
        kind = node.entry.rules.bbox.kind
        dim = node.dim
        every = frozenset(range(dim))
        if kind in ("ball", "box", "torus", "cylinder", "capped_cylinder"):
            return every
        if kind in ("hull", "line"):
            names = [p.name for p in node.entry.params if p.type in ("vec2", "vec3")]
            points = [_constant_vector(node, n) for n in names]
            if any(p is None for p in points):
                return frozenset()
            out = set()
            for i in range(dim):
                mirrored = [tuple(-v if k == i else v for k, v in enumerate(p)) for p in points]
                if kind == "hull" and sorted(mirrored) == sorted(points):
                    out.add(i)
                if kind == "line" and all(_on_line(m, points[0], points[1]) for m in mirrored):
                    out.add(i)
            return frozenset(out)
        if kind == "plane":
            n = _constant_vector(node, "normal")
            return frozenset(i for i in range(3) if n is not None and n[i] == 0.0)
        if not children:
            return frozenset()
        inner = children[0].symmetric
        if kind in ("union", "intersect", "subtract", "smooth_union", "smooth_intersect", "smooth_subtract"):
            out = every
            for child in children:
                out = out & child.symmetric
            return out
        if kind in ("invert", "inflate", "onion", "scale", "repeat"):
            return inner
        if kind == "translate":
            v = _constant_vector(node, "v")
            return frozenset(i for i in inner if v is not None and v[i] == 0.0)
        if kind in ("mirror", "mirror_line"):
            n = _constant_vector(node, "normal")
            a = _constant_vector(node, "a") if kind == "mirror_line" else (0.0,) * dim
            if n is None or a is None:
                return frozenset()
            return frozenset(i for i in inner if n[i] == 0.0 or (abs(n[i]) == 1.0 and a[i] == 0.0))
        if kind == "rotate":
            i, j = node.entry.rules.bbox.args
            angle = _constant(node, "angle")
            others = frozenset(k for k in inner if k not in (i, j))
            if angle is None:
                return others
            quarter = angle / (math.pi / 2)
            if abs(quarter - round(quarter)) > 1e-12:
                return others
            if round(quarter) % 2 == 0:
                return others | frozenset(k for k in inner if k in (i, j))
            swapped = {i: j, j: i}
            return others | frozenset(k for k in (i, j) if swapped[k] in inner)
        if kind == "revolve":
            return frozenset({0, 2}) | (frozenset({1}) if 1 in inner else frozenset())
        if kind == "extrude":
            return frozenset({2}) | frozenset(k for k in inner if k in (0, 1))
        return frozenset()

    # --- diagnostics ----------------------------------------------------------------------

    def warn(self, message: str, node: SceneNode) -> None:
        key = (message, node.span)
        if key not in self.warned:
            self.warned.add(key)
            self.diagnostics.append(Diagnostic("warning", message, node.span))


def _fmt(value: float) -> str:
    return f"{value:g}"


def _deform_words(value: float, where: str) -> str:
    return f"deform can overestimate distances by up to {value:.3g}x (largest stretch of its map {where})"


def _on_line(point, a, b) -> bool:
    p, a, b = (np.asarray(v, dtype=np.float64) for v in (point, a, b))
    d = b - a
    t = np.dot(p - a, d) / np.dot(d, d)
    return float(np.linalg.norm(p - a - t * d)) <= 1e-12 * (1.0 + float(np.linalg.norm(p)))


def _reciprocal(expr: Expr) -> Expr:
    return apply("/", ONE, expr)


def _widen(box: Box) -> Box:
    """Outward rounding of a computed box (relative 1e-9): float64 errors never make it unsound."""
    if box.is_empty:
        return box
    return Box(tuple(v - 1e-9 * (1.0 + abs(v)) for v in box.lo), tuple(v + 1e-9 * (1.0 + abs(v)) for v in box.hi))


def _reflect(x: list, n: list, a: Optional[list]) -> list:
    """p - 2 ((p - a) . n) n over boxes (n of unit length)."""
    q = x if a is None else [xi - ai for xi, ai in zip(x, a)]
    dot = q[0] * n[0]
    for qi, ni in zip(q[1:], n[1:]):
        dot = dot + qi * ni
    two = iv.point(2.0)
    return [xi - two * dot * ni for xi, ni in zip(x, n)]


def _rotate(x: list, i: int, j: int, angle: iv.Interval, direction: int) -> list:
    """The box turned by +angle (direction +1: from the operand to the node) or -angle."""
    c = iv._cos(angle)
    s = iv._sin(angle)
    u, v = x[i], x[j]
    if direction > 0:
        new_u, new_v = c * u - s * v, s * u + c * v
    else:
        new_u, new_v = c * u + s * v, c * v - s * u
    # Any rotation keeps the distance from the centre of the plane.
    radius = math.hypot(float(u.magnitude), float(v.magnitude))
    disc = iv.Interval.of(-radius, radius)
    new_u = iv.Interval(np.maximum(new_u.lo, disc.lo), np.minimum(new_u.hi, disc.hi))
    new_v = iv.Interval(np.maximum(new_v.lo, disc.lo), np.minimum(new_v.hi, disc.hi))
    out = list(x)
    out[i], out[j] = new_u, new_v
    return out


def _meets(components, lo: np.ndarray, hi: np.ndarray, target: Box) -> np.ndarray:
    """Cells [lo, hi] (rows) whose image under the map may meet the target box."""
    coords = [iv.Interval(lo[:, k].copy(), hi[:, k].copy()) for k in range(lo.shape[1])]
    keep = np.ones(len(lo), dtype=bool)
    for axis, component in enumerate(components):
        value = iv.evaluate(component, coords)
        value_lo = np.broadcast_to(value.lo, keep.shape)
        value_hi = np.broadcast_to(value.hi, keep.shape)
        keep &= (value_hi >= target.lo[axis]) & (value_lo <= target.hi[axis])
    return keep


def _split(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every cell cut in half along every axis (2**dim children each)."""
    dim = lo.shape[1]
    mid = (lo + hi) / 2.0
    out_lo, out_hi = [], []
    for corner in range(1 << dim):
        cell_lo = lo.copy()
        cell_hi = hi.copy()
        for axis in range(dim):
            if corner >> axis & 1:
                cell_lo[:, axis] = mid[:, axis]
            else:
                cell_hi[:, axis] = mid[:, axis]
        out_lo.append(cell_lo)
        out_hi.append(cell_hi)
    return np.concatenate(out_lo), np.concatenate(out_hi)


def _jacobian_bound(components, box: Box) -> float:
    """sup over the box of ||J||_2, bounded cell by cell (a grid of cells over the box)."""
    dim = box.dim
    n = JACOBIAN_CELLS[dim]
    edges = [np.linspace(box.lo[k], box.hi[k], n + 1) for k in range(dim)]
    grids_lo = np.meshgrid(*[e[:-1] for e in edges], indexing="ij")
    grids_hi = np.meshgrid(*[e[1:] for e in edges], indexing="ij")
    # Cells share faces exactly (the same edge values), so they cover the box.
    coords = [iv.Interval(g_lo.ravel(), g_hi.ravel()) for g_lo, g_hi in zip(grids_lo, grids_hi)]
    _, jac = iv.jacobian(components, coords)
    return float(np.max(iv.spectral_bound(jac)))


def analyse(scene: Scene) -> SceneAnalysis:
    """The analysis of every node of the scene, its local corrections and its warnings."""
    analyser = _Analyser(scene)
    analyser.analyse(scene.root, None, True)
    nodes = [analyser.results[id(n)] for n in walk(scene.root)]
    # Warnings at the operators that degrade the field, with where their correction happens.
    for result in nodes:
        node = result.node
        if not isinstance(node, ShapeNode):
            continue
        if result.explanation:
            analyser.warn(result.explanation + _correction_words(analyser, scene, node), node)
    result = SceneAnalysis(scene, nodes, analyser.results, analyser.local, analyser.diagnostics)
    _marcher_warning(result)
    return result


def _marcher_warning(result: SceneAnalysis) -> None:
    """A warning at ``marcher(step_factor: ...)`` when the policy it names is not safe."""
    marcher = result.scene.settings.marcher
    policy = marcher.step_factor
    if policy == "auto" or result.scene.dim == 2:
        return
    warning = result.step_factor(policy).warning
    if warning:
        span = marcher.span or result.scene.root.span
        result.diagnostics.append(Diagnostic("warning", warning, span))


def _correction_words(analyser: _Analyser, scene: Scene, node: ShapeNode) -> str:
    """Where and by how much the distances of an overestimating node are corrected."""
    if analyser.results[id(node)].lipschitz_expr is None:
        return ""
    policy = scene.settings.marcher.step_factor
    if scene.dim == 2:
        # No marcher: the field view draws the raw field; only the sdf target corrects.
        policy = "auto"
    if policy == "global":
        root = analyser.results[id(scene.root)].lipschitz_expr
        if isinstance(root, Const):
            return f"; marcher(step_factor: global) scales every step by {1.0 / max(root.value, 1.0):.2g}"
    elif policy != "auto":
        return f"; marcher(step_factor: {float(policy):g}) scales every step by {float(policy):g}"
    # The nearest ancestor-or-self that carries a local correction.
    path = _path_to(scene.root, node)
    for candidate in reversed(path):
        if id(candidate) in analyser.local:
            factor = analyser.local[id(candidate)]
            if isinstance(factor, GuardedCorrection):
                amount = f"{factor.value:.2g} within its guard box"
            else:
                amount = f"{factor.value:.2g}" if isinstance(factor, Const) else "1/L at run time"
            where = " in sceneSDF (--target sdf); the field view draws the raw field" if scene.dim == 2 else ""
            if candidate is node:
                return f"; its distances are scaled by {amount}{where}"
            label = candidate.entry.name if isinstance(candidate, ShapeNode) else "tagged shape"
            return (f"; the distances of the enclosing {label} at {candidate.span.line}:{candidate.span.column} "
                    f"are scaled by {amount}{where}")
    return ""


def _path_to(root: SceneNode, target: SceneNode) -> list[SceneNode]:
    """The nodes from the root down to ``target`` (iteratively)."""
    stack = [(root, [root])]
    while stack:
        current, path = stack.pop()
        if current is target:
            return path
        children = (current.shape,) if isinstance(current, Material) else current.children
        for child in children:
            stack.append((child, path + [child]))
    return []


# --- documentation: docs/analysis.md (written by `python -m sdflang.docs`) -----------------------

_DOC_INTRO = """# The exactness and Lipschitz analysis

sdflang knows how good its distance field is. For every node of a scene, `sdflang.analysis`
computes, from rules stated next to each entry in `sdflang/catalogue.py` (the table below):

- its **class**, inside and outside the shape: `exact` (the true signed Euclidean distance),
  `bound` (never larger than the true distance, right sign: safe to march at full step) or
  `overestimate` (can be larger: a full step can jump through the surface);
- **L**, an upper bound of its Lipschitz constant in the form a marcher needs:
  |f(p) - f(q)| <= L |p - q| for every point p and every q on the node's surface, so
  |f(p)| <= L d(p, surface) and f / L is a bound. L is 1 for exact and bound fields;
- a **bounding box**, by interval arithmetic over the parameters (infinite where the shape
  is: planes, lines, cylinders, `repeat`, `invert`).

`sdflang check SCENE` prints a warning at each operator that degrades the field, e.g.

    scene.sdf:2:1: warning: twist(k=10) can overestimate distances by up to 3.73x (Lipschitz bound over its radius 0.35); its distances are scaled by 0.27

and `sdflang check SCENE --json` reports `exactness`, `lipschitz`, `step_factor`,
`global_step_factor`, `sdf` (what the generated `sceneSDF` is: exact, bound, corrected), `bbox`,
`diagnostics` and `nodes` (op, line, column, exactness inside/outside, lipschitz, bbox, correction).

## Local correction and step policies

Where a subtree overestimates, the generated `sceneSDF` divides its distance by its own L
before it is combined with the rest (lines tagged `Lipschitz correction` in the GLSL), so the
exact parts of a scene keep full steps. A factor is placed only where it cannot change the
shape: below `inflate`, `onion` and the smooth combinators (which read distance values, not
only their sign) the correction waits for the first node above them where it can be applied.
The marcher setting `step_factor` chooses:

- `auto` (default): the local correction; every step is the full corrected distance;
- `global`: no local correction; every step is multiplied by 1/L of the whole scene (the
  thesis's factor k of chapter 6, computed instead of chosen by eye);
- a number: no local correction, that factor; a number larger than 1/L is accepted with a
  warning that artefacts are expected.

`analysis.analyse(scene)` returns a `SceneAnalysis`; the shader calls
`step_factor(policy)` and `corrections(policy)` (see the module's docstring).

## The rules that need a derivation

**Union, intersection, subtraction, inversion.** The union of exact shapes is exact outside
(the nearest operand is the nearest surface) and a bound inside (min ignores the overlap);
the intersection is the other way round; `invert` swaps inside and outside; `subtract(a, b)`
is `intersect(a, invert(b))`. L is the largest of the operands' (min and max of L-Lipschitz
functions are L-Lipschitz).

**Smooth combinators.** The polynomial smooth min has partial derivatives >= 0 that sum to 1,
so L is the operands' largest; the fillet moves the surface, so the class is a bound. The
blend lowers min by at most k/4 per operand: the bounding box grows by (n-1) k/4.

**Inflate and onion** keep exactness on the side the surface moves away from (f - r with r > 0:
outside; onion: outside the shell) and give bounds on the other side.

**Revolve** maps p to (|p.xz| - offset, y): 1-Lipschitz, so L is kept. It is exact only if the
profile's surface lies at u >= -offset: profile points past the axis do not exist in 3D (the
revolved shape only reads r = |p.xz| >= 0), so a nearest profile point there is nearer than
any real surface point: a bound, not the distance.

**Repeat** folds space into the cell around the origin. If the operand lies inside its cell and
is mirror-symmetric in every repeated axis (tracked structurally: spheres, boxes, tori,
centred segments, rotations by multiples of pi/2, ...), the folded copy is always the nearest
(for p and q in the cell, |p_i| and |q_i| <= c/2 give c - |p_i| - |q_i| >= ||p_i| - |q_i||):
the operand's class and L are kept. An asymmetric operand with extent e from the cell centre
(e < c/2) can have a neighbouring copy nearer than its own: per axis the ratio is at most
(c/2 + e) / (c/2 - e), which is L. An operand that leaves its cell is cut at the cell faces and
its distance jumps there: no step factor makes it safe (a warning says so).

**Twist.** `twist(s, k)` reads s at T(p), the point turned back by -k y about Y. T keeps y
and the distance r from the axis. For p anywhere and q on the twisted surface (within radius R
of the axis, R the radial extent of s's surface box — the twisted shape's own radius), turn both
by the same angle -k y_p (an isometry): then T(p) - T(q) differs from p - q only in q's
horizontal part, turned by k (y_p - y_q), which moves it by at most k R |Δy|. With h the
horizontal distance, |T(p) - T(q)|² <= Δy² + (h + kR |Δy|)²: the shear [[1, 0], [kR, 1]] applied
to (|Δy|, h). Its largest singular value is

    L = (kR + sqrt(4 + (kR)^2)) / 2,

so |f(p) - f(q)| <= L_s L |p - q|. The often-quoted sqrt(1 + (kR)²) is the norm of the shear's
first column only, smaller than L (1.41 against 1.62 at kR = 1, 3.60 against 3.73 at kR = 3.46): unsafe. Only q needs to be
within radius R, which is why the bound holds for points p far from the axis too; when an
operator above reads the twist at other points (inflate, smooth blends), R covers those.

**Deform.** `deform(s, g)` reads s at g(p): L <= L_s sup ||J_g||. The Jacobian is built by
forward differentiation of the map's expression (the chain rule node by node, in
`sdflang/interval.py`) and bounded by interval arithmetic, cell by cell, with ||J||_2 <=
||M||_2 for M_ij = max |J_ij| over the cell (never larger than the Frobenius norm). Over all of
space first (infinite intervals: e.g. `(x, y + 0.1 sin(10 x), z)` has sup ||J|| = 1.618
everywhere); where that is unbounded, over the region where the surface can be: a branch and
bound keeps the cells of [-4, 4]^n whose image meets the operand's box, and cells reaching to
infinity show whether the surface is contained. Contained: the Jacobian is bounded over the
surface's box grown by a margin, every segment from a point of that grown box to the surface
stays inside it, and outside it the correction uses the distance to the surface's box (a
guard box, `dGuard` in the GLSL): a bound everywhere. Not contained (the thesis's figure 5.15
has a blob near (0, n) for every integer n): the bound is computed over |coordinates| <= 4
and a warning says it is not guaranteed beyond.

**Time.** Parameters that depend on `time` are bounded over all time by interval arithmetic
(sin and cos of time lie in [-1, 1]). Where a bound is infinite over time (`twist(s, time)`),
the correction is an expression on `iTime`: L is computed at run time from the current k.

## Tightness

The tests (`tests/test_analysis_numerics.py`) compare every entry, every example and random
compositions with surfaces found by brute force (grid sign changes bisected), and report the
sampled maximum of |f(p)| / d(p) and |f(p) - f(q)| / |p - q| over L. Measured:

| field | L | sampled max / L |
| --- | --- | --- |
| twist of figure 5.27 (k = 10, R = 0.346) | 3.732 | 0.74 |
| `twist(box((0.3, 0.2, 0.05)), k)`, k = 2, 5, 20 | 1.349, 2.017, 6.243 | 0.98, 0.91, 0.96 |
| deform of figure 5.15, over its region \\|y\\| <= 4 | 12.57 | 1.00 |
| `deform(sphere(0.2), (x, y + 0.1 sin(10 x), z))` | 1.618 | 0.92 |
| `deform(box(0.2), (x (1 + 0.5 y), y, z))` (guard box) | 1.230 | 0.92 |
| `deform(torus(0.25, 0.06), (x, 2 y, z))` | 2.000 | 1.00 |

## The rules of every entry
"""


def analysis_markdown(generated_note: str = "") -> str:
    """docs/analysis.md: the analysis explained, and the rules table generated from the catalogue."""
    from .catalogue import ENTRIES

    lines = [_DOC_INTRO.rstrip("\n"), ""]
    if generated_note:
        lines[0] = lines[0].replace("\n\nsdflang knows", f"\n\n<!-- {generated_note} -->\n\nsdflang knows", 1)
    lines += ["Each rule is a kind from the vocabulary `sdflang.analysis` implements, with its reason.",
              "\"keeps shape\": whether a factor on an operand's distance leaves this node's shape unchanged",
              "(where a local correction may be placed).", ""]
    header = ["entry", "exactness", "Lipschitz bound", "bounding box", "keeps shape"]
    lines += ["| " + " | ".join(header) + " |", "|" + "|".join(" --- " for _ in header) + "|"]
    for entry in ENTRIES:
        rules = entry.rules
        cells = [f"`{entry.signature}` ({entry.dim}D)"]
        for rule in (rules.exactness, rules.lipschitz, rules.bbox):
            cells.append(f"**{rule.kind}**: {rule.reason}".replace("|", "\\|"))
        cells.append("yes" if rules.keeps_shape else "no")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
