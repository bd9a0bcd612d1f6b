"""Hard shadows (thesis 4.2): a march towards the light, 0 or 1, for lights with ``shadow: hard``."""

from __future__ import annotations

from dataclasses import dataclass

from ..expr import glsl_float
from ..settings import POINT, Light
from .base import Effect, Frame, LightLine, light_vector_glsl

SHADOW_ORIGIN = "vec3 origin = p + n * (10.0 * eps);  // pushed off the surface, in proportion to the hit distance"


@dataclass(frozen=True)
class Shadow(Effect):
    """A light's shadow of one kind (``shadow: KIND``): its function, once, and a ``lit`` factor per light."""

    kind: str = ""

    def used(self, frame: Frame) -> bool:
        return any(light.shadow == self.kind for light in frame.lights)

    def _first_light(self, frame: Frame) -> Light:
        return next(light for light in frame.lights if light.shadow == self.kind)

    def context(self, frame: Frame) -> dict:
        return dict(step=frame.step, step_h=frame.step.replace("d", "h"), convex=frame.convex_bounds,
                    ray_field=frame.ray_field, hit_scale=frame.hit_scale)

    def span(self, frame: Frame):
        return self._first_light(frame).span or frame.default_span

    def _lights(self, frame: Frame) -> list[Light]:
        return [light for light in frame.lights if light.shadow == self.kind]

    def prologue(self, frame: Frame) -> list[str]:
        """The shadow's origin; with two or more lights of this kind also their shadows, one march
        each in one loop, as each call site of the shadow's function is a copy of the scene for
        the driver to compile (the lights' blocks read the factors)."""
        lights = self._lights(frame)
        if len(lights) < 2:
            return [SHADOW_ORIGIN]
        directions = [f"normalize({light_vector_glsl(light)} - p)" if light.kind == POINT else light_vector_glsl(light)
                      for light in lights]
        limits = [_limit(light) for light in lights]
        softness = [glsl_float(light.softness) for light in lights]
        name, index = self._factors(frame), f"{self.kind}Light"
        # Every line names this kind (shade's prologue drops a line that repeats one before it).
        return [SHADOW_ORIGIN,
                f"float {name}[{len(lights)}];  // the {self.kind} shadows of the lights that cast them, in their order",
                f"for (int {index} = min(iFrame, 0); {index} < {len(lights)}; {index}++) {{",
                f"    vec3 l = {_by_index(directions, index)};  // towards the light ({index})",
                "    " + self.macro("loop_line", self.context(frame), factors=f"{name}[{index}]",
                                    limit=_by_index(limits, index), softness=_by_index(softness, index)).strip(),
                f"}}  // {index}"]

    def _factors(self, frame: Frame) -> str:
        return f"{self.kind}Shadows"

    def light_factors(self, frame: Frame, light: Light) -> list[LightLine]:
        if light.shadow != self.kind:
            return []
        lights = self._lights(frame)
        if len(lights) > 1:
            index = next(i for i, other in enumerate(lights) if other is light)
            return [LightLine(f"        float lit = {self._factors(frame)}[{index}];  // its shadow, from the loop above",
                              "lit")]
        line = self.macro("light_line", self.context(frame), limit=_limit(light), softness=glsl_float(light.softness))
        return [LightLine(line, "lit")]


def _limit(light: Light) -> str:
    """How far a shadow ray goes: to a point light, or to the far plane."""
    return f"distance({light_vector_glsl(light)}, origin)" if light.kind == POINT else "FAR"


def _by_index(values: list[str], index: str) -> str:
    """The value for light ``index`` of a loop: ``index == 0 ? a : index == 1 ? b : c`` (one value: itself)."""
    if len(set(values)) == 1:
        return values[0]
    text = values[-1]
    for number in range(len(values) - 2, -1, -1):
        text = f"{index} == {number} ? {values[number]} : {text}"
    return text


EFFECT = Shadow("shadow_hard", "a hard shadow: 0 where the march towards the light meets a surface, else 1",
                "shadow_hard.glsl.j2", summary="shadows", kind="hard", when="a light with shadow: hard")
