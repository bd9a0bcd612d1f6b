"""Anti-aliasing (``look(aa: N)``): N x N rays per pixel, averaged, or only on edges (``aa_mode: adaptive``).

The pixel's colour is a function ``rayColor(fragCoord)`` of the ray through a point of the
pixel; ``mainImage`` averages it over an N x N grid of points spread evenly over the pixel
(in linear light in the modern style, so that an edge blends as light does). The adaptive
mode shoots the centre ray first and the N x N grid only where the centre's normal, depth
or colour differs from a neighbour's (``dFdx``/``dFdy`` across the 2 x 2 block of pixels a
GPU shades together) or the ray grazes a surface; its cost is the edge pixels' share.
"""

from __future__ import annotations

from dataclasses import dataclass

from .base import Effect, Frame


def samples(frame: Frame) -> int:
    """Rays per pixel side: look(aa:), or 1 in a debug view (each pixel shows one ray's data)."""
    return 1 if frame.view is not None else frame.scene.settings.look.aa


@dataclass(frozen=True)
class Antialias(Effect):
    def used(self, frame: Frame) -> bool:
        return samples(frame) > 1

    def functions(self, frame: Frame) -> list:
        return []  # mainImage's loop (the template's macro), written with mainImage

    def span(self, frame: Frame):
        return frame.scene.settings.look.span or frame.default_span

    def main_image(self, frame: Frame, encode: str) -> str:
        look = frame.scene.settings.look
        count = samples(frame)
        return self.macro("main_image", {}, samples=count, samples_float=f"{count}.0",
                          edge_key=look.aa_mode == "adaptive", modern=not look.thesis, encode=encode)


EFFECT = Antialias("antialias", "anti-aliasing: aa x aa rays per pixel averaged, on every pixel or (adaptive) only "
                   "where the centre ray's depth, normal or colour jumps", "antialias.glsl.j2",
                   summary="anti-aliasing", when="look(aa: N) with N > 1")
