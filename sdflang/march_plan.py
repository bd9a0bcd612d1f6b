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
from dataclasses import dataclass, replace
from types import MappingProxyType
from typing import Mapping, Optional

from .analysis import Policy, SceneAnalysis
from .corrections import Correction
from .ray_bounds import Region, scene_bounds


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

    @property
    def lipschitz_is_finite(self) -> bool:
        return math.isfinite(self.lipschitz)


def _plan(analysis: SceneAnalysis, policy: Policy, step_factor: float, corrections: dict) -> MarchPlan:
    return MarchPlan(policy, step_factor, MappingProxyType(dict(corrections)), analysis.sdf_exactness(policy),
                     analysis.lipschitz)


def plan_sdf(analysis: SceneAnalysis, policy: Policy = "auto") -> MarchPlan:
    """The ``sdf`` target's plan: local corrections under ``auto``, none otherwise."""
    return _plan(analysis, policy, 1.0, analysis.corrections(policy))


def plan_shadertoy(analysis: SceneAnalysis) -> MarchPlan:
    """The ``shadertoy`` target's plan, from the scene's ``marcher(step_factor: ...)``."""
    scene = analysis.scene
    if scene.dim == 2:
        return _plan(analysis, "global", 1.0, {})
    setting = scene.settings.marcher.step_factor
    step = analysis.step_factor(setting)
    bounds = scene_bounds(analysis)
    if step.value is None:
        return replace(_plan(analysis, "auto", 1.0, analysis.corrections("auto")), bounds=bounds)
    return replace(_plan(analysis, setting, step.value, analysis.corrections(setting)), bounds=bounds)


PLANNERS = {"sdf": plan_sdf, "shadertoy": plan_shadertoy}
