"""Anti-aliasing (``look(aa: N)``): N x N rays per pixel, averaged, or only on edges (``aa_mode: adaptive``).

The pixel's colour is a function ``rayColor(fragCoord)`` of the ray through a point of the
pixel; ``mainImage`` averages it over an N x N grid of points spread evenly over the pixel
(in linear light in the modern style, so that an edge blends as light does). The adaptive
mode shoots the centre ray first and the N x N grid only where the pixel's area holds an
edge: the centre's normal, depth or material id differs from a neighbour's in the 2 x 2
block of pixels a GPU shades together (``dFdx``/``dFdy``), or an unshaded ray through the
pixel's outer corner (the corner away from the block's middle, which the next blocks share)
misses where the centre hits (or hits where it misses), lands at another depth, or lands off
the centre's tangent plane by more than 0.25 of its distance from the centre's hit (a crease;
templates/antialias.glsl.j2 derives the fraction from the normal test's 0.3). Derivatives
alone miss every edge that falls between two blocks; the corner ray costs a march, no normal
and no shading (a material boundary between blocks is a crease or a depth jump in a union,
which the tangent plane or the depth shows). The four pixels of a block trace their edge pixels'
rays together, one edge pixel after another, each pixel a quarter of its rays, and add them up
through the derivatives (``blockSum``): a GPU runs a warp's pixels in step, so a warp waits for as
many rays as its busiest block has edge pixels rather than for N x N whenever one pixel is an edge.
The cost is the corner ray plus those rounds (docs/showcase.md gives frame times).
"""

from __future__ import annotations

from dataclasses import dataclass

from .base import Effect, Frame


def samples(frame: Frame) -> int:
    """Rays per pixel side: look(aa:), or 1 in a debug view (each pixel shows one ray's data)."""
    return 1 if frame.view is not None else frame.scene.settings.look.aa


def adaptive(frame: Frame) -> bool:
    """Whether the shader anti-aliases adaptively (only edge pixels take the N x N rays)."""
    return samples(frame) > 1 and frame.scene.settings.look.aa_mode == "adaptive"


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
                          edge_key=look.aa_mode == "adaptive", modern=not look.thesis, encode=encode,
                          shared_occlusion=look.ao)


EFFECT = Antialias("antialias", "anti-aliasing: aa x aa rays per pixel averaged, on every pixel or (adaptive) only "
                   "where the depth, normal or material id jumps between the pixel's centre and its "
                   "neighbours' or its outer corner's ray misses, jumps in depth or leaves its tangent plane", "antialias.glsl.j2",
                   summary="anti-aliasing", when="look(aa: N) with N > 1")
