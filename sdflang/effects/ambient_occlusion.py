"""Ambient occlusion from the field (``look(ao: on)``): samples of the field along the normal (after Quilez).

The term multiplies the ambient light only. Where the analysis corrects the field (divides
an overestimating part's distances by its Lipschitz bound L), the corrected field reads up
to L times short even in the open above a surface, which would read as occlusion. The
samples there read the field as written, ``sceneSDFAsWritten``: the corrected parts
undivided by the L the analysis divided them by, every other part as it is. Occlusion needs
no bound (nothing marches on it), only distances to the surfaces nearby, and the field as
written overestimates those by at most L, the bound the analysis proved.

With adaptive anti-aliasing the extra rays of an edge pixel take the occlusion of its
centre ray (the edge error against 8 x 8 supersampling barely changes: 2.74x to 2.71x on
the gems showcase scene at 160 x 90), which saves each of them the samples.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..expr import glsl_float
from ..options import value_of
from . import antialias
from .base import Effect, Frame

SAMPLES = 5
DECAY = 0.75  # each sample weighs this times the one below it
AS_WRITTEN = "sceneSDFAsWritten"  # the uncorrected scene function the samples read on a corrected field


def heights(radius: float) -> list[float]:
    first = radius / (2 * SAMPLES)
    spacing = (radius - first) / (SAMPLES - 1)
    return [first + spacing * i for i in range(SAMPLES)]


def reads_as_written(frame: Frame) -> bool:
    """Whether the analysis corrected some part of the field (then the samples read :data:`AS_WRITTEN`)."""
    return frame.correction_lipschitz > 1.0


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
        corrected = reads_as_written(frame)
        return dict(samples=SAMPLES, first=glsl_float(hs[0]), spacing=glsl_float(hs[1] - hs[0]),
                    radius=glsl_float(radius), decay=glsl_float(DECAY), total=glsl_float(round(total, 6)),
                    corrected=corrected, lipschitz_text=f"{frame.correction_lipschitz:.4g}",
                    field=AS_WRITTEN if corrected else "sceneSDF", shared=antialias.adaptive(frame))


EFFECT = AmbientOcclusion("ambient_occlusion", "ambient occlusion: the field's shortfall along the normal darkens the "
                          "ambient light", "ambient_occlusion.glsl.j2", summary="ambient occlusion",
                          when="look(ao: on)")
