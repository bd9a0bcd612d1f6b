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
        return dict(step=frame.step, step_h=frame.step.replace("d", "h"), convex=frame.convex_bounds)

    def span(self, frame: Frame):
        return self._first_light(frame).span or frame.default_span

    def prologue(self, frame: Frame) -> list[str]:
        return [SHADOW_ORIGIN]

    def light_factors(self, frame: Frame, light: Light) -> list[LightLine]:
        if light.shadow != self.kind:
            return []
        position = light_vector_glsl(light)
        limit = f"distance({position}, origin)" if light.kind == POINT else "FAR"
        line = self.macro("light_line", self.context(frame), limit=limit, softness=glsl_float(light.softness))
        return [LightLine(line, "lit")]


EFFECT = Shadow("shadow_hard", "a hard shadow: 0 where the march towards the light meets a surface, else 1",
                "shadow_hard.glsl.j2", summary="shadows", kind="hard", when="a light with shadow: hard")
