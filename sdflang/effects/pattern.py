"""Filtered patterns for ground planes: ``material(pattern: checker | grid, pattern_color:, pattern_scale:)``.

The pattern mixes the material's colour with ``pattern_color`` by a checkerboard or a grid
of lines laid on the plane the surface faces most (XZ for a floor), ``pattern_scale`` cells
per unit. Each is box-filtered over the pixel's footprint at the hit (set by ``mainImage``
in ``sdfFootprint``), so that distant cells average instead of aliasing.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..expr import glsl_float
from ..options import value_of
from ..settings import MaterialSpec
from .base import Effect, Frame, vec3_literal

PATTERNS = ("none", "checker", "grid")
_FUNCTIONS = {"checker": "checkerFiltered", "grid": "gridFiltered"}


def patterned(frame: Frame) -> list[MaterialSpec]:
    return [m for m in frame.surfaces.materials if value_of(m, "pattern") != "none"]


def pattern_color(material: MaterialSpec, color: str) -> str:
    """The material's colour ``color`` (GLSL) with its pattern mixed in; ``color`` where it has none."""
    kind = value_of(material, "pattern")
    if kind == "none":
        return color
    scale = float(value_of(material, "pattern_scale"))
    scaled = "patternPlane(p, n)" if scale == 1.0 else f"patternPlane(p, n) * {glsl_float(scale)}"
    other = vec3_literal(value_of(material, "pattern_color"))
    amount = f"{_FUNCTIONS[kind]}({scaled}, patternWidth(n, {glsl_float(scale)}))"
    return f"mix({color}, {other}, {amount})"


@dataclass(frozen=True)
class Pattern(Effect):
    def used(self, frame: Frame) -> bool:
        return bool(patterned(frame))

    def span(self, frame: Frame):
        return patterned(frame)[0].span or frame.default_span


EFFECT = Pattern("pattern", "a checkerboard or grid of lines on a material, box-filtered over the pixel's footprint",
                 "pattern.glsl.j2", summary="filtered patterns", when="a material with pattern: checker or grid")
