"""The types every effect module shares: :class:`Effect`, the :class:`Frame` it is given,
:class:`Surfaces`, :class:`LightLine` and :func:`vec3_literal`.

They live here, not in the package's ``__init__``, so that the effect modules import this
module and never their own package (whose ``__init__`` imports them to list :data:`EFFECTS`).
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
    # The regions that hold the scene's solid (sdflang.ray_bounds), None where nothing bounds it.
    bounds: Optional[tuple] = None
    # The primary hit test's tolerance (a, b) on the true field, GLSL: a hit where |d| < max(a, b t);
    # where hit_scale is set, the field is corrected (the raw one divided by up to L), and so is the
    # tolerance: the test is |d| < HIT_SCALE * max(a, b t), HIT_SCALE = 1/L.
    tolerance: str = "vec2(EPSILON)"
    hit_scale: bool = False
    relax: bool = False  # the primary march over-relaxes (RELAX)
    correction_lipschitz: float = 1.0  # the largest L the plan's local corrections divide the field by (1: none)
    ray_field: bool = False  # a correction bounds the field along the marched ray: march(), shadowHard() set sdfRay

    @property
    def lights(self) -> tuple[Light, ...]:
        return self.scene.settings.lights

    @property
    def convex_bounds(self) -> bool:
        """One convex region holds the solid: a ray that leaves it never meets the scene again, so
        a march ends there instead of asking ``sceneSpan`` for a next part (inside the loop, a
        call that a warp of the GPU repeats for each lane that leaves at another step)."""
        return self.bounds is not None and len(self.bounds) == 1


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


def moving_glsl(ir, name: str) -> Optional[str]:
    """GLSL (reading ``iTime``) of option ``name`` of a settings IR object where it depends on time, else None."""
    from ..expr import Vec, to_glsl, vec_glsl

    expression = dict(ir.motion).get(name)
    if expression is None:
        return None
    return vec_glsl(expression) if isinstance(expression, Vec) else to_glsl(expression)


def light_vector_glsl(light: Light) -> str:
    """A light's position (point) or direction towards it (directional, unit length) as GLSL."""
    moving = moving_glsl(light, "position" if light.kind == "point" else "direction")
    if moving is None:
        return vec3_literal(light.vector)
    return moving if light.kind == "point" else f"normalize({moving})"


def light_rgb_glsl(light: Light) -> Optional[str]:
    """A light's colour x intensity as GLSL where either depends on time, else None (a literal)."""
    color, intensity = moving_glsl(light, "color"), moving_glsl(light, "intensity")
    if color is None and intensity is None:
        return None
    color = color or vec3_literal(light.color)
    if intensity is None:
        return color if light.intensity == 1.0 else f"{color} * {glsl_float(light.intensity)}"
    return f"{color} * ({intensity})"
