"""The modern look (``look(style: modern)``, the default): linear light, sky, fog fade, hemisphere ambient, tone mapping.

Colours in the scene (materials, sky, lights) are sRGB values as a colour picker gives
them; the shader turns the material colours into linear light, shades there, tone maps
the result and writes sRGB. The sky and hemisphere colours are folded to linear light
at compile time.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..expr import glsl_float
from ..options import value_of
from .base import Effect, Frame, moving_glsl, vec3_literal

# The sky's colours (sRGB) where the scene's look(...) states none.
ZENITH = (0.36, 0.56, 0.86)
HORIZON = (0.80, 0.86, 0.93)
GROUND_SHADE = 0.72  # the sky below the horizon: the horizon's colour times this
SKY_LIGHT_LUMINANCE = 0.72  # the hemisphere light's brightness straight up (times a material's ambient)
GROUND_LIGHT_LUMINANCE = 0.24  # and straight down: light bounced off the ground


def srgb_to_linear(c: float) -> float:
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


def linear(color) -> tuple[float, ...]:
    """Linear light of an sRGB colour, clamped to [0, 1] first (a colour above 1 is warned about when
    stated; its linear value could overflow a 32-bit float)."""
    return tuple(srgb_to_linear(min(max(float(c), 0.0), 1.0)) for c in color)


def _luminance(color) -> float:
    return 0.2126 * color[0] + 0.7152 * color[1] + 0.0722 * color[2]


def _scaled(color, luminance: float) -> tuple[float, ...]:
    scale = luminance / max(_luminance(color), 1e-6)
    return tuple(round(c * scale, 6) for c in color)


def _rounded(color) -> tuple[float, ...]:
    return tuple(round(c, 6) for c in color)


def flat_background(frame: Frame):
    """The one colour (sRGB) behind the scene, where look(background: ...) or marcher(background: ...)
    states one; None for the sky gradient."""
    settings = frame.scene.settings
    stated = value_of(settings.look, "background")
    if stated is not None:
        return stated
    if "background" in dict(settings.marcher.stated):
        return settings.marcher.background
    return None


@dataclass(frozen=True)
class ModernLook(Effect):
    def used(self, frame: Frame) -> bool:
        return not frame.scene.settings.look.thesis

    def span(self, frame: Frame):
        return frame.scene.settings.look.span or frame.default_span

    def context(self, frame: Frame) -> dict:
        look = frame.scene.settings.look
        zenith = value_of(look, "sky")
        horizon = value_of(look, "horizon")
        background = flat_background(frame)
        ground = tuple(c * GROUND_SHADE for c in horizon)
        middle = tuple(0.5 * (a + b) for a, b in zip(linear(zenith), linear(horizon)))
        if background is not None:
            description = f"the flat background ({', '.join(f'{c:g}' for c in background)})"
        else:
            description = "the horizon's colour turning to the zenith's above and a darker one below"
        return dict(
            flat_background=background is not None,
            background=vec3_literal(_rounded(linear(background))) if background is not None else "",
            sky_description=description,
            zenith=vec3_literal(_rounded(linear(zenith))),
            horizon=vec3_literal(_rounded(linear(horizon))),
            ground=vec3_literal(_rounded(linear(ground))),
            sky_light=vec3_literal(_scaled(middle, SKY_LIGHT_LUMINANCE)),
            ground_light=vec3_literal(_scaled(linear(ground), GROUND_LIGHT_LUMINANCE)),
            fog=moving_glsl(look, "fog") or (glsl_float(look.fog) if look.fog > 0 else ""),
            fog_text=f"{look.fog:g} at time 0, moving" if look.motion else f"{look.fog:g}",
        )


EFFECT = ModernLook("look_modern", "the modern look: sRGB <-> linear light, ACES tone mapping, the sky gradient, "
                    "hemisphere ambient and the fog that fades hits into the sky by the far plane",
                    "look_modern.glsl.j2", summary="modern look", when="unless look(style: thesis)")
