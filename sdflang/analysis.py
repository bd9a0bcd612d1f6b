"""The exactness and Lipschitz analysis: how good is each node's distance, and how to march it.

For every node of a checked scene the analysis computes, from the rules each catalogue
entry declares (:class:`sdflang.rules.Rules`, one line of reason each; the table is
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
(and, where its solid lies in a bounded box, never taken below the distance to that box:
``BoxedCorrection``, so the correction stays local) before it is combined with the rest (:meth:`SceneAnalysis.corrections`, through the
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
    result.corrections("auto")                # {id(node): Correction} for emit_scene_functions and
                                              # reference.distance (sdflang.corrections): a
                                              # ScaledCorrection (1/L, maybe on time) or a
                                              # GuardedCorrection (deforms, see below)
    result.corrections("global")              # {} (and for a number: {})
    result.step_factor("auto")                # StepFactor(value=1.0, warning=None)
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
from dataclasses import dataclass, replace
from types import MappingProxyType
from typing import Mapping, Optional, Union

from . import deform_search, float32_range
from .camera_warnings import camera_warnings
from .boxes import Box, sup, vector, widen
from .corrections import BoxedCorrection, Correction, GuardedCorrection, ScaledCorrection, TwistCorrection
from .deform_search import Budget, DeformRegion
from .diagnostics import Diagnostic
from .expr import Const, Expr, apply
from .fast_init import fast_frozen_init
from .rules import BOUND, EXACT, ONE, OVER, ROUNDING, Rules, varies_over, worst
from .scene import Material, Scene, SceneNode, ShapeNode, walk

# The margin around a deform's surface box over which its Jacobian is bounded (outside it
# the guard applies): the larger of an absolute and a relative size.
GUARD_MARGIN = 0.05
GUARD_MARGIN_RELATIVE = 0.25


# --- results --------------------------------------------------------------------------------


@fast_frozen_init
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
        return sup(self.lipschitz_expr)

    @property
    def exactness(self) -> str:
        return worst(self.inside, self.outside)

    @property
    def span(self):
        return self.node.span

    @property
    def op(self) -> str:
        return self.node.entry.name if isinstance(self.node, ShapeNode) else "@ id"


@dataclass(frozen=True)
class StepFactor:
    """The factor on every marching step (None: no constant one exists), and why it is unsafe."""

    value: Optional[float]
    warning: Optional[str] = None


Policy = Union[str, float, int]


@dataclass(frozen=True)
class SceneAnalysis:
    """The analysis stage's product, computed once per compile and read by every target."""

    scene: Scene
    nodes: tuple[NodeAnalysis, ...]
    by_id: Mapping[int, NodeAnalysis]
    # Local corrections (policy auto): id(node) -> Correction (sdflang.corrections).
    local: Mapping[int, Correction]
    diagnostics: tuple[Diagnostic, ...]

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

    def _global_factor(self) -> Optional[float]:
        expr = self.root.lipschitz_expr
        if isinstance(expr, Const):
            return 1.0 / max(expr.value, 1.0)
        return None

    def step_factor(self, policy: Policy = "auto") -> StepFactor:
        if policy == "auto":
            unbounded = any(a.lipschitz_expr is None for a in self.nodes)
            warning = ("the scene's Lipschitz bound is unbounded (see the warnings); no step factor makes it safe"
                       if unbounded else None)
            return StepFactor(1.0, warning)
        value = self._global_factor()
        if policy == "global":
            warning = None
            if self.root.lipschitz_expr is None:
                warning = "the scene's Lipschitz bound is unbounded; no global step factor makes it safe"
            elif value is None:
                warning = ("the scene's Lipschitz bound grows without limit over time, so no constant global "
                           "factor exists; the shader uses the local correction instead")
            return StepFactor(value, warning)
        number = float(policy)
        if not number > 0.0:
            raise ValueError(f"a step factor must be a positive number, got {policy!r}")
        warning = None
        safe = value if value is not None else 0.0
        if value is None or number > value * (1 + 1e-12):
            shown = f"{safe:.3g}" if value is not None else "none (unbounded or time-dependent L)"
            warning = (f"step factor {number:g} is larger than the safe one ({shown}): "
                       "expect artefacts (rays through thin parts, landing inside)")
        return StepFactor(number, warning)

    def marched_policy(self) -> tuple[Policy, float]:
        """The policy and step factor the ``shadertoy`` target marches a 3D scene with: the
        scene's ``marcher(step_factor: ...)``, or ``auto`` (local corrections, factor 1) where
        that gives no constant factor (sdflang.march_plan.plan_shadertoy)."""
        setting = self.scene.settings.marcher.step_factor
        step = self.step_factor(setting)
        return ("auto", 1.0) if step.value is None else (setting, step.value)

    def sdf_exactness(self, policy: Policy = "auto") -> str:
        """What the generated sceneSDF is: exact, bound, corrected (a bound by local
        correction), or overestimate (policy global/number: the marcher's factor handles it)."""
        root = self.root
        if root.lipschitz <= 1.0:
            return root.exactness
        if policy == "auto" and all(a.lipschitz_expr is not None for a in self.nodes):
            return "corrected"
        return OVER

    def relax_certified(self, policy: Policy = "auto") -> bool:
        """Whether the shadertoy target may over-relax (marcher(relax: ...)): every step is the
        full value (factor 1) of a field that is a bound."""
        return self.step_factor(policy).value == 1.0 and self.sdf_exactness(policy) in (EXACT, BOUND, "corrected")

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
                    "correction": _json_number(self.local[id(a.node)].value) if id(a.node) in self.local else None,
                }
                for a in self.nodes
            ],
        }


def _json_number(value: float):
    return round(value, 6) if math.isfinite(value) else None


# --- the analyser -------------------------------------------------------------------------


class _Analyser:
    """Walks the scene once, applying each entry's declared rules (:mod:`sdflang.rules`); the
    rule implementations call back for boxes (:meth:`solid`, :meth:`band`) and the deform and
    repeat factors, which are cached here."""

    def __init__(self, scene: Scene):
        self.scene = scene
        self._solid: dict = {}
        self._band: dict = {}
        self._cache: dict = {}
        self.results: dict = {}
        self.local: dict = {}
        self.diagnostics: list[Diagnostic] = []
        self.warned: set = set()
        # deform nodes: the box within which their L holds; and, where the surface is
        # known to lie inside a box, that box and the margin of the guard.
        self.regions: dict = {}
        self.guards: dict = {}
        # deform nodes: the work each may still do (sdflang.deform_search).
        self.budgets: dict = {}
        # L of each node with its operands corrected where they could be.
        self.corrected_l: dict = {}

    # --- bounding boxes at a level c >= 0 ------------------------------------------------
    #
    # solid(n, c) contains {p : f(p) <= c}, band(n, c) contains {p : |f(p)| <= c}.

    def solid(self, node: SceneNode, c: float) -> Box:
        if c < 0.0:
            c = 0.0
        key = (id(node), c)
        box = self._solid.get(key)
        if box is None:
            if isinstance(node, Material):
                box = self.solid(node.shape, c)
            else:
                rule = node.entry.rules.bbox
                box = rule.implementation(self, node, c, True, rule.args)
            box = self._solid[key] = widen(box)
        return box

    def band(self, node: SceneNode, c: float) -> Box:
        c = max(c, 0.0)
        key = (id(node), c)
        if key not in self._band:
            self._band[key] = widen(self._box(node, c, solid=False).intersect(self.solid(node, c)))
        return self._band[key]

    def _box(self, node: SceneNode, c: float, solid: bool) -> Box:
        if isinstance(node, Material):
            return self.solid(node.shape, c) if solid else self.band(node.shape, c)
        rule = node.entry.rules.bbox
        return rule.implementation(self, node, c, solid, rule.args)

    def child_box(self, node: ShapeNode, c: float, solid: bool, index: int = 0) -> Box:
        child = node.children[index]
        return self.solid(child, c) if solid else self.band(child, c)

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
        key = id(node)
        if node.children:
            # (No anchor reaches the operands of a node that keeps its shape and is read nowhere else.)
            child_anchor = self._child_anchor(node, anchor) if anchor is not None or not keeps else None
            analyse = self.analyse
            children = [analyse(child, child_anchor, scalable and keeps) for child in node.children]
            limited = any(c.region_limited for c in children)
        else:
            children, limited = [], False
        rule = rules.exactness
        inside, outside = rule.rule_kind.implementation(self, node, children, rule.args)
        rule = rules.lipschitz
        raw, corrected_in, factor, explanation = rule.rule_kind.implementation(self, node, children, anchor, rule.args)
        rule = rules.symmetry
        symmetric = frozenset(rule.rule_kind.implementation(self, node, children, rule.args))
        region = self.regions.get(key)
        limited = limited or (region is not None and raw is not None)
        result = NodeAnalysis(node, inside, outside, raw, self.solid(node, 0.0), factor, explanation, symmetric,
                              region, limited)
        self.results[key] = result
        # The L of this node given that its operands were corrected where they could be.
        self.corrected_l[key] = corrected_in
        if scalable and corrected_in is not None and (corrected_in.value if type(corrected_in) is Const
                                                      else sup(corrected_in)) > 1.0:
            factor = _reciprocal(corrected_in)
            # A Lipschitz bound that depends on the point (the entry's local rule), divided by
            # instead of the global L where the entry has one and it applies.
            bound = (rules.local.implementation(self, node, children, anchor, rules.local.args)
                     if rules.local is not None and id(node) not in self.guards else None)
            if id(node) in self.guards:
                box, margin = self.guards[id(node)]
                self.local[id(node)] = GuardedCorrection(factor, sup(factor), box.lo, box.hi, margin)
            elif result.bbox.is_bounded and not result.bbox.is_empty:
                # Corrections stay local: never below the distance to the box that holds the
                # node's solid, so empty space around it is crossed at full speed. The box is grown
                # by a margin, so that near the surface (where normals and hit tests read the field)
                # the value is d / L alone, never a mix of it and a face of the box.
                grown = result.bbox.expand(_box_margin(result.bbox))
                self.local[id(node)] = (BoxedCorrection(factor, sup(factor), grown.lo, grown.hi) if bound is None
                                        else TwistCorrection(factor, sup(factor), bound, grown.lo, grown.hi))
            else:
                self.local[id(node)] = (ScaledCorrection(factor, sup(factor)) if bound is None
                                        else TwistCorrection(factor, sup(factor), bound))
            self.corrected_l[id(node)] = ONE
        elif key in self.guards and not scalable:
            # No guard where an operator above reads the values: the bound holds near the surface.
            self.warn(f"deform: an operator above it reads its distances, so its bound holds only within "
                      f"{self.regions[id(node)]}", node)
        budget = self.budgets.get(key)
        if budget is not None and budget.exhausted:
            self.warn("deform: " + deform_search.budget_words(node.prepared_argument("map").items), node)
        return result

    def _child_anchor(self, node: ShapeNode, anchor: Optional[Box]) -> Optional[Box]:
        """The anchor box of the operands, in their coordinates (the entry's anchor rule)."""
        rules = node.entry.rules
        if not node.children:
            return None
        if not rules.keeps_shape:
            own = self.band(node, 0.0)
            anchor = own if anchor is None else anchor.union(own)
        if anchor is None:
            return None
        return rules.anchor.implementation(self, node, anchor, rules.anchor.args)

    # --- deform: where the surface can be, and its map's stretch there --------------------

    def budget(self, node: ShapeNode) -> Budget:
        return self.budgets.setdefault(id(node), Budget(deform_search.WORK_BUDGET))

    def deform_region(self, node: ShapeNode, target: Box) -> DeformRegion:
        key = ("deform", id(node), target)
        if key not in self._cache:
            components = node.prepared_argument("map").items
            self._cache[key] = deform_search.search(components, target, node.dim, self.budget(node))
        return self._cache[key]

    def deform_factor(self, node: ShapeNode, anchor: Optional[Box] = None) -> tuple[Optional[Expr], str]:
        key = ("deform-factor", id(node), anchor)
        if key not in self._cache:
            self._cache[key] = self._compute_deform_factor(node, anchor)
        return self._cache[key]

    def _compute_deform_factor(self, node: ShapeNode, anchor: Optional[Box]) -> tuple[Optional[Expr], str]:
        dim = node.dim
        components = node.prepared_argument("map").items
        # 1. A global bound: the Jacobian over all of space (infinite intervals).
        global_bound = deform_search.global_jacobian_bound(components, dim)
        if math.isfinite(global_bound) and global_bound <= 1.0 + ROUNDING:
            return Const(global_bound), ""
        # 2. Over the region where the surface can be (and the anchor), cell by cell.
        target = self.band(node.children[0], 0.0)
        found = self.deform_region(node, target)
        if not found.known:
            # The search met no cell of its cube, but cells beyond it may hold the surface:
            # nothing is known about where it is, so only a bound over all of space holds.
            if math.isfinite(global_bound):
                return Const(global_bound), _deform_words(
                    global_bound, f"everywhere; its surface lies beyond |coordinates| <= {found.extent:g}")
            return None, (f"deform: its surface lies beyond |coordinates| <= {found.extent:g}, where the search "
                          "for it stopped, and its map's Jacobian is unbounded over all of space; "
                          "no Lipschitz bound exists")
        region, contained, searched = found.box, found.contained, found.searched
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
        regional = deform_search.jacobian_bound(components, grown, self.budget(node))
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
                     f"{found.extent:g}, and the bound is not guaranteed outside that box")
        return Const(regional), _deform_words(regional, where)

    # --- repeat ----------------------------------------------------------------------------

    def repeat_factor(self, node: ShapeNode, child: NodeAnalysis, anchor: Optional[Box]) -> tuple[Optional[float], str]:
        inner = self.band(node.children[0], 0.0).union(self.solid(node.children[0], 0.0))
        period = vector(node, "period")
        if inner.is_empty:
            return 1.0, ""
        # A finite repeat with one copy along an axis does not fold that axis: the shape need not
        # fit there, nor be symmetric in it.
        counts = vector(node, "count") if any(name == "count" for name, _ in node.prepared) else None
        axes = [i for i in range(node.dim) if counts is None or float(counts[i].hi) > 1.0]
        half = [float(period[i].lo) / 2.0 for i in axes]
        extent = [inner.magnitude(i) for i in axes]
        lows = [_fmt(_low_end(p)) for p in period]
        shown = "period=" + (lows[0] if len(set(lows)) == 1 else ", ".join(lows))
        if any(float(p.lo) != float(p.hi) for p in period):
            shown = shown.replace("=", " down to ", 1) + " " + varies_over(node.prepared_argument("period"))
        if any(e >= h for e, h in zip(extent, half)):
            return None, (f"repeat({shown}): the shape (box {inner}) does not fit in its cell, so it is cut "
                          "at the cell faces and its distance jumps there; no step factor makes it safe")
        if all(i in child.symmetric for i in axes):
            return 1.0, ""
        if anchor is not None:
            return None, (f"repeat({shown}): the shape is not mirror-symmetric in its cell, so its distance "
                          "jumps at the cell faces, and an operator above it reads those values; no Lipschitz bound exists")
        ratio = max((h + e) / (h - e) for e, h in zip(extent, half))
        return ratio, (f"repeat({shown}) can overestimate distances by up to {ratio:.3g}x (the shape is not "
                       "mirror-symmetric in its cell: a neighbouring copy can be nearer than its own)")

    # --- diagnostics ----------------------------------------------------------------------

    def warn(self, message: str, node: SceneNode) -> None:
        key = (message, node.span)
        if key not in self.warned:
            self.warned.add(key)
            self.diagnostics.append(Diagnostic("warning", message, node.span))


def _fmt(value: float) -> str:
    return f"{value:g}"


def _low_end(value) -> float:
    """An interval's low end as a diagnostic shows it: an end that is only interval arithmetic's
    rounding away from 0 (0.5 + 0.5 sin(time) gives -4.4e-16) is 0."""
    lo, hi = float(value.lo), float(value.hi)
    return 0.0 if abs(lo) <= 1e-9 * max(abs(hi), abs(lo) if lo == hi else 0.0) else lo


def _deform_words(value: float, where: str) -> str:
    return f"deform can overestimate distances by up to {value:.3g}x (largest stretch of its map {where})"


def _box_margin(box: Box) -> float:
    """How much a BoxedCorrection's box is grown: the guard margin, or 5 % of the box's largest side."""
    return max(GUARD_MARGIN, 0.05 * max(h - l for l, h in zip(box.lo, box.hi)))


def _reciprocal(expr: Expr) -> Expr:
    return apply("/", ONE, expr)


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
    ranges = float32_range.check(scene)
    boxes = {key: result.bbox for key, result in analyser.results.items()}
    ranges += float32_range.extent_warnings(walk(scene.root), boxes, {d.span for d in ranges})
    analyser.diagnostics.extend(ranges)
    result = SceneAnalysis(scene, tuple(nodes), MappingProxyType(analyser.results), MappingProxyType(analyser.local),
                           tuple(analyser.diagnostics))
    from .form_warnings import form_warnings  # the forms' builders read the analysis's boxes and classes

    return replace(result, diagnostics=result.diagnostics + _marcher_warnings(result) + form_warnings(result)
                   + camera_warnings(result))


def _marcher_warnings(result: SceneAnalysis) -> tuple[Diagnostic, ...]:
    """A warning at ``marcher(step_factor: ...)`` when the policy it names is not safe."""
    marcher = result.scene.settings.marcher
    policy = marcher.step_factor
    if result.scene.dim == 2:
        return ()
    span = marcher.span or result.scene.root.span
    found = []
    relax = dict(marcher.extra).get("relax", "auto")
    if relax != "auto" and float(relax) > 1.0 and not result.relax_certified(policy):
        found.append(Diagnostic("warning", f"marcher(relax: {float(relax):g}) needs every step to be the full value of "
                                "a bound (step_factor: auto, and no part that overestimates uncorrected); "
                                "the march does not over-relax", span))
    if policy == "auto":
        return tuple(found)
    warning = result.step_factor(policy).warning
    if warning:
        found.insert(0, Diagnostic("warning", warning, span))
    return tuple(found)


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
            elif isinstance(factor, TwistCorrection):
                # A rate unbounded over time leaves 1/L no floor above 0 (its sup is no floor at all).
                amount = "1 / its local bound at each point" + (
                    f", at least {factor.value:.2g}" if isinstance(factor.factor, Const) else "")
            else:
                amount = f"{factor.value:.2g}" if isinstance(factor.factor, Const) else "1/L at run time"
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
computes, from rules declared on each entry in `sdflang/catalogue.py` (objects of `sdflang/rules.py`; the table below):

- its **class**, inside and outside the shape: `exact` (the true signed Euclidean distance),
  `bound` (never larger than the true distance, right sign: safe to march at full step) or
  `overestimate` (can be larger: a full step can jump through the surface);
- **L**, an upper bound of its Lipschitz constant in the form a marcher needs:
  |f(p) - f(q)| <= L |p - q| for every point p and every q on the node's surface, so
  |f(p)| <= L d(p, surface) and f / L is a bound. L is 1 for exact and bound fields;
- a **bounding box**, by interval arithmetic over the parameters (infinite where the shape
  is: planes, lines, cylinders, `repeat`, `invert`).

`sdflang check SCENE` prints a warning at each operator that degrades the field, e.g.

    scene.sdf:2:1: warning: twist(k=10) can overestimate distances by up to 3.73x (Lipschitz bound over its radius 0.35); its distances are scaled by 1 / its local bound at each point, at least 0.27

and `sdflang check SCENE --json` reports `exactness`, `lipschitz`, `step_factor`,
`global_step_factor`, `sdf` (what the generated `sceneSDF` is: exact, bound, corrected), `bbox`,
`diagnostics` and `nodes` (op, line, column, exactness inside/outside, lipschitz, bbox, correction).

## Local correction and step policies

Where a subtree overestimates, the generated `sceneSDF` divides its distance by its own L
before it is combined with the rest (lines tagged `Lipschitz correction` in the GLSL), so the
exact parts of a scene keep full steps. Where the subtree's solid lies in a bounded box, the
corrected distance is never taken below the signed distance to that box (`dBoxed`:
max(d / L, box distance), both bounds, the surface inside the box), so empty space around a
corrected part is crossed at full speed. A factor is placed only where it cannot change the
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

## Culling: what a bounding volume hierarchy does to the field

With `marcher(form: tree)` a `union` or `smooth_union` of 8 or more operands is evaluated
through a bounding volume hierarchy built from the operands' boxes (`sdflang/bvh.py`): a group
of operands is skipped where the distance to its box is at least the distance found so far
(plus the blend radius k for a smooth union, whose groups keep the order written). The boxes
hold the operands' surfaces, so:

- outside every solid, an exact operand is at least as far as its box: a skipped group could
  not have lowered the result, and the culled field equals the flat one (tested to 1e-5 at
  10^5 points against the flat GLSL and the float64 reference);
- inside a solid, groups are skipped once the value so far is negative: the sign stays, the
  depth can be smaller, which is what the union's interior already is (a bound);
- a bound or corrected operand can be below its box distance: the culled field then lies
  between the flat field and the true distance, still a bound with the same surface.

The classes reported above stay true for the culled field. The form changes no reported value;
operands with an infinite box (planes) are evaluated first, outside the hierarchy.

With `marcher(form: grid)`, and with the default `marcher(form: auto)` in the Shadertoy shader
(`--target sdf` and 2D scenes stay flat there: their values are read as the field; and unions of
fewer than 200 operands, where the grid did not pay on llvmpipe), a `union` of
16 or more constant, exact operands is evaluated through a grid of cells over their boxes (`sdflang/cull_grid.py`): each cell lists the
operands whose box comes near it and keeps a margin, at most the distance from the cell to the
box of every operand it leaves out. The field is `min(flat, margin)` exactly: the flat field
wherever it is below the margin (near every surface and inside every solid) and a lower bound
of the distance elsewhere, so sphere tracing stays sound though the field jumps at cell
borders (tested against the flat GLSL and the float64 field at 10^5 points). The reported
classes describe the flat field, which the grid equals near the surface. The grids of a shader
hold at most 4,000 vec4 of data (64,000 bytes): drivers keep constant arrays as constant data
only within such a space (Mesa: the fragment shader's uniform space, 16,384 numbers on llvmpipe;
Direct3D 11: 4,096 vec4), and past it Mesa's link took minutes. The operands of a union past
that are lines of code after the grids, through a bounding volume hierarchy as in the tree form:
they are exact outside, so a group skipped where its box is at least the value so far could not
have lowered it: outside every solid the field is still `min(flat, margin)` of the grids kept;
inside one the sign stays and the depth can be smaller (a bound, as in the tree form).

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
infinity show whether the surface is contained. "No cell of the cube" never means "absent":
while the cube holds none and the cells beyond it may, the cube grows (8 times per step, up to
|coordinates| <= 1,048,576), and the part found is searched again with fine cells; if the
surface is still beyond, only the bound over all of space is given (or none), with a warning.
Contained: the Jacobian is bounded over the
surface's box grown by a margin, every segment from a point of that grown box to the surface
stays inside it, and outside it the correction uses the distance to the surface's box (a
guard box, `dGuard` in the GLSL): a bound everywhere. Not contained (the thesis's figure 5.15
has a blob near (0, n) for every integer n): the bound is computed over the part found
and a warning says it is not guaranteed beyond. Each deform's search and Jacobian bound share a
work budget counted in cell evaluations times operations of its map (not seconds, so the
answer does not depend on the machine): past it the search keeps its coarser cells and the
Jacobian is bounded over fewer, larger cells, a looser bound that still holds, and a warning
says so.

**Float32.** The analysis is in float64; the GLSL runs in float32. Where float32 cannot hold
the scene's values faithfully, a warning at the node says so (`sdflang/float32_range.py`): a
period, scale or normal below the smallest normal float32 (GPUs read it as 0), or a point read
at coordinates whose squares overflow float32 (beyond 1.8e19: `scale(s, 1e-20)`,
`translate(s, (0, 3e38, 0))`, `torus(3e38, 1e38)`), judged over the marcher's view by the
entries' anchor rules, or a shape whose distances are beyond float32's range though its
operands' are not (`scale(sphere(1e30), 1e30)`, -1e60 at its centre: the nodes whose bounding
box reaches that far are evaluated at their origin by the float64 reference). Constant angles beyond one turn are reduced to (-pi, pi] through their
cos and sin before emission (float32 cannot reduce 1e30 itself), and `repeat`'s symmetry test
judges quarter turns by the angle's cos and sin, never by its float64 value.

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
    lines += ["Each rule is an object of `sdflang/rules.py` (its kind, which points at the implementation),",
              "with its reason; every entry declares all five, and an entry with a missing or unknown rule",
              "is refused when the catalogue is loaded. \"anchor\": where the operands are read, given where",
              "the node is read; \"symmetry\": the axes the shape is mirror-symmetric in (what `repeat`'s",
              "rule reads), declared, never inferred from another rule. \"keeps shape\": whether a factor on",
              "an operand's distance leaves this node's shape unchanged (where a local correction may be placed).", ""]
    header = ["entry", "exactness", "Lipschitz bound", "bounding box", "anchor", "symmetry", "keeps shape"]
    lines += ["| " + " | ".join(header) + " |", "|" + "|".join(" --- " for _ in header) + "|"]
    for entry in ENTRIES:
        rules = entry.rules
        cells = [f"`{entry.signature}` ({entry.dim}D)"]
        for rule in (rules.exactness, rules.lipschitz, rules.bbox, rules.anchor, rules.symmetry):
            cells.append(f"**{rule.kind}**: {rule.reason}".replace("|", "\\|"))
        cells.append("yes" if rules.keeps_shape else "no")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
