"""What the generated code does with an analysed node's distances, in words (the editor's hover).

The words are read from the plan the compiler emits from (:mod:`sdflang.march_plan`), not
restated from the analysis: for a 3D scene the ``shadertoy`` target's plan (its corrections
with the twist's ray axes set and the box terms it drops, its step factor and its
over-relaxation), for a 2D scene the ``sdf`` target's (the field view draws the raw field).
So the hover says what the marcher uses: a twist's local bound sigma(k rho) and, along the ray
a march follows, sqrt(1 + (s c)^2 + 2 s c sqrt(1 - c^2)) with s = k rho and c = |v . a|, and the step the march takes, rather than the global 1/L
that check --json's ``correction`` (the smallest factor) reads as.
"""

from __future__ import annotations

from typing import Optional

from .analysis import OVER, SceneAnalysis
from .corrections import BoxedCorrection, GuardedCorrection, ScaledCorrection, TwistCorrection
from .expr import Const
from .march_plan import MarchPlan, plan_sdf, plan_shadertoy


def _number(value: float) -> str:
    """As check --json rounds it (6 decimals), without trailing zeros."""
    return f"{value:.6f}".rstrip("0").rstrip(".")


def _vector(values) -> str:
    return "(" + ", ".join(_number(v + 0.0) for v in values) + ")"


def node_words(analysis: SceneAnalysis) -> list[list[str]]:
    """For each node of ``analysis.nodes`` (check --json's order), the lines that say what the
    generated code does with its distances: for a corrected node its correction and the march's
    step; for an overestimating node of a plan that corrects nothing (a step factor, or no bound)
    the factor every step takes; none for the others."""
    scene = analysis.scene
    plan = plan_shadertoy(analysis) if scene.dim == 3 else plan_sdf(analysis)
    where = "sceneSDF" if scene.dim == 3 else "sceneSDF (--target sdf; the field view draws the raw field)"
    step = _step_words(plan) if scene.dim == 3 else None
    found = []
    for node in analysis.nodes:
        correction = plan.corrections.get(id(node.node))
        if correction is not None:
            lines = _correction_words(correction, where)
            found.append(lines + ([step] if step else []))
        elif scene.dim == 3 and not plan.corrections and OVER in (node.inside, node.outside):
            found.append([f"not corrected in sceneSDF: the march scales every step by {_number(plan.step_factor)} "
                          f"(marcher(step_factor: {scene.settings.marcher.step_factor}))"])
        else:
            found.append([])
    return found


def _step_words(plan: MarchPlan) -> Optional[str]:
    if not plan.corrections:
        return None
    text = f"the march steps by {_number(plan.step_factor)} x the corrected distance"
    if plan.relax > 1.0:
        text += f", over-relaxed by omega = {_number(plan.relax)} (with the fallback step)"
    return text


def _correction_words(correction, where: str) -> list[str]:
    value = _number(correction.value)
    on_time = not isinstance(correction.factor, Const)
    if isinstance(correction, TwistCorrection):
        return _twist_words(correction, where)
    scaled = f"distances scaled by 1/L at run time, at least {value}" if on_time else f"distances scaled by {value}"
    if isinstance(correction, GuardedCorrection):
        return [f"{scaled} within its guard box (outside it: the distance to that box) in {where}"]
    if isinstance(correction, BoxedCorrection):
        return [f"{scaled}, never below the distance to its box, in {where}"]
    assert isinstance(correction, ScaledCorrection), correction
    return [f"{scaled} in {where}"]


def _twist_words(correction: TwistCorrection, where: str) -> list[str]:
    rate = correction.bound.rate
    k = f"k = {_number(rate.value)}" if isinstance(rate, Const) else "k at run time"
    boxed = ", never below the distance to its box" if correction.boxed else ""
    floor = (f"{_number(correction.value)} (1/L)" if isinstance(correction.factor, Const)
             else "1/L, which k at run time sets,")
    lines = [f"distances divided by the twist's local bound in {where}: sigma(k rho) = "
             f"(k rho + sqrt(4 + (k rho)^2)) / 2 at radius rho from its axis ({k}), a factor from 1 on "
             f"the axis down to {floor} at its radius {_number(correction.bound.radius)}"
             f"{boxed}"]
    if correction.ray_axis is not None:
        lines.append(f"while the primary or a hard shadow's march follows a ray v: by the stretch along it, "
                     f"sqrt(1 + (s c)^2 + 2 s c sqrt(1 - c^2)) with s = k rho and c = |v . a|, "
                     f"a = {_vector(correction.ray_axis)} the twist's axis (never above sigma(k rho) or 1 + s c; "
                     "a ray perpendicular to the axis reads the raw distance)")
    return lines
