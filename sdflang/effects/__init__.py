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

The options that turn an effect on declare its name (:mod:`sdflang.options`,
``Option.effects``), which is how the docs list them together. Adding an effect is adding
one module with its template, its name to :data:`EFFECTS`, and its option's declaration.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

from ..expr import glsl_float
from ..scene import Scene
from ..settings import Light, MaterialSpec
from ..source import Span
from ..source_map import Chunk
from ..template_loader import environment


def vec3_literal(values) -> str:
    items = [glsl_float(float(v)) for v in values]
    if len(set(items)) == 1:
        return f"vec3({items[0]})"
    return f"vec3({', '.join(items)})"


@dataclass(frozen=True)
class Surfaces:
    """The scene's materials and what the lighting code reads of them."""

    materials: tuple[MaterialSpec, ...]
    lookup: bool  # more than one look: a sceneSurface lookup by id
    fields: tuple[str, ...]  # coefficients that differ between materials (Surface struct fields)
    specular: bool  # some material has a specular term

    def coefficient(self, name: str) -> str:
        if name in self.fields:
            return f"s.{name}"
        return glsl_float(getattr(self.materials[0], name))


@dataclass(frozen=True)
class Frame:
    """What the effects see of the 3D scene being emitted."""

    scene: Scene
    surfaces: Surfaces
    step: str  # the march's step: "d" or "STEP_FACTOR * d"
    view: Optional[str]  # the debug view asked for (sdflang.views), None without
    default_span: Span  # the scene expression's, for parts no statement asked for
    used: frozenset = field(default_factory=frozenset)  # the names of the effects in use

    @property
    def lights(self) -> tuple[Light, ...]:
        return self.scene.settings.lights


@dataclass(frozen=True)
class LightLine:
    """A line of a light's block and the name it computes, used in the light's contribution."""

    line: str
    name: str


@dataclass(frozen=True)
class Effect(ABC):
    """A part of the shader; subclasses say when it is used and what it contributes (see the module)."""

    name: str
    doc: str
    template: str
    folder: Optional[Path] = None  # where the template is, when not in the package's templates/
    summary: str = ""  # its words in the shader's first comment ("shadows")
    when: str = ""  # when the shader has it, for the docs ("a light with shadow: hard")

    @abstractmethod
    def used(self, frame: Frame) -> bool:
        """Whether the scene's shader has this effect."""

    def context(self, frame: Frame) -> dict:
        """The template's variables."""
        return {}

    def span(self, frame: Frame) -> Optional[Span]:
        """The statement its functions map back to."""
        return frame.default_span

    def functions(self, frame: Frame) -> list[Chunk]:
        return [Chunk(self.render(self.context(frame)), self.span(frame))]

    def prologue(self, frame: Frame) -> list[str]:
        return []

    def light_factors(self, frame: Frame, light: Light) -> list[LightLine]:
        return []

    def light_terms(self, frame: Frame, light: Light) -> list[LightLine]:
        return []

    def after_shade(self, frame: Frame) -> list[str]:
        return []

    # --- the template ---

    def _template(self):
        return environment(self.folder).get_template(self.template)

    def render(self, context: dict) -> str:
        return self._template().render(**context)

    def macro(self, name: str, context: dict, **arguments) -> str:
        """A macro of the template (a line it adds elsewhere), rendered with ``arguments``."""
        module = self._template().make_module(vars=context)
        return str(getattr(module, name)(**arguments)).rstrip("\n")


def _effects() -> list[Effect]:
    from . import march, normals, shadow_hard, shadow_soft, specular, texture, views

    return [views.EFFECT, march.EFFECT, normals.EFFECT, specular.EFFECT, shadow_hard.EFFECT, shadow_soft.EFFECT,
            texture.EFFECT]


# Every effect, in the order its functions appear in the shader (views first: the march records
# what they show; the march before the normals and shadows that call sceneSDF the same way).
EFFECTS: list[Effect] = _effects()


def effect(name: str) -> Effect:
    for candidate in EFFECTS:
        if candidate.name == name:
            return candidate
    raise KeyError(name)
