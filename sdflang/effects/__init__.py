"""The shadertoy target's effects: each part of the shader that a setting turns on or selects, one module each.

An effect (:class:`Effect`) has one template (``templates/NAME.glsl.j2``: the GLSL
functions it adds, and macros for the lines it adds elsewhere) and says, for the scene
being emitted (a :class:`Frame`), whether it is used and what it contributes:

* ``functions``: its template rendered as chunks of the shader, in the order of :data:`EFFECTS`;
* ``prologue``: lines at the start of ``shade()`` (``vec3 v = -rd;``, a shadow ray's origin);
* ``light_factors`` / ``light_terms``: for each light, lines that compute a factor of its
  contribution (a shadow's ``lit``) or a term added to its diffuse term (``specular``);
* ``after_shade``: lines of ``mainImage`` after a hit is shaded (``color``, ``p``, ``n``,
  ``t``, ``rd`` and ``eps`` in scope), for effects that change the shaded colour.

The shared types are in :mod:`sdflang.effects.base`, which the effect modules import
(never this package's ``__init__``, which imports them). The options that turn an effect on
declare its name (:mod:`sdflang.options`, ``Option.effects``), which is how the docs list
them together. Adding an effect is adding one module with its template (importing what it
needs from ``.base``), its name to :data:`EFFECTS`, and its option's declaration.
"""

from __future__ import annotations

from . import ambient_occlusion, antialias, look_modern, march, normals, pattern, shadow_hard, shadow_soft, specular, texture, views
from .base import Effect, Frame, LightLine, Surfaces, light_rgb_glsl, light_vector_glsl, moving_glsl, vec3_literal

__all__ = ["EFFECTS", "Effect", "Frame", "LightLine", "Surfaces", "effect", "light_rgb_glsl", "light_vector_glsl",
           "moving_glsl", "vec3_literal"]

# Every effect, in the order its functions appear in the shader (views first: the march records
# what they show; the march before the normals and shadows that call sceneSDF the same way).
EFFECTS: list[Effect] = [views.EFFECT, march.EFFECT, normals.EFFECT, specular.EFFECT, shadow_hard.EFFECT,
                         shadow_soft.EFFECT, texture.EFFECT, pattern.EFFECT, ambient_occlusion.EFFECT, look_modern.EFFECT,
                         antialias.EFFECT]


def effect(name: str) -> Effect:
    for candidate in EFFECTS:
        if candidate.name == name:
            return candidate
    raise KeyError(name)
