"""The settings catalogue: one declaration per option of the settings statements.

``material``, ``light point``, ``light directional``, ``camera``, ``marcher`` and ``look`` take
named options, each declared once here as an :class:`Option`: its name, kind, valid
range, default, doc, the bench's sweep values, the shader effect it turns on or
selects (a module of :mod:`sdflang.effects`) and the float32 constants the emitter
derives from it. Everything else reads these declarations:

* the checker (:mod:`sdflang.check_settings`) binds and validates arguments against
  them and builds the :mod:`sdflang.settings` IR;
* the bench (:mod:`sdflang.bench`) sweeps the options that declare sweep values;
* the docs (:mod:`sdflang.docs`) list them in docs/catalogue.md and the editor keyword lists;
* the emitter's effects read the values through :func:`value_of`.

Adding an option is adding one :class:`Option` to its constructor in
:data:`CONSTRUCTORS`: an option whose name is not a field of the settings IR class is
kept in that object's ``extra`` values, where its effect reads it.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Callable, Mapping, Optional

from .settings import (AA_MODES, DIRECTIONAL, HIT_TESTS, NORMAL_SCHEMES, POINT, PROJECTIONS, SHADOWS, STYLES, THESIS_FOV,
                       VIEWS_2D, Camera, Light, Look, Marcher, MaterialSpec)

NUMBER = "number"
COUNT = "count"  # an integer >= 1
VEC3 = "vec3"
COLOR = "color"  # a vec3 (r, g, b): a warning above 1
SYMBOL = "symbol"
CHANNEL = "channel"  # iChannel0..3
BLEND = "blend"  # (iChannelA, iChannelB, power)
FACTOR = "factor"  # a symbol or a number

CHANNELS = tuple(f"iChannel{i}" for i in range(4))
SCENE_FORMS = ("flat", "tree", "loop", "grid")  # marcher(form: ...): sdflang.bvh, sdflang.instances, sdflang.cull_grid
# marcher(form: auto), the default: the form each target writes (sdflang.march_plan.form_of)
FORM_CHOICES = ("auto",) + SCENE_FORMS
MAX_STEPS = 100000
FLOAT32_MAX = 3.4028234663852886e38
# The smallest normal float32: a GPU may flush anything smaller to 0 (GLSL ES 3.00 allows it),
# so an option that must be > 0 must be at least this to stay > 0 in the shader.
FLOAT32_MIN_NORMAL = 1.1754943508222875e-38


@dataclass(frozen=True)
class Derived:
    """A float32 constant the emitter computes from a statement's values (stated or default).

    ``compute`` maps the statement's values by option name to the constants (an empty
    tuple where the emitter writes none, e.g. no orbit radius without an orbit); the
    checker reports an error at the declaring option when one is not a finite float32
    (or, if ``positive``, is below the smallest normal float32, which a GPU may make 0).
    """

    name: str
    compute: Callable[[Mapping[str, object]], tuple[float, ...]]
    positive: bool = False  # must also be at least the smallest normal float32 (a divisor, a length)


@dataclass(frozen=True)
class Option:
    name: str
    kind: str
    doc: str
    default: object = None  # in the scene's terms (a symbol, a tuple); None: see default_text
    default_text: str = ""  # how the docs state a default that is not one value
    symbols: tuple[str, ...] = ()
    minimum: Optional[float] = None  # values must be >= minimum (or > when exclusive)
    exclusive: bool = False
    maximum: Optional[float] = None
    sweep: tuple = ()  # the bench's default sweep (none: the bench does not vary it)
    strict: object = None  # the bench's reference render's value (with sweep; None: the scene's own)
    effects: tuple[str, ...] = ()  # the effects (sdflang.effects) this option turns on or selects
    derived: tuple[Derived, ...] = ()
    field: str = ""  # the settings IR's attribute (default: the name); see value_of
    to_ir: Optional[Callable[[object], object]] = None  # checked value -> IR value (e.g. "mouse" -> True)
    moving: bool = False  # may depend on time (the IR's motion holds the expression)

    @property
    def attribute(self) -> str:
        return self.field or self.name

    def ir_value(self, value):
        return value if self.to_ir is None else self.to_ir(value)

    def parse_text(self, text: str):
        """A value of this option written on a command line (``bench --sweep``); ValueError if invalid."""
        text = text.strip()
        if self.symbols and text in self.symbols:
            return text
        if self.kind == SYMBOL:
            raise ValueError(f"must be one of {', '.join(self.symbols)}")
        if self.kind not in (NUMBER, COUNT, FACTOR):
            raise ValueError(f"a {self.kind} cannot be given on the command line")
        try:
            value = int(text) if self.kind == COUNT else float(text)
        except ValueError:
            expected = "a whole number" if self.kind == COUNT else "a number"
            names = f" or one of {', '.join(self.symbols)}" if self.symbols else ""
            raise ValueError(f"must be {expected}{names}") from None
        problem = self.out_of_range(value)
        if problem:
            raise ValueError(f"must be {problem}")
        return value

    def out_of_range(self, value: float) -> str:
        """What ``value`` violates (``> 0``, ``<= 1``, ...), or "" when it is in range."""
        if not math.isfinite(value):
            return "finite"
        if self.kind == COUNT and (value != int(value) or not 1 <= value <= MAX_STEPS):
            return f"a whole number from 1 to {MAX_STEPS}"
        if self.minimum is not None:
            if self.exclusive and value <= self.minimum:
                return f"> {self.minimum:g}"
            if not self.exclusive and value < self.minimum:
                return f">= {self.minimum:g}"
        if self.maximum is not None and value > self.maximum:
            return f"<= {self.maximum:g}"
        if self.exclusive and self.minimum == 0 and value < FLOAT32_MIN_NORMAL:
            return f">= {FLOAT32_MIN_NORMAL:g}, the smallest normal 32-bit float (a GPU may make less 0)"
        return ""


@dataclass(frozen=True)
class Constructor:
    name: str
    options: tuple[Option, ...]
    required: tuple[str, ...] = ()

    @property
    def signature(self) -> str:
        return f"{self.name}({', '.join(o.name for o in self.options)})"

    def option(self, name: str) -> Option:
        for option in self.options:
            if option.name == name:
                return option
        raise KeyError(name)


# --- derived constants ------------------------------------------------------------------------


def _focal(values) -> tuple[float, ...]:
    return (0.5 / math.tan(math.radians(values["fov"]) / 2.0),)


def _orbit_radius(values) -> tuple[float, ...]:
    if values["orbit"] != "mouse":
        return ()
    return (math.sqrt(sum((e - t) ** 2 for e, t in zip(values["eye"], values["target"]))),)


def _light_rgb(values) -> tuple[float, ...]:
    return tuple(c * values["intensity"] for c in values["color"])


_ORBIT_RADIUS = Derived("orbit radius |eye - target|", _orbit_radius, positive=True)
_COLOR_TIMES_INTENSITY = Derived("colour x intensity", _light_rgb)

# --- the declarations ----------------------------------------------------------------------------

_SHADOW = (Option("shadow", SYMBOL, "shadows cast by this light", "none", symbols=SHADOWS, effects=("shadow_hard", "shadow_soft")),
           Option("softness", NUMBER, "penumbra hardness k of a soft shadow (larger is harder)", 8.0,
                  minimum=0, exclusive=True, effects=("shadow_soft",)),
           Option("specular", SYMBOL, "whether this light adds a specular term to the materials that have one",
                  "on", symbols=("on", "off"), effects=("specular",), to_ir=lambda s: s == "on"))
_LIGHT_COMMON = (Option("color", COLOR, "the light's colour", (1.0, 1.0, 1.0), minimum=0, derived=(_COLOR_TIMES_INTENSITY,),
                        moving=True),
                 Option("intensity", NUMBER, "the light's intensity", 1.0, minimum=0, derived=(_COLOR_TIMES_INTENSITY,),
                        moving=True))

CONSTRUCTORS: dict[str, Constructor] = {
    "material": Constructor("material", (
        Option("color", COLOR, "the base colour (r, g, b)", default_text="the palette's colour of the id; white with a texture",
               minimum=0, moving=True),
        Option("ambient", NUMBER, "ambient intensity", 0.2, minimum=0),
        Option("diffuse", NUMBER, "diffuse coefficient", 1.0, minimum=0),
        Option("specular", NUMBER, "specular coefficient", 0.0, minimum=0, effects=("specular",)),
        Option("shininess", NUMBER, "the thesis's k of h_k(x) = x^(2^k)", default_text="3 (exponent 8)",
               minimum=0, maximum=10, effects=("specular",)),
        Option("exponent", NUMBER, "the plain specular exponent n of x^n", 8.0, minimum=0, exclusive=True, maximum=1024,
               effects=("specular",)),
        Option("specular_color", COLOR, "the highlights' colour (modern style; the thesis's highlights are the "
               "base colour's)", (1.0, 1.0, 1.0), minimum=0, effects=("specular",)),
        Option("pattern", SYMBOL, "a filtered checkerboard or grid of lines on the plane the surface faces "
               "(for ground planes)", "none", symbols=("none", "checker", "grid"), effects=("pattern",)),
        Option("pattern_color", COLOR, "the pattern's second colour", (0.25, 0.25, 0.25), minimum=0,
               effects=("pattern",)),
        Option("pattern_scale", NUMBER, "the pattern's cells per unit", 1.0, minimum=0.001, maximum=1e6,
               effects=("pattern",)),
        Option("texture", CHANNEL, "the texture's channel", default_text="none", symbols=CHANNELS, effects=("texture",)),
        Option("projection", SYMBOL, "how the texture is laid on the surface", "spherical", symbols=PROJECTIONS,
               effects=("texture",)),
        Option("scale", NUMBER, "texture repetitions per unit", 1.0, minimum=0, exclusive=True, effects=("texture",)),
        Option("blend", BLEND, "(second texture, mask texture, n): mix through the mask shaped by x^n",
               default_text="none", effects=("texture",)),
        Option("mask_scale", NUMBER, "the blend's mask is read at uv * mask_scale", 1.0, minimum=0, exclusive=True,
               effects=("texture",)),
        Option("mask_gain", NUMBER, "the blend's mask value is min(red * mask_gain, 1) before x^n", 1.0,
               minimum=0, exclusive=True, effects=("texture",)),
    )),
    POINT: Constructor(POINT, (
        Option("position", VEC3, "where the light is", field="vector", moving=True),
        *_LIGHT_COMMON,
        Option("attenuation", VEC3, "(kc, kl, kq) of 1/(kc + kl d + kq d^2)", (1.0, 0.0, 0.0), minimum=0),
        *_SHADOW,
    ), required=("position",)),
    DIRECTIONAL: Constructor(DIRECTIONAL, (
        Option("direction", VEC3, "the direction towards the light", field="vector", moving=True),
        *_LIGHT_COMMON,
        *_SHADOW,
    ), required=("direction",)),
    "camera": Constructor("camera", (
        Option("eye", VEC3, "where the eye is", (0.0, 0.0, -1.0),
               derived=(_ORBIT_RADIUS,), moving=True),
        Option("target", VEC3, "the point the eye looks at", (0.0, 0.0, 0.0),
               derived=(_ORBIT_RADIUS,), moving=True),
        Option("fov", NUMBER, "field of view across the shorter side, in degrees", THESIS_FOV,
               minimum=0, exclusive=True, maximum=179, derived=(Derived("focal length 0.5 / tan(fov / 2)", _focal),)),
        Option("orbit", SYMBOL, "what turns the camera around the target", "none", symbols=("none", "mouse"),
               to_ir=lambda s: s == "mouse"),
    )),
    "marcher": Constructor("marcher", (
        Option("steps", COUNT, "the step limit, in full steps (a march over parts corrected by 1/L gets "
               "ceil(L) times it, at most 8)", 128, sweep=(32, 64, 128, 256), strict=4096),
        Option("epsilon", NUMBER, "hit tolerance at distance 1 (it grows with distance)", 0.001,
               minimum=0, exclusive=True, sweep=(1e-2, 1e-3, 1e-4), strict=1e-5),
        Option("far", NUMBER, "the far plane", 20.0, minimum=0, exclusive=True),
        Option("step_factor", FACTOR, "k of t += k*d: auto, global or a number in (0, 1]", "auto",
               symbols=("auto", "global"), minimum=0, exclusive=True, maximum=1,
               sweep=("auto", "global", 1.0, 0.75, 0.5), strict=0.25),
        Option("background", COLOR, "the colour of rays that hit nothing", (0.0, 0.0, 0.0), minimum=0),
        Option("hit", SYMBOL, "the hit test: absolute |d| < epsilon, or signed d < epsilon (stops inside the solid)",
               "absolute", symbols=HIT_TESTS, sweep=HIT_TESTS, strict="absolute", effects=("march",)),
        Option("bounds", SYMBOL, "clip every ray to the regions that hold the scene's solid (the analysis's boxes and "
               "planes' half-spaces): on, or off to march every ray from the eye to the far plane", "on",
               symbols=("on", "off"), sweep=("on", "off"), strict="on", effects=("march",)),
        Option("relax", FACTOR, "over-relaxation omega of the primary march, t += omega * d with Keinert et al.'s "
               "fallback (a step back where the spheres stop overlapping), where the analysis certifies the "
               "marched field as a bound: auto (measured: 1.5 where the scene has corrected parts, 1 where it is "
               "exact or a bound) or a number in [1, 1.9]", "auto", symbols=("auto",), minimum=1, maximum=1.9,
               sweep=("auto", 1.0, 1.2, 1.5, 1.8), strict=1.0, effects=("march",)),
        Option("footprint", NUMBER, "the primary hit test by the pixel's footprint: |d| < k * t * (one pixel's width at "
               "distance 1), the same share of a pixel at every resolution and distance, instead of epsilon * max(t, 1) "
               "(epsilon still sets the normals' step and the shadows' offset); 0: off", 0.0, minimum=0,
               sweep=(0.0, 0.25, 0.5, 1.0), strict=0.0, effects=("march",)),
        Option("normals", SYMBOL, "the normals' gradient scheme: tetrahedron (4 evaluations), central differences "
               "(6) or forward differences (4, the thesis's)", "tetrahedron", symbols=NORMAL_SCHEMES,
               sweep=NORMAL_SCHEMES, strict="central", effects=("normals",)),
        Option("form", SYMBOL, "how large unions are written: auto (grid in the marched 3D shader for unions of 200 "
               "operands or more, flat for smaller ones, for 2D scenes and --target sdf, whose values stay the "
               "field as written), flat (every operand at every "
               "evaluation), tree "
               "(a bounding volume hierarchy of the operands' boxes: a group farther than the distance so far is "
               "skipped; GPUs skip it, llvmpipe runs it masked), loop (like operands as rows of a constant array "
               "and a loop: a small program to compile) or grid (a grid of cells over the operands' boxes as constant "
               "data: each evaluation computes only the few operands near its cell, the field is the flat one below "
               "the cell's margin and a bound above it)", "auto", symbols=FORM_CHOICES,
               sweep=SCENE_FORMS, strict="flat"),
    )),
    "look": Constructor("look", (
        Option("style", SYMBOL, "modern: linear light, sky, fog fade, hemisphere ambient, tone mapping, sRGB; "
               "thesis: the thesis's clamped Phong on a flat background", "modern", symbols=STYLES,
               sweep=STYLES, effects=("look_modern",)),
        Option("aa", COUNT, "anti-aliasing: aa x aa samples per pixel", 1, maximum=8, sweep=(1, 2),
               effects=("antialias",)),
        Option("aa_mode", SYMBOL, "uniform: every pixel takes aa x aa samples; adaptive: only pixels on an edge "
               "(a depth, normal or material jump to a neighbour or to the pixel's corner)", "uniform", symbols=AA_MODES,
               sweep=AA_MODES, effects=("antialias",)),
        Option("ao", SYMBOL, "ambient occlusion from the field (5 samples along the normal)", "off",
               symbols=("off", "on"), sweep=("off", "on"), effects=("ambient_occlusion",),
               to_ir=lambda s: s == "on"),
        Option("ao_radius", NUMBER, "the height above the surface of the farthest occlusion sample", 0.2,
               minimum=0.001, maximum=100, effects=("ambient_occlusion",)),
        Option("fog", NUMBER, "exponential fog density per unit of distance, on top of the fade to the sky at the "
               "far plane (modern style)", 0.0, minimum=0, effects=("look_modern",), moving=True),
        Option("sky", COLOR, "the sky's colour straight up (modern style)", (0.36, 0.56, 0.86), minimum=0,
               effects=("look_modern",)),
        Option("horizon", COLOR, "the sky's colour at the horizon (modern style)", (0.80, 0.86, 0.93), minimum=0,
               effects=("look_modern",)),
        Option("background", COLOR, "one flat colour instead of the sky (modern style)",
               default_text="the sky; marcher(background: ...) where stated", minimum=0, effects=("look_modern",)),
        Option("view", SYMBOL, "how a 2D scene is drawn: field (the thesis's distance field) or clean (the shape "
               "filled, its edge anti-aliased)", "field", symbols=VIEWS_2D),
        Option("fill", COLOR, "the clean view's fill colour", (0.16, 0.42, 0.82), minimum=0),
        Option("outline", NUMBER, "the clean view's outline width in scene units (0: none)", 0.0, minimum=0,
               maximum=10),
        Option("outline_color", COLOR, "the clean view's outline colour", (0.08, 0.1, 0.16), minimum=0),
    )),
}

LIGHT_KINDS = (POINT, DIRECTIONAL)

# The settings IR class each constructor builds.
IR_CLASSES = {"material": MaterialSpec, POINT: Light, DIRECTIONAL: Light, "camera": Camera, "marcher": Marcher,
              "look": Look}


def _constructor_of(ir) -> Constructor:
    if isinstance(ir, Light):
        return CONSTRUCTORS[ir.kind]
    for name, cls in IR_CLASSES.items():
        if isinstance(ir, cls):
            return CONSTRUCTORS[name]
    raise TypeError(f"{type(ir).__name__} is not a settings IR object")


def has_field(ir_class, option: Option) -> bool:
    return option.attribute in {f.name for f in dataclasses.fields(ir_class)}


def value_of(ir, name: str):
    """The value of option ``name`` of a settings IR object (camera, marcher, a light or material):
    its field, or its ``extra`` value for an option without a field, or the declared default."""
    option = _constructor_of(ir).option(name)
    if has_field(type(ir), option):
        return getattr(ir, option.attribute)
    return dict(ir.extra).get(name, option.ir_value(option.default))


def with_values(ir, **values):
    """``ir`` with options set by name (IR values), fields or ``extra`` alike (for tools like bench)."""
    constructor = _constructor_of(ir)
    fields, extra = {}, dict(ir.extra)
    for name, value in values.items():
        option = constructor.option(name)
        if has_field(type(ir), option):
            fields[option.attribute] = value
        else:
            extra[name] = value
    return dataclasses.replace(ir, **fields, extra=tuple(sorted(extra.items())))


# The settings statements whose options the bench varies (those that declare sweep values).
SWEPT_CONSTRUCTORS = ("marcher", "look")


def swept_options() -> tuple[Option, ...]:
    """The marcher's then the look's options that the bench varies, in declaration order."""
    return tuple(o for name in SWEPT_CONSTRUCTORS for o in CONSTRUCTORS[name].options if o.sweep)


def _scene_value(option: Option, ir_value):
    """An IR value in the scene's terms (``True`` -> ``"on"`` for an option that converts symbols)."""
    if option.to_ir is not None and option.symbols:
        return next((s for s in option.symbols if option.ir_value(s) == ir_value), ir_value)
    return ir_value


def swept_values(settings) -> dict:
    """The values (in the scene's terms, as ``bench --sweep`` writes them) of every swept option of ``settings``."""
    return {option.name: _scene_value(option, value_of(getattr(settings, name), option.name))
            for name in SWEPT_CONSTRUCTORS for option in CONSTRUCTORS[name].options if option.sweep}


def with_swept(settings, values: Mapping[str, object]):
    """``settings`` (a :class:`sdflang.settings.Settings`) with swept options set by name, in the scene's
    terms; a value of None keeps the scene's own (the bench's reference keeps the scene's look)."""
    changes = {}
    for name in SWEPT_CONSTRUCTORS:
        ir = getattr(settings, name)
        given = {o.name: o.ir_value(values[o.name]) for o in CONSTRUCTORS[name].options
                 if o.sweep and values.get(o.name) is not None}
        changes[name] = with_values(ir, **given)
    return dataclasses.replace(settings, **changes)
