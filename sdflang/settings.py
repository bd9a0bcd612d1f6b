"""The scene's settings after checking: materials, lights, camera and marcher.

A file that states none of them gets the thesis's set-up (chapters 3, 4 and 7):
the eye at (0, 0, -1) looking at the screen plane z = 0, 128 steps, epsilon 0.001
at distance 1 (growing with distance), far plane 20, ambient 0.2, one point light at
(3, 3, 1) casting no shadow, a palette of colours by material id and a black
background. Every stated setting keeps the span of the statement that stated it, so
that generated code maps back to it.

The statements (declared option by option in :mod:`sdflang.options`, checked by
:mod:`sdflang.check_settings`)::

    material NAME = material(color: (r, g, b), ambient: 0.2, diffuse: 1, specular: 0,
                             shininess: 3 | exponent: 8, texture: iChannel0,
                             projection: spherical, scale: 1, blend: (iChannel1, iChannel2, 8),
                             mask_scale: 1, mask_gain: 1)
    material ID = material(...)
    light point(position: (x, y, z), color: (r, g, b), intensity: 1,
                attenuation: (kc, kl, kq), shadow: none | hard | soft, softness: 8, specular: on | off)
    light directional(direction: (x, y, z), color, intensity, shadow, softness, specular)
    camera(eye: (0, 0, -1), target: (0, 0, 0), fov: 53.13, orbit: none | mouse)
    marcher(steps: 128, epsilon: 0.001, far: 20, step_factor: auto | global | k,
            background: (0, 0, 0), hit: absolute | signed,
            normals: tetrahedron | central | forward)
    look(style: modern | thesis, aa: 1, aa_mode: uniform | adaptive, ao: off | on, fog: 0, ...)

A file that states no ``look(...)`` gets the modern style (:class:`Look`); ``look(style:
thesis)`` keeps the thesis's picture. In the modern style a scene that names no light gets
:data:`MODERN_LIGHTS` instead of the thesis's single point light.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional, Union

from .source import Span

Vec3 = tuple[float, float, float]

# The default colours by material id (id modulo the palette's length): white first,
# as the thesis's "hello world" sphere, then the red and blue of its figure 7.1.
PALETTE: tuple[Vec3, ...] = (
    (1.0, 1.0, 1.0),
    (0.9, 0.2, 0.2),
    (0.2, 0.4, 0.9),
    (0.25, 0.75, 0.3),
    (0.95, 0.8, 0.25),
    (0.65, 0.35, 0.85),
    (0.25, 0.8, 0.8),
    (0.95, 0.55, 0.2),
)

# The thesis's camera: the screen (uv spans [-0.5, 0.5] on the shorter side) at
# distance 1 from the eye, i.e. a field of view of 2*atan(0.5) on the shorter side.
THESIS_FOV = math.degrees(2.0 * math.atan(0.5))

POINT = "point"
DIRECTIONAL = "directional"
SHADOWS = ("none", "hard", "soft")
PROJECTIONS = ("spherical", "planar", "planar_xz", "planar_yz", "triplanar")


@dataclass(frozen=True)
class Blend:
    """The thesis's homotopy of two textures: mix(first, second, m^power), m = min(gain * red of ``mask``, 1)
    read at uv * scale (figure 7.2 reads its mask at uv * 0.25 with gain 2)."""

    channel: int
    mask: int
    power: float
    scale: float = 1.0
    gain: float = 1.0


@dataclass(frozen=True)
class Texture:
    channel: int
    projection: str = "spherical"
    scale: float = 1.0
    blend: Optional[Blend] = None

    @property
    def channels(self) -> tuple[int, ...]:
        extra = (self.blend.channel, self.blend.mask) if self.blend else ()
        return tuple(sorted({self.channel, *extra}))


@dataclass(frozen=True)
class MaterialSpec:
    """A material: colour (x texture) and Phong coefficients; specular is h(x) = x^exponent."""

    material_id: int
    name: Optional[str]
    color: Vec3
    ambient: float = 0.2
    diffuse: float = 1.0
    specular: float = 0.0
    exponent: float = 8.0
    texture: Optional[Texture] = None
    span: Optional[Span] = None  # None for a palette material nobody stated
    # Values of options declared without a field here (sdflang.options), by name: what a newly
    # declared option's effect reads through sdflang.options.value_of.
    extra: tuple[tuple[str, object], ...] = ()
    # Options whose value depends on time, by name: the expression (sdflang.expr.Expr, or Vec for
    # a vector); the fields above hold their values at time 0.
    motion: tuple[tuple[str, object], ...] = ()


def palette_material(material_id: int) -> MaterialSpec:
    return MaterialSpec(material_id, None, PALETTE[material_id % len(PALETTE)])


@dataclass(frozen=True)
class Light:
    """A point light at ``vector``, or a directional one whose unit ``vector`` points towards the light."""

    kind: str
    vector: Vec3
    color: Vec3 = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    attenuation: Vec3 = (1.0, 0.0, 0.0)  # (kc, kl, kq): 1 / (kc + kl d + kq d^2)
    shadow: str = "none"
    softness: float = 8.0  # Quilez's k: larger is harder
    specular: bool = True  # off: this light adds no specular term (the thesis's directional light, figure 4.4)
    span: Optional[Span] = None
    # Values of options declared without a field here (sdflang.options), by name: what a newly
    # declared option's effect reads through sdflang.options.value_of.
    extra: tuple[tuple[str, object], ...] = ()
    # Options whose value depends on time, by name: the expression (sdflang.expr.Expr, or Vec for
    # a vector); the fields above hold their values at time 0.
    motion: tuple[tuple[str, object], ...] = ()

    @property
    def attenuated(self) -> bool:
        return self.attenuation != (1.0, 0.0, 0.0)


DEFAULT_LIGHT = Light(POINT, (3.0, 3.0, 1.0))


@dataclass(frozen=True)
class Camera:
    eye: Vec3 = (0.0, 0.0, -1.0)
    target: Vec3 = (0.0, 0.0, 0.0)
    fov: float = THESIS_FOV  # degrees, across the shorter side of the image
    orbit: bool = False
    span: Optional[Span] = None
    # Values of options declared without a field here (sdflang.options), by name: what a newly
    # declared option's effect reads through sdflang.options.value_of.
    extra: tuple[tuple[str, object], ...] = ()
    # Options whose value depends on time, by name: the expression (sdflang.expr.Expr, or Vec for
    # a vector); the fields above hold their values at time 0.
    motion: tuple[tuple[str, object], ...] = ()

    @property
    def is_thesis(self) -> bool:
        """The thesis's camera exactly: eye (0,0,-1), screen z = 0, no orbit, nothing moving."""
        return (not self.motion and self.eye == (0.0, 0.0, -1.0) and self.target[:2] == (0.0, 0.0) and self.target[2] > -1.0
                and math.isclose(self.fov, THESIS_FOV, rel_tol=1e-12) and not self.orbit)

    @property
    def focal(self) -> float:
        """Distance from the eye to the screen in uv units (1 for the thesis)."""
        return 0.5 / math.tan(math.radians(self.fov) / 2.0)


@dataclass(frozen=True)
class Marcher:
    steps: int = 128
    epsilon: float = 0.001
    far: float = 20.0
    step_factor: Union[str, float] = "auto"  # "auto", "global" or a number in (0, 1]
    background: Vec3 = (0.0, 0.0, 0.0)
    # The hit test: "absolute" |d| < eps (chapter 6's fix: a ray that lands inside walks
    # back out) or "signed" d < eps (the thesis's first marcher, for its figure 6.2).
    hit: str = "absolute"
    # The gradient scheme of the normals: "tetrahedron" (4 evaluations), "central"
    # (6 evaluations) or "forward" (4 evaluations, the thesis's chapter 1).
    normals: str = "tetrahedron"
    span: Optional[Span] = None
    # Values of options declared without a field here (sdflang.options), by name: what a newly
    # declared option's effect reads through sdflang.options.value_of.
    extra: tuple[tuple[str, object], ...] = ()
    # The options the scene's marcher(...) states, with the span of each value: what
    # ``--quality`` presets leave alone (sdflang.quality).
    stated: tuple[tuple[str, Span], ...] = ()


HIT_TESTS = ("absolute", "signed")
NORMAL_SCHEMES = ("tetrahedron", "central", "forward")


STYLES = ("modern", "thesis")
AA_MODES = ("uniform", "adaptive")
VIEWS_2D = ("field", "clean")


@dataclass(frozen=True)
class Look:
    """How the picture is made from the shaded hits: ``look(style: ...)`` and the effects it asks for.

    ``style: thesis`` is the thesis's picture (Phong summed and clamped in display values, a
    constant ambient, a flat background); ``modern``, the default, shades in linear light with a
    sky, a horizon fog fade, hemisphere ambient and tone mapping, and writes sRGB. ``aa`` is the
    samples per pixel side (``aa_mode: adaptive`` takes them only on edges), ``ao`` the ambient
    occlusion from the field, ``fog`` an extra exponential fog density per unit of distance.
    """

    style: str = "modern"
    aa: int = 1
    aa_mode: str = "uniform"
    ao: bool = False
    fog: float = 0.0
    span: Optional[Span] = None
    # Values of options declared without a field here (sdflang.options), by name.
    extra: tuple[tuple[str, object], ...] = ()
    # Options whose value depends on time, by name: the expression (sdflang.expr.Expr, or Vec for
    # a vector); the fields above hold their values at time 0.
    motion: tuple[tuple[str, object], ...] = ()

    @property
    def thesis(self) -> bool:
        return self.style == "thesis"


THESIS_LOOK = Look(style="thesis")

# The modern style's lights where the scene states none: a warm key light from above, right and
# in front, and a soft cool fill from the other side with no highlight (neither casts a shadow, so
# the default costs the scene evaluations the thesis's default light costs). Their intensities
# (and the sky's light) leave a white surface under the key light at about 0.8 in linear light,
# as paint reflects, rather than washing it out.
KEY_LIGHT = Light(DIRECTIONAL, (0.4466625, 0.8436958, -0.297775), color=(1.0, 0.95, 0.88), intensity=0.8)
FILL_LIGHT = Light(DIRECTIONAL, (-0.7547319, 0.3522082, 0.5534701), color=(0.7, 0.8, 1.0), intensity=0.2,
                   specular=False)
MODERN_LIGHTS = (KEY_LIGHT, FILL_LIGHT)


@dataclass(frozen=True)
class Settings:
    materials: tuple[MaterialSpec, ...] = ()  # the stated ones
    lights: tuple[Light, ...] = (DEFAULT_LIGHT,)
    camera: Camera = field(default_factory=Camera)
    marcher: Marcher = field(default_factory=Marcher)
    look: Look = field(default_factory=lambda: THESIS_LOOK)

    @property
    def moving(self) -> bool:
        """Whether a setting depends on time (the camera, a light, a material or the look)."""
        return any(item.motion for item in (*self.materials, *self.lights, self.camera, self.look))

    def material(self, material_id: int) -> MaterialSpec:
        """The stated material of this id, or the palette's."""
        for material in self.materials:
            if material.material_id == material_id:
                return material
        return palette_material(material_id)
