"""The plan stage: what a target applies of the analysis (step factor, local corrections).

The analysis (:mod:`sdflang.analysis`) says how good every node's distance is; the plan
picks, for one target and step-factor policy, what the generated code does about it.
It is data (numbers, expressions, :mod:`sdflang.corrections`), never GLSL: the emitters
write it.

* ``shadertoy``, 3D: the scene's ``marcher(step_factor: ...)``. ``auto``: local
  corrections (overestimating parts divided by their L), factor 1; ``global``: no
  corrections, one factor 1/L for every step; a number: no corrections, that factor (the
  analysis warns when it is larger than 1/L). Where no constant global factor exists (L
  unbounded or time-dependent) the local corrections are the sound choice that exists.
* ``shadertoy``, 2D: the field view draws the raw field, uncorrected (nothing is marched,
  and the thesis's figures show an inexact field as it is).
* ``sdf``: ``sceneSDF`` with the local corrections under ``auto`` (the default), the
  field as written under ``global`` or a number.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Mapping, Optional

import numpy as np

from .analysis import Policy, SceneAnalysis
from .bvh import Hierarchy, scene_hierarchies
from .corrections import BoxedCorrection, Correction, ScaledCorrection, TwistCorrection
from .expr import Const
from .cull_grid import MIN_OPERANDS as GRID_MIN_OPERANDS, scene_grids, scene_loops
from .options import MAX_STEPS, value_of
from .ray_bounds import Region, scene_bounds
from .scene import Material, Scene


@dataclass(frozen=True)
class MarchPlan:
    """How the generated code steps and corrects: ``t += step_factor * d``, with the
    distances of the nodes in ``corrections`` (``id(node)`` -> correction) corrected.

    ``exactness`` is what the generated ``sceneSDF`` is (``exact``, ``bound``,
    ``corrected``: a bound by local correction, or ``overestimate``) and ``lipschitz``
    the scene's L as written (inf: unbounded), for the generated file's banner.
    """

    policy: Policy
    step_factor: float
    corrections: Mapping[int, Correction]
    exactness: str
    lipschitz: float
    # The regions that hold the scene's solid, which rays are clipped to (sdflang.ray_bounds);
    # None where nothing bounds it (and for targets that march nothing).
    bounds: Optional[tuple[Region, ...]] = None
    # The primary hit test's tolerance on the marched field, as a share of EPSILON: 1/L of the
    # most corrected part (the smallest constant factor), so that |d/L| < EPSILON / L tests the
    # true field at EPSILON and silhouettes are not L times fatter; 1 without corrections.
    hit_scale: float = 1.0
    # omega of the primary march's over-relaxation (1: none): marcher(relax: ...) where the
    # analysis certifies the marched field as a bound and every step is the full distance.
    relax: float = 1.0
    # The emitted step limit (STEPS) of the marches: marcher(steps: N) counts full steps, and a
    # march that crosses corrected parts gets more (see step_limit); None for targets that march nothing.
    steps: Optional[int] = None
    # Large unions evaluated through a bounding volume hierarchy: id(node) -> sdflang.bvh.Hierarchy.
    hierarchies: Mapping[int, Hierarchy] = field(default_factory=lambda: MappingProxyType({}))
    # Unions written as data and loops: id(node) -> [sdflang.instances.InstanceGroup] (form: loop)
    # or sdflang.cull_grid.UnionGrid (form: grid).
    instances: Mapping[int, list] = field(default_factory=lambda: MappingProxyType({}))

    @property
    def lipschitz_is_finite(self) -> bool:
        return math.isfinite(self.lipschitz)

    @property
    def ray_field(self) -> bool:
        """Whether a correction bounds the field along the marched ray (``sdfRay``, set by march() and by
        the hard shadows' march)."""
        return any(isinstance(c, TwistCorrection) and c.ray_axis is not None for c in self.corrections.values())


def _plan(analysis: SceneAnalysis, policy: Policy, step_factor: float, corrections: dict, target: str) -> MarchPlan:
    form = form_of(analysis.scene, target)
    auto = value_of(analysis.scene.settings.marcher, "form") == "auto"
    return MarchPlan(policy, step_factor, MappingProxyType(dict(corrections)), analysis.sdf_exactness(policy),
                     analysis.lipschitz, hierarchies=MappingProxyType(_hierarchies(analysis, form)),
                     instances=MappingProxyType(_instances(analysis, corrections, form, auto)))


# What marcher(form: auto) writes, per target: the grid where a field is marched, for a union of at least
# AUTO_GRID_OPERANDS grid operands; flat where the values are read as the field (--target sdf; the 2D
# field view draws them), which the grid bounds away from the surface. Measured on llvmpipe, 320x180,
# scripts/scene_forms.py's scene (docs/accuracy.md's big-scenes section), the grid's frame against
# flat's: 1.00x at 1 and 10 primitives (flat in the grid form), 1.19x at 100, 1.01x at 130, 0.88x at
# 160, 0.77x at 200, 0.37x at 500, 0.19x at 1,000: below 200 operands the grid's lookups cost more
# than the operands they skip. Not measured on a GPU; if its numbers disagree, these are the place.
AUTO_FORM = {"shadertoy": "grid", "sdf": "flat"}
AUTO_GRID_OPERANDS = 200


def form_of(scene: Scene, target: str) -> str:
    """The form ``target`` writes the scene's large unions in: ``marcher(form: ...)``, where
    ``auto`` (the default) is :data:`AUTO_FORM`'s for 3D scenes and flat for 2D ones."""
    form = value_of(scene.settings.marcher, "form")
    if form != "auto":
        return form
    return AUTO_FORM[target] if scene.dim == 3 else "flat"


def _instances(analysis: SceneAnalysis, corrections: dict, form: str, auto: bool) -> dict:
    """The unions written as data and loops: in the loop form their instance groups, in the grid
    form their culling grids (:mod:`sdflang.cull_grid`; under ``auto``, those of at least
    :data:`AUTO_GRID_OPERANDS` operands); none otherwise."""
    if form == "grid":
        return scene_grids(analysis.scene, analysis, corrections,
                           min_operands=AUTO_GRID_OPERANDS if auto else GRID_MIN_OPERANDS)
    if form != "loop":
        return {}
    return scene_loops(analysis.scene, corrections)


def _hierarchies(analysis: SceneAnalysis, form: str) -> dict:
    """The bounding volume hierarchies of the tree form (none for the others)."""
    if form != "tree":
        return {}
    return scene_hierarchies(analysis.scene, analysis)


def plan_sdf(analysis: SceneAnalysis, policy: Policy = "auto") -> MarchPlan:
    """The ``sdf`` target's plan: local corrections under ``auto``, none otherwise."""
    return _plan(analysis, policy, 1.0, analysis.corrections(policy), "sdf")


def plan_shadertoy(analysis: SceneAnalysis) -> MarchPlan:
    """The ``shadertoy`` target's plan, from the scene's ``marcher(step_factor: ...)``."""
    scene = analysis.scene
    if scene.dim == 2:
        return _plan(analysis, "global", 1.0, {}, "shadertoy")
    bounds = scene_bounds(analysis) if value_of(scene.settings.marcher, "bounds") == "on" else None
    policy, step_factor = analysis.marched_policy()
    plan = _plan(analysis, policy, step_factor, analysis.corrections(policy), "shadertoy")
    marched = replace(plan, corrections=MappingProxyType(with_ray_axes(scene, unguarded(plan.corrections, bounds))))
    return replace(marched, bounds=bounds, hit_scale=_hit_scale(plan.corrections), relax=_relax(analysis, marched),
                   steps=step_limit(scene.settings.marcher.steps, plan.corrections))


def unguarded(corrections: Mapping[int, Correction], bounds: Optional[tuple[Region, ...]]) -> dict:
    """The corrections with the box term of each :class:`BoxedCorrection` dropped where every ray
    is clipped to regions inside its box: there the box's distance is negative, so
    ``max(d / L, box distance)`` is ``d / L`` at every point the march reaches outside the solid,
    and the box term only costs an evaluation's worth of arithmetic (the twisted cube on an H200
    at 1920x1080: 2.29 ms with it, 1.98 without, docs/accuracy.md). ``d / L`` alone is the bound
    :class:`ScaledCorrection` is; what the box buys, full steps far from the part, needs rays
    that pass far from it, and clipped rays do not."""
    if not bounds:
        return dict(corrections)
    out = {}
    for key, c in corrections.items():
        if isinstance(c, (BoxedCorrection, TwistCorrection)) and c.lo is not None and all(
                _region_within(r, c.lo, c.hi) for r in bounds):
            c = ScaledCorrection(c.factor, c.value) if isinstance(c, BoxedCorrection) else replace(c, lo=None, hi=None)
        out[key] = c
    return out


# --- the marched ray in a twist's coordinates (TwistCorrection.ray_axis) -------------------------


def with_ray_axes(scene: Scene, corrections: dict) -> dict:
    """The corrections with each :class:`TwistCorrection`'s ``ray_axis`` set where the twist's point
    is the scene's point moved by a constant similarity (translations, rotations, uniform scales,
    and the combinators and distance-only operators that pass the point on): q = c Q p + b, with
    Q a rotation. A ray p + t v is then the line q + t c Q v, of unit direction Q v, whose Y
    component is v . (Q^T e_y): the axis. Elsewhere (mirrors, repeats, deforms, another twist,
    anything on time) the twist keeps its bound in every direction."""
    if not any(isinstance(c, TwistCorrection) for c in corrections.values()) or scene.dim != 3:
        return corrections
    out = dict(corrections)
    leading = _above_twists(scene.root, corrections)
    stack = [(scene.root, np.eye(3))]
    while stack:
        node, linear = stack.pop()
        if isinstance(node, Material):
            stack.append((node.shape, linear))
            continue
        found = out.get(id(node))
        if isinstance(found, TwistCorrection) and linear is not None:
            axis = linear.T @ np.array([0.0, 1.0, 0.0])
            out[id(node)] = replace(found, ray_axis=tuple(float(v) for v in axis / np.linalg.norm(axis)))
        entry = node.entry
        if entry.is_primitive:
            continue
        if entry.combine is None and linear is not None:
            own = _similarity(node)
            linear = None if own is None else own @ linear
        stack.extend((child, linear) for child in node.children if id(child) in leading)
    return out


def _above_twists(root, corrections: Mapping[int, Correction]) -> set:
    """The ids of the nodes that are, or lie above, a :class:`TwistCorrection`'s node (the walk of
    :func:`with_ray_axes` goes down these alone: a big scene's other parts cost no map checks)."""
    order, stack = [], [root]
    while stack:
        node = stack.pop()
        order.append(node)
        stack.extend((node.shape,) if isinstance(node, Material) else node.children)
    leading: set = set()
    for node in reversed(order):  # children before their parents
        children = (node.shape,) if isinstance(node, Material) else node.children
        if isinstance(corrections.get(id(node)), TwistCorrection) or any(id(c) in leading for c in children):
            leading.add(id(node))
    return leading


def _similarity(node) -> Optional[np.ndarray]:
    """The linear part A of the node's point map where it is q = A p + b with A a constant multiple
    of a rotation (checked on the map's float64 reference at random points), else None; the
    identity for an operator that passes the point on."""
    from .expr import uses_time_value
    from .reference import _argument_values

    entry = node.entry
    if entry.custom_point is not None:
        return None
    if entry.point is None:
        return np.eye(3)
    if any(uses_time_value(dict(node.prepared)[name]) for name in entry.point.args):
        return None
    values = _argument_values(node, entry.point.args, 0.0)
    points = np.random.default_rng(7).normal(size=(16, 3))
    try:
        with np.errstate(all="ignore"):
            origin = np.asarray(entry.point.reference(np.zeros((1, 3)), **values), dtype=np.float64)[0]
            linear = np.asarray(entry.point.reference(np.eye(3), **values), dtype=np.float64) - origin
            mapped = np.asarray(entry.point.reference(points, **values), dtype=np.float64)
    except (TypeError, ValueError, IndexError, KeyError, ArithmeticError):  # a map this probe cannot read: no axis
        return None
    if mapped.shape != points.shape or not (np.all(np.isfinite(mapped)) and np.all(np.isfinite(linear))):
        return None
    linear = linear.T  # columns: the images of the unit vectors
    if not np.allclose(mapped, points @ linear.T + origin, rtol=1e-9, atol=1e-9):
        return None
    gram = linear.T @ linear
    scale = gram[0, 0]
    if not (scale > 0.0 and np.allclose(gram, scale * np.eye(3), rtol=1e-9, atol=1e-12)):
        return None
    return linear


def _region_within(region: Region, lo: tuple, hi: tuple) -> bool:
    """Whether the region lies inside the box [lo, hi] (by its axis sides: a region bounded in
    every axis; other half-spaces only cut it smaller)."""
    slabs, _ = region.slabs()
    return len(lo) == 3 and len(slabs) == 3 and all(lo[axis] <= a and b <= hi[axis] for axis, (a, b) in slabs.items())


# marcher(steps: N) counts full steps. Near the surface a part corrected by 1/L steps L times
# shorter than its raw field would, so a ray that grazes it (the twisted cube's silhouette: rays
# that pass just outside the hit tolerance along a face) needs up to L times the steps to cross
# the same stretch; with 128 of them 0.048 % of the twisted cube's rays stopped at the limit
# (docs/accuracy.md, "what the analysis buys"). The march over corrected parts gets ceil(L) times
# N, at most this many times: rays that converge stop long before, so only the grazing ones use it.
STEP_LIMIT_MAX_SCALE = 8


def step_limit(steps: int, corrections: Mapping[int, Correction]) -> int:
    """The emitted step limit: ``steps`` times ceil(L) of the most corrected part (the L of a
    factor that varies with time at its smallest, sup of the factor), at most
    :data:`STEP_LIMIT_MAX_SCALE` times, and never more than the largest limit a scene may state."""
    factors = [c.factor.value if isinstance(c.factor, Const) else c.value for c in corrections.values()]
    factors = [f for f in factors if f > 0.0]
    if not factors:
        return steps
    scale = min(STEP_LIMIT_MAX_SCALE, math.ceil(1.0 / min(factors) - 1e-9))
    return min(MAX_STEPS, steps * max(1, scale))


# marcher(relax: auto), chosen by measurement (docs/accuracy.md, "what the analysis buys"): where
# the march crosses a corrected field its steps are 1/L short and over-relaxing them pays (the
# twisted cube, 1920x1080 on an H100: 2.45 ms at omega 1, 2.53 at 1.2, 2.21 at 1.5); where the
# corrections bound the field along the ray (sdfRay) its steps are nearly full and a smaller omega
# pays (the twisted cube, 480x270: 3.49 evaluations/px at 1, 2.99 at 1.2, 3.04 at 1.35, 3.29 at
# 1.5); where the field is exact or a bound, clipped rays hit within a step or two and a relaxed
# step's fallback costs more than it saves (figure 4.5: 1.37 ms at 1, 1.40 at 1.2, 1.49 at 1.5).
RELAX_AUTO_CORRECTED = 1.5
RELAX_AUTO_RAY = 1.2
RELAX_AUTO_EXACT = 1.0


def _relax(analysis: SceneAnalysis, plan: MarchPlan) -> float:
    setting = value_of(analysis.scene.settings.marcher, "relax")
    if plan.step_factor != 1.0 or not analysis.relax_certified(plan.policy):
        return 1.0
    if setting == "auto":
        if plan.ray_field:
            return RELAX_AUTO_RAY
        return RELAX_AUTO_CORRECTED if plan.corrections else RELAX_AUTO_EXACT
    return float(setting)


def _hit_scale(corrections: Mapping[int, Correction]) -> float:
    """The smallest constant factor 1/L of the corrections (factors on time vary: not counted)."""
    factors = [c.factor.value for c in corrections.values() if isinstance(c.factor, Const)]
    return min([1.0, *factors])


PLANNERS = {"sdf": plan_sdf, "shadertoy": plan_shadertoy}
