"""Ambient occlusion from the field (``look(ao: on)``): samples of sceneSDF along the normal (after Quilez).

The term multiplies the ambient light only. Where the analysis corrects the field (divides
overestimating parts by their L), the field's slope is below 1 even in the open, which
would read as occlusion: the samples are divided by the slope measured at the first one,
kept in [1/L, 1] with L the largest correction's.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..expr import glsl_float
from ..options import value_of
from .base import Effect, Frame

SAMPLES = 5
DECAY = 0.75  # each sample weighs this times the one below it


def heights(radius: float) -> list[float]:
    first = radius / (2 * SAMPLES)
    spacing = (radius - first) / (SAMPLES - 1)
    return [first + spacing * i for i in range(SAMPLES)]


@dataclass(frozen=True)
class AmbientOcclusion(Effect):
    def used(self, frame: Frame) -> bool:
        return frame.scene.settings.look.ao

    def span(self, frame: Frame):
        return frame.scene.settings.look.span or frame.default_span

    def context(self, frame: Frame) -> dict:
        radius = float(value_of(frame.scene.settings.look, "ao_radius"))
        hs = heights(radius)
        total = sum(DECAY ** i * h for i, h in enumerate(hs))
        lipschitz = frame.correction_lipschitz
        return dict(samples=SAMPLES, first=glsl_float(hs[0]), spacing=glsl_float(hs[1] - hs[0]),
                    radius=glsl_float(radius), decay=glsl_float(DECAY), total=glsl_float(round(total, 6)),
                    lipschitz=lipschitz > 1.0, lipschitz_text=f"{lipschitz:.4g}",
                    inverse_l=glsl_float(1.0 / lipschitz))


EFFECT = AmbientOcclusion("ambient_occlusion", "ambient occlusion: the field's shortfall along the normal darkens the "
                          "ambient light", "ambient_occlusion.glsl.j2", summary="ambient occlusion",
                          when="look(ao: on)")
