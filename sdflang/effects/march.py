"""The sphere-tracing march (thesis 3 and 6) and the clipping of rays to the scene's bounds.

``marcher(hit: ...)`` selects the hit test. Every ray (primary and shadow rays) first
meets ``sceneBounds``: the part of the ray inside the regions that hold the scene's solid
(:mod:`sdflang.ray_bounds`), so that the march starts where the ray enters them and stops
where it leaves them; a ray that meets none takes no step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..expr import FLOAT32_MAX, glsl_float
from ..ray_bounds import RELATIVE_SLACK, Region
from .base import Effect, Frame, vec3_literal

_AXES = "xyz"


def _grown(value: float, direction: int) -> str:
    """``value`` moved outwards (direction +1: up, -1: down) by the compile-time slack, as a
    float32 literal that float32 rounding has not moved back inwards. Beyond float32's range
    (a box of a huge shape turned), the largest float32 of that sign: no float32 point lies
    past it, so the clip stays sound."""
    moved = value + direction * RELATIVE_SLACK * (1.0 + abs(value))
    if abs(moved) > FLOAT32_MAX:
        return glsl_float(math.copysign(FLOAT32_MAX, moved))
    single = np.float32(moved)
    if direction > 0 and float(single) < moved:
        single = np.nextafter(single, np.float32(np.inf))
    if direction < 0 and float(single) > moved:
        single = np.nextafter(single, np.float32(-np.inf))
    return glsl_float(float(single))


def region_lines(region: Region, r: str) -> list[str]:
    """The GLSL lines that clip ``r`` (the ray's interval, from (from, far)) to one region,
    grown by ``a + b t`` (``a1``/``b1`` or ``ah``/``bh``: all or half of the hit tolerance, see
    :class:`sdflang.ray_bounds.Region`)."""
    a, b = ("a1", "b1") if region.thin else ("ah", "bh")
    slabs, others = region.slabs()
    lines = []
    for axis, (lo, hi) in slabs.items():
        o, d = f"ro.{_AXES[axis]}", f"rd.{_AXES[axis]}"
        if math.isfinite(lo) and math.isfinite(hi):
            lines.append(f"{r} = clipSlab({r}, {o}, {d}, {_grown(lo, -1)}, {_grown(hi, 1)}, {a}, {b});")
        elif math.isfinite(hi):
            lines.append(f"{r} = clipHalf({r}, {o}, {d} - {b}, {_grown(hi, 1)} + {a});")
        else:
            lines.append(f"{r} = clipHalf({r}, -{o}, -{d} - {b}, {_grown(-lo, 1)} + {a});")
    for halfspace in others:
        normal = vec3_literal(halfspace.normal)
        lines.append(f"{r} = clipHalf({r}, dot({normal}, ro), dot({normal}, rd) - {b}, "
                     f"{_grown(halfspace.offset, 1)} + {a});")
    return lines


def span_lines(regions: tuple[Region, ...]) -> list[str]:
    """The body of ``sceneSpan`` after ``g``: the growths, each region's part of the ray, then
    the first entry ``s`` and the last exit of the regions entered there."""
    if not regions:
        return ["return vec2(far + 1.0, -1.0);  // the scene's solid is empty: no ray meets it"]
    lines = []
    if any(region.thin for region in regions):
        lines.append("float a1 = g + tol.x, b1 = tol.y;  // thin regions: all of the tolerance")
    if not all(region.thin for region in regions):
        lines.append("float ah = g + 0.5 * tol.x, bh = 0.5 * tol.y;  // half of it")
    lines.append("vec2 none = vec2(far + 1.0, -1.0);")
    names = [f"r{i}" for i in range(len(regions))]
    for name, region in zip(names, regions):
        lines.append(f"vec2 {name} = vec2(from, far);")
        lines += region_lines(region, name)
        lines.append(f"if (!({name}.x <= {name}.y && {name}.y > from)) {name} = none;")
    first = f"{names[0]}.x"
    for name in names[1:]:
        first = f"min({first}, {name}.x)"
    lines.append(f"float s = {first};")
    lines.append("float e = -1.0;")
    lines += [f"if ({name}.x <= s) e = max(e, {name}.y);" for name in names]
    lines.append("return vec2(s, e);")
    return lines


@dataclass(frozen=True)
class March(Effect):
    def used(self, frame: Frame) -> bool:
        return True

    def context(self, frame: Frame) -> dict:
        regions = frame.bounds
        return dict(step=frame.step, views="views" in frame.used, tolerance=frame.tolerance, hit_scale=frame.hit_scale, relax=frame.relax,
                    ray_field=frame.ray_field,
                    signed_hit=frame.scene.settings.marcher.hit == "signed",
                    bounded=regions is not None, convex=frame.convex_bounds,
                    span_lines=span_lines(regions or ()))

    def span(self, frame: Frame):
        return frame.scene.settings.marcher.span or frame.default_span


EFFECT = March("march", "the sphere-tracing loop, its hit test (absolute |d| < eps or signed d < eps) and the "
               "clipping of rays to the scene's bounds", "marcher.glsl.j2", when="always")
