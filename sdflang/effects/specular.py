"""Phong's specular term (thesis 4): h(max(R.V, 0)) for each light that has one, on materials that have one."""

from __future__ import annotations

from dataclasses import dataclass

from ..settings import Light
from .base import Effect, Frame, LightLine


@dataclass(frozen=True)
class Specular(Effect):
    def used(self, frame: Frame) -> bool:
        return frame.surfaces.specular and any(light.specular for light in frame.lights)

    def functions(self, frame: Frame) -> list:
        return []  # a line in each light's block (the template's macro), no function

    def prologue(self, frame: Frame) -> list[str]:
        return ["vec3 v = -rd;"]

    def light_terms(self, frame: Frame, light: Light) -> list[LightLine]:
        if not light.specular:
            return []
        surfaces = frame.surfaces
        macro = "light_line" if frame.scene.settings.look.thesis else "light_line_gated"
        line = self.macro(macro, {}, exponent=surfaces.coefficient("exponent"))
        coefficient = surfaces.coefficient("specular")
        return [LightLine(line, "specular" if coefficient == "1.0" else f"{coefficient} * specular")]


EFFECT = Specular("specular", "the specular highlight pow(max(dot(reflect(-l, n), v), 0), exponent) per light",
                  "specular.glsl.j2", when="a material with specular > 0 and a light with specular: on")
